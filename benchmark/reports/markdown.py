"""The one markdown table renderer every report writes its tables with."""

from __future__ import annotations

from collections.abc import Iterable, Sequence


def md_header(columns: Sequence[str]) -> list[str]:
    """A table's header line and its separator."""
    return [md_row(columns), "|" + "---|" * len(columns)]


def md_row(cells: Iterable[object]) -> str:
    """One row: its cells between pipes."""
    return "| " + " | ".join(str(c) for c in cells) + " |"


def md_table(columns: Sequence[str], rows: Iterable[Iterable[object]]) -> list[str]:
    """A whole table, as lines."""
    return [*md_header(columns), *(md_row(r) for r in rows)]
