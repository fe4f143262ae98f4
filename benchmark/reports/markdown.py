"""The one markdown table renderer every report writes its tables with."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from typing import Any

from benchmark.core.stats import wilson_interval


def sections(rows: list[dict], key: str, order: Iterable) -> Iterator[tuple[Any, list[dict]]]:
    """``(value, its rows)`` for each value of ``order`` that some row has as ``row[key]``, in
    that order: a report's sections, with no empty one."""
    for value in order:
        part = [r for r in rows if r[key] == value]
        if part:
            yield value, part


def md_header(columns: Sequence[str]) -> list[str]:
    """A table's header line and its separator."""
    return [md_row(columns), "|" + "---|" * len(columns)]


def md_row(cells: Iterable[object]) -> str:
    """One row: its cells between pipes."""
    return "| " + " | ".join(str(c) for c in cells) + " |"


def md_table(columns: Sequence[str], rows: Iterable[Iterable[object]]) -> list[str]:
    """A whole table, as lines."""
    return [*md_header(columns), *(md_row(r) for r in rows)]


def interval_text(
    point: float | None, low: float, high: float, digits: int = 3, signed: bool = False
) -> str:
    """How every report prints an interval: ``point [low, high]`` (``[low, high]`` with no
    point), each figure rounded once, from the value computed. A bound rounded from a CSV's
    already rounded text rounds twice: 0.120539 read 0.121 in Table II and, from the 0.1205
    of a CSV, 0.120 in the ablation table."""
    form = f"{{:{'+' if signed else ''}.{digits}f}}"

    def shown(x: float) -> str:  # what rounds to zero is zero, not -0.000
        text = form.format(x)
        return form.format(0.0) if float(text) == 0 else text

    bounds = f"[{shown(low)}, {shown(high)}]"
    return bounds if point is None else f"{shown(point)} {bounds}"


def runs_rate_text(
    successes: Sequence[int], episodes: Sequence[int], low: float, high: float
) -> str:
    """A family's success rate over its runs with its interval; when every run won none (or
    all) of its episodes, that, with the widest of the runs' 95 % Wilson intervals, where a
    bootstrap interval would have no width (0.000 [0.000, 0.000])."""
    pairs = list(zip(successes, episodes, strict=True))
    fewest = min(n for _, n in pairs)  # the widest Wilson interval
    same = len({n for _, n in pairs}) == 1
    runs = "its one run" if len(pairs) == 1 else f"each of {len(pairs)} runs"
    if all(k == 0 for k, _ in pairs):
        won = f"0/{fewest}" if same else "no episode"
        bound = f"95 % Wilson upper bound {wilson_interval(0, fewest)[1]:.3f}"
    elif all(k == n for k, n in pairs):
        won = f"{fewest}/{fewest}" if same else "every episode"
        bound = f"95 % Wilson lower bound {wilson_interval(fewest, fewest)[0]:.3f}"
    else:
        return interval_text(sum(k / n for k, n in pairs) / len(pairs), low, high)
    return f"{won} in {runs} ({bound}{' a run' if len(pairs) > 1 else ''})"
