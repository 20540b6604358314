"""The HTML report of a suite and the pages of a sweep: one self-contained file each, sortable tables.

The tables are the markdown report's and the sweep summary's own (``armbench.benchmarks.table``), rendered as
HTML; every string that comes from a row or a suite is escaped. The heat maps and sweep plots are embedded as
PNG data URIs and the CSS and the sorting script are inline, so a page opens without a network or the files
beside it. A click on a column header sorts its table: by the cells' numeric value where they have one (a
``±`` cell by its mean, empty and diverged cells last), else by their text; a second click reverses it. The
fragment ``#sort=TABLE:COLUMN:asc`` (or ``desc``; several joined by ``&``) sorts on load, as clicks would, so a
sorted view can be linked. With logs kept (``armbench bench --logs DIR``) each episode row links to its log,
``DIR/<result_key>.mcap``, by a path relative to the page.
"""

from __future__ import annotations

import base64
import html
import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from urllib.parse import quote

from armbench.benchmarks.report import episode_table, preamble, robot_tables, robots
from armbench.benchmarks.suite import Suite
from armbench.benchmarks.sweep import SweepSummary, describe, robustness_table, sweep_table
from armbench.benchmarks.table import Table

_STYLE = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.25em; margin-top: 1.6em; } h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; white-space: nowrap; }
th { background: #f0f0f0; cursor: pointer; user-select: none; vertical-align: bottom; }
td:not([data-sort]), th:first-child { text-align: left; } div.wide { overflow-x: auto; }
td.best { font-weight: bold; background: #e8f0e0; }
th[aria-sort=ascending]::after { content: " \\25B2"; } th[aria-sort=descending]::after { content: " \\25BC"; }
p.note { max-width: 60em; color: #444; } img { max-width: 100%; display: block; margin: 0.5em 0; }
code { background: #f4f4f4; padding: 0 0.2em; }
"""

# Numbers sort by data-sort (a "±" cell by its mean); text by itself; empty cells last in both directions.
_SCRIPT = """
(function () {
  function key(cell) {
    if (cell.hasAttribute("data-sort")) {
      var value = cell.getAttribute("data-sort");
      return value === "" ? null : Number(value);
    }
    var text = cell.textContent.trim();
    return text === "" ? null : text;
  }
  function sortBy(header) {
    var table = header.closest("table"), body = table.tBodies[0], column = header.cellIndex;
    var ascending = header.getAttribute("aria-sort") !== "ascending";
    table.querySelectorAll("th").forEach(function (th) { th.removeAttribute("aria-sort"); });
    header.setAttribute("aria-sort", ascending ? "ascending" : "descending");
    var rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (r, s) {
      var a = key(r.cells[column]), b = key(s.cells[column]);
      if (a === null || b === null) return (a === null) - (b === null);
      var order = typeof a === "number" && typeof b === "number" ? a - b
        : String(a).localeCompare(String(b), undefined, {numeric: true});
      return ascending ? order : -order;
    });
    rows.forEach(function (row) { body.appendChild(row); });
  }
  document.querySelectorAll("table.sortable thead th").forEach(function (th) {
    th.addEventListener("click", function () { sortBy(th); });
  });
  decodeURIComponent(location.hash.slice(1)).split("&").forEach(function (part) {
    var match = /^sort=([^:]+):(\\d+)(?::(asc|desc))?$/.exec(part);
    var table = match && document.getElementById(match[1]);
    var header = table && table.tHead.rows[0].cells[Number(match[2])];
    if (!header) return;
    header.click();
    if (match[3] === "desc") header.click();
  });
})();
"""


def _inline(text: str) -> str:
    """Returns text escaped for HTML, with its ```code``` and ``**bold**`` spans rendered."""
    escaped = html.escape(text)
    escaped = re.sub(r"`([^`]+)`", r"<code>\1</code>", escaped)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", escaped)


def _sort_attribute(value: float | None) -> str:
    """Returns a cell's data-sort attribute: its number, empty for none (sorted last), absent for text."""
    if value is None:
        return ""
    value = float(value)
    if math.isnan(value):
        return ' data-sort=""'
    return f' data-sort="{value!r}"' if math.isfinite(value) else f' data-sort="{"-" if value < 0 else ""}Infinity"'


_BEST = ' class="best"'


def html_table(table: Table, table_id: str | None = None, links: Sequence[str | None] = (), level: int = 3) -> str:
    """Returns a table as HTML: its heading at ``level``, its note and a sortable table, a log link per row.

    Args:
        table: the table.
        table_id: the table element's id (default: the table's anchor).
        links: per row, the URL of its log or None (no log column when none has one).
        level: the heading level of the title.
    """
    linked, table_id = any(links), table_id or table.anchor
    header = "".join(f"<th>{'<br>'.join(html.escape(part) for part in parts)}</th>" for parts in table.header)
    lines = [f"<h{level}>{_inline(table.title)}</h{level}>"]
    lines += [f'<p class="note">{_inline(table.note)}</p>'] if table.note else []
    lines += [f'<div class="wide"><table class="sortable" id="{html.escape(table_id)}"><thead><tr>{header}'
              + ("<th>log</th>" if linked else "") + "</tr></thead><tbody>"]  # fmt: skip
    for i, row in enumerate(table.rows):
        cells = "".join(f"<td{_BEST if cell.best else ''}{_sort_attribute(cell.sort)}>{html.escape(cell.text)}</td>"
                        for cell in row)  # fmt: skip
        if linked:
            href = links[i] if i < len(links) else None
            cells += f'<td><a href="{html.escape(href)}">mcap</a></td>' if href else "<td></td>"
        lines.append(f"<tr>{cells}</tr>")
    return "\n".join(lines + ["</tbody></table></div>"])


def _image(path: Path, alt: str) -> str:
    """Returns an img element with the PNG at path embedded as a data URI."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def page(title: str, body: list[str]) -> str:
    """Returns a complete HTML page: the title escaped, the body's fragments as they are, CSS and script inline."""
    return "\n".join(["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
                      '<meta name="viewport" content="width=device-width, initial-scale=1">',
                      f"<title>{html.escape(title)}</title>", f"<style>{_STYLE}</style></head><body>", *body,
                      f"<script>{_SCRIPT}</script>", "</body></html>", ""])  # fmt: skip


def _log_links(table: Table, page_path: Path, log_dir: Path | None) -> list[str | None]:
    """Returns per row the page-relative URL of its episode's log, None where there is no log file."""
    if log_dir is None:
        return []
    links: list[str | None] = []
    for key in table.logs:
        log = Path(log_dir) / f"{key}.mcap"
        relative = Path(os.path.relpath(log.resolve(), Path(page_path).resolve().parent)).as_posix()
        links.append(quote(relative) if key and log.is_file() else None)
    return links


def write_html(
    rows: list[dict[str, str]], suite: Suite, path: Path, plots: Mapping[str, Path], log_dir: Path | None = None
) -> Path:
    """Writes the suite's HTML report to path and returns path.

    Args:
        rows: the suite's result rows.
        suite: the suite.
        path: the page to write.
        plots: each robot's heat map (``report.write_plots``), embedded in its section.
        log_dir: where the episodes' logs were written (``--logs``), or None for no links.
    """
    body = [f"<h1>armbench suite <code>{html.escape(suite.name)}</code></h1>"]
    body += [f"<p>{_inline(paragraph)}</p>" for paragraph in preamble(rows, suite) if paragraph]
    for robot in robots(rows):
        body.append(f'<h2 id="{html.escape(robot)}">{html.escape(robot)}</h2>')
        if robot in plots:
            body.append(_image(plots[robot], f"heat map of {robot}'s tracking table"))
        body += [html_table(table, f"{robot}-{table.anchor}") for table in robot_tables(rows, robot, suite)]
    episodes = episode_table(rows)
    body.append(html_table(episodes, links=_log_links(episodes, path, log_dir), level=2))
    Path(path).write_text(page(f"armbench suite {suite.name}", body), encoding="utf-8")
    return Path(path)


def _sweep_section(summary: SweepSummary, plot: Path) -> list[str]:
    """Returns a sweep's description, plot and per-law table as HTML fragments."""
    return ([f"<p>{html.escape(line)}</p>" for line in describe(summary)]
            + [_image(plot, f"{summary.sweep.vary} sweep"), html_table(sweep_table(summary))])


def write_sweep_html(summary: SweepSummary, plot: Path, path: Path) -> Path:
    """Writes a sweep's page (what it ran, its plot embedded, the per-law table) to path and returns path."""
    sweep = summary.sweep
    title = f"armbench sweep {sweep.robot} / {sweep.task}: {sweep.vary}"
    body = [f"<h1>{html.escape(title)}</h1>", *_sweep_section(summary, plot)]
    Path(path).write_text(page(title, body), encoding="utf-8")
    return Path(path)


def write_sweep_set_html(name: str, summaries: Sequence[SweepSummary], plots: Sequence[Path], path: Path) -> Path:
    """Writes a sweep set's page: the robustness scores, then every sweep's plot and table; returns path."""
    body = [f"<h1>armbench sweep set <code>{html.escape(name)}</code></h1>",
            html_table(robustness_table(name, summaries))]  # fmt: skip
    for summary, plot in zip(summaries, plots, strict=True):
        body += [f'<h2 id="{html.escape(summary.sweep.vary)}">{html.escape(summary.sweep.vary)}</h2>',
                 *_sweep_section(summary, plot)]  # fmt: skip
    Path(path).write_text(page(f"armbench sweep set {name}", body), encoding="utf-8")
    return Path(path)
