"""The HTML report of a suite, rendered in headless Chromium, and the pages of a sweep set."""

import base64
import csv
import os
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import numpy as np
import pytest
from matplotlib.image import imread

from armbench.cli import main

LABEL = "PD+g <b>&</b>"  # markup in a label must reach the page as text
SUITE = f"""
name = "tiny"
description = "Two laws, one robot, two tasks, a random scenario with two seeds."
robots = ["planar_2r"]
tasks = ["step", "circle"]
scenarios = ["nominal", "model_error"]
seeds = [0, 1]
duration = 0.3
baseline = "pd_gravity"
controllers = [{{name = "pd_gravity", label = "{LABEL}"}}, {{name = "computed_torque"}}]
"""
SWEEP_SET = """
name = "tiny_set"
robot = "planar_2r"
task = "circle"
controllers = ["computed_torque", "pd"]
seeds = [0]
duration = 0.2
[[sweeps]]
vary = "delay.periods"
levels = [0, 2]
threshold = 1.0
[[sweeps]]
vary = "payload.scale"
levels = [0, 2]
threshold = 1.0
"""


def chromium() -> str:
    """Returns Chromium's path; skips without it unless on CI, which must have it (.ci/run installs it)."""
    path = shutil.which("chromium")
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed, and CI must run the browser test (apt-get install chromium)")
        pytest.skip("Debian's chromium is not installed (apt-get install -y chromium)")
    return path


def browse(url: str, option: str, tmp_path: Path) -> str:
    """Runs headless Chromium on url with one output option (--screenshot=..., --dump-dom); returns stdout."""
    command = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               f"--user-data-dir={tmp_path / 'chromium-profile'}", "--window-size=1280,2000", option, url]  # fmt: skip
    return subprocess.run(command, capture_output=True, text=True, timeout=120, check=True).stdout


class Tables(HTMLParser):
    """The tables of a page by id: header texts, and rows of (text, data-sort or None), each row's link."""

    def __init__(self, text: str) -> None:
        """Parses text."""
        super().__init__()
        self.tables, self.headings, self.tags, self._table, self._cell = {}, [], set(), None, None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        """Opens a table, a row, a cell or a heading; notes a row's link."""
        attrs = dict(attrs)
        self.tags.add(tag)
        if tag == "br" and self._cell is not None:
            self._cell[1] += " "
        elif tag == "table":
            self._table = self.tables.setdefault(attrs.get("id"), {"header": [], "rows": [], "links": []})
        elif tag == "tr" and self._table is not None:
            self._table["rows"].append([])
            self._table["links"].append(None)
        elif tag in ("td", "th", "h2", "h3"):
            self._cell = [tag, "", attrs.get("data-sort"), attrs.get("aria-sort")]
        elif tag == "a" and self._table is not None:
            self._table["links"][-1] = attrs["href"]

    def handle_data(self, data):
        """Adds text to the open cell or heading."""
        if self._cell is not None:
            self._cell[1] += data

    def handle_endtag(self, tag):
        """Closes a table (its first row is the header), a cell or a heading."""
        if tag == "table":
            table, self._table = self._table, None
            table["rows"], table["links"] = table["rows"][1:], table["links"][1:]  # the first row is the header
        elif self._cell is not None and tag == self._cell[0]:
            kind, text, sort, aria = self._cell
            self._cell = None
            if kind == "th":
                self._table["header"].append((text.strip(), aria))
            elif kind == "td":
                self._table["rows"][-1].append((text.strip(), sort))
            else:
                self.headings.append(text.strip())


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """Runs the tiny suite with its logs kept; returns the results folder and the CSV rows."""
    chromium()  # skip before running the suite that only the browser tests read
    folder = tmp_path_factory.mktemp("html")
    (folder / "tiny.toml").write_text(SUITE)
    code = main(["bench", "--suite", str(folder / "tiny.toml"), "--output", str(folder / "results"), "--jobs", "2",
                 "--logs", str(folder / "logs"), "--no-progress"])  # fmt: skip
    assert code == 0
    return folder / "results", list(csv.DictReader((folder / "results" / "tiny.csv").open()))


def test_the_html_report_renders_in_chromium_with_its_heat_map_and_tables(report, tmp_path):
    """The screenshot of the page is not blank: many colours, ink on the page, the viridis heat map shown."""
    folder, _ = report
    shot = tmp_path / "page.png"
    browse((folder / "tiny.html").as_uri(), f"--screenshot={shot}", tmp_path)
    pixels = (imread(shot)[..., :3] * 255).round().astype(np.uint8)
    assert pixels.shape == (2000, 1280, 3)
    colours = np.unique(pixels.reshape(-1, 3), axis=0)
    assert len(colours) > 200, f"only {len(colours)} distinct colours: a blank or unstyled page"
    ink = np.any(pixels < 200, axis=2).mean()
    assert ink > 0.01, f"only {ink:.2%} of the page is not white"
    # The tables are grey and black; strongly saturated pixels come from the embedded heat map only.
    saturated = (pixels.max(axis=2).astype(int) - pixels.min(axis=2)) > 100
    assert saturated.sum() > 5000, f"{saturated.sum()} saturated pixels: the heat map image is not displayed"


