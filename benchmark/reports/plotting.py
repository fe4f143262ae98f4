"""Figures without pyplot: ``subplots`` makes a ``matplotlib.figure.Figure`` of its own, so that
no report chooses a backend at import or keeps a global figure alive (``savefig`` renders a
PNG through Agg whatever backend the session has, a notebook's included)."""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure


def subplots(*grid: int, figsize: tuple[float, float], **kwargs: Any) -> tuple[Figure, Any]:
    """``pyplot.subplots``'s figure and axes, of a figure no pyplot state holds."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*grid, **kwargs)
