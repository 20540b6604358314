"""A report table as data (cells with their text, sort value and best mark), and its markdown rendering.

The report's and the sweeps' tables are computed once, as ``Table`` objects; ``markdown_table`` writes one as
markdown and ``armbench.benchmarks.html_report`` as HTML, so the two formats cannot disagree on a number.
Titles and notes may use two bits of inline markdown, ```code``` and ``**bold**``, which both renderers know.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Cell:
    """One table cell.

    Attributes:
        text: what the cell shows (``0.012 ± 0.003``, ``D (1/2)``, a name).
        sort: the value a column is sorted by (a mean for ``±`` cells; NaN for a cell without one, sorted
            last), or None to sort the column's cells by their text.
        best: the column's best value (bold).
    """

    text: str
    sort: float | None = None
    best: bool = False


@dataclass(frozen=True)
class Table:
    """A titled table: a header of one or more lines per column and rows of cells.

    Attributes:
        anchor: a short name for links and scripts (``tracking``, ``episodes``), unique on a page with its
            section's name.
        title: the heading.
        note: what the cells mean (may be empty).
        header: each column's header lines.
        rows: the rows, each with one cell per column.
        logs: per row, the result key of its episode's log (``<result_key>.mcap``), or None; empty when the
            rows are not episodes.
    """

    anchor: str
    title: str
    note: str
    header: tuple[tuple[str, ...], ...]
    rows: tuple[tuple[Cell, ...], ...]
    logs: tuple[str | None, ...] = ()


def mark_best(columns: list[list[Cell]], highest: bool = False) -> list[list[Cell]]:
    """Returns the columns with the cell of the lowest (or highest) finite sort value of each marked best."""
    sign = -1.0 if highest else 1.0
    marked = []
    for column in columns:
        values = [sign * cell.sort if cell.sort is not None and math.isfinite(cell.sort) else math.inf
                  for cell in column]  # fmt: skip
        best = values.index(min(values)) if values and min(values) < math.inf else -1
        marked.append([Cell(cell.text, cell.sort, i == best) for i, cell in enumerate(column)])
    return marked


def transpose(columns: list[list[Cell]]) -> tuple[tuple[Cell, ...], ...]:
    """Returns the rows of a list of equally long columns."""
    return tuple(zip(*columns, strict=True)) if columns else ()


def markdown_table(table: Table, level: int = 4) -> list[str]:
    """Returns a table as markdown lines: its heading at ``level``, its note, the table and a blank line."""
    lines = [f"{'#' * level} {table.title}", ""] + ([table.note, ""] if table.note else [])
    lines += ["| " + " | ".join("<br>".join(parts) for parts in table.header) + " |",
              "|" + "---|" * len(table.header)]  # fmt: skip
    for row in table.rows:
        lines.append("| " + " | ".join(f"**{cell.text}**" if cell.best and cell.text else cell.text for cell in row)
                     + " |")  # fmt: skip
    return lines + [""]