def test_the_rendered_report_has_the_tables_escaped_labels_log_links_and_sorts_by_value(report, tmp_path):
    """The DOM after the page's script ran holds every table; a sort fragment orders rows by value, not text."""
    folder, rows = report
    episodes = {(r["scenario"], r["task"], r["label"], r["seed"]): r for r in rows}
    # Sort the tracking table by its model_error column in the direction that reverses the suite's order of the
    # laws (so the check can fail), and every episode by the tool's error, largest first.
    means = [np.mean([float(r["tool_rms_error_mm"]) for r in rows if r["label"] == label and r["task"] == "circle"
                      and r["scenario"] == "model_error"]) for label in (LABEL, "computed_torque")]  # fmt: skip
    direction = "desc" if means[0] < means[1] else "asc"
    fragment = f"#sort=planar_2r-tracking:2:{direction}&sort=episodes:7:desc"
    page = Tables(browse((folder / "tiny.html").as_uri() + fragment, "--dump-dom", tmp_path))

    assert "planar_2r" in page.headings and "Tracking" in page.headings and "Every episode" in page.headings
    assert {"planar_2r-tracking", "planar_2r-set-points", "planar_2r-comparison", "episodes"} <= set(page.tables)
    assert "b" not in page.tags, "a label's markup became an element"
    tracking = page.tables["planar_2r-tracking"]
    assert [text for text, _ in tracking["header"]] == ["controller", "nominal circle mm", "model_error circle mm"]
    assert tracking["header"][2][1] == ("descending" if direction == "desc" else "ascending")
    assert [row[0][0] for row in tracking["rows"]] == [LABEL, "computed_torque"][::-1]
    for row in tracking["rows"]:  # a "±" cell sorts by its mean
        text, sort = row[2]
        assert "±" in text and float(sort) == pytest.approx(means[[LABEL, "computed_torque"].index(row[0][0])])

    table = page.tables["episodes"]
    assert table["header"][7] == ("tool RMS mm", "descending")
    shown = [tuple(cell[0] for cell in row[1:5]) for row in table["rows"]]
    values = [float(episodes[key]["tool_rms_error_mm"]) for key in shown]
    assert len(shown) == len(rows) == 12 and values == sorted(values, reverse=True)
    texts = [row[7][0] for row in table["rows"]]
    assert texts != sorted(texts, reverse=True), "text order would pass too: the check would not tell"
    for key, link in zip(shown, table["links"], strict=True):  # each row links to its own log, relatively
        assert link is not None and not link.startswith(("/", "file:"))
        log = folder.parent / "logs" / f"{episodes[key]['result_key']}.mcap"
        assert (folder / unquote(link)).resolve() == log.resolve() and log.stat().st_size > 0


def test_a_sweep_set_writes_a_page_per_sweep_and_one_with_the_robustness_scores(tmp_path):
    """The set page's scores are the mean success over the sweeps, recounted from the CSVs; plots embedded."""
    (tmp_path / "set.toml").write_text(SWEEP_SET)
    code = main(["sweep", "--set", str(tmp_path / "set.toml"), "--output", str(tmp_path), "--jobs", "1",
                 "--no-progress"])  # fmt: skip
    assert code == 0
    varies = ["delay.periods", "payload.scale"]
    names = [f"sweep_planar_2r_circle_{vary}" for vary in varies]
    success = {}
    for vary, name in zip(varies, names, strict=True):
        sweep_rows = list(csv.DictReader((tmp_path / f"{name}.csv").open()))
        for law in ("computed_torque", "pd"):
            mine = [r for r in sweep_rows if r["controller"] == law]
            success.setdefault(law, []).append(np.mean([float(r["tool_rms_error_mm"]) <= 1.0 for r in mine]))
        page = Tables((tmp_path / f"{name}.html").read_text())
        assert [row[0][0] for row in page.tables[f"sweep-{vary}"]["rows"]] == ["computed_torque", "pd"]
    text = (tmp_path / "tiny_set.html").read_text()
    for name in names:  # both plots, embedded byte for byte
        assert base64.b64encode((tmp_path / f"{name}.png").read_bytes()).decode() in text
    scores = Tables(text).tables["robustness"]
    assert [text for text, _ in scores["header"]][:2] == ["controller", "robustness score"]
    for row in scores["rows"]:
        assert float(row[1][0]) == pytest.approx(np.mean(success[row[0][0]]), abs=0.005)
