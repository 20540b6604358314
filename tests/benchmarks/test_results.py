"""Results files: resumable, tied to their version, whole rows, one writer, never someone else's file."""

import csv
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from scipy import stats

from armbench.benchmarks.comparison import mean_interval, paired_comparison
from armbench.benchmarks.results import COLUMNS, ResultsFile, ResultsFileError, check_name, read_rows
from armbench.benchmarks.runner import results_path, run_episodes
from armbench.benchmarks.suite import parse_suite

TINY = {"name": "tiny", "robots": ["planar_2r"], "tasks": ["step"], "duration": 0.05,
        "controllers": [{"name": "pd"}, {"name": "pid"}]}  # fmt: skip


def run_tiny(path, **changes):
    """Runs the tiny suite into path and returns its rows."""
    return run_episodes(parse_suite({**TINY, **changes}).episodes(), path, progress=False)


def test_a_re_run_skips_what_is_done_and_keeps_one_row_per_episode(tmp_path):
    """The second run of the same suite runs nothing and the file still has one row per episode."""
    path = tmp_path / "tiny.csv"
    first = run_tiny(path)
    second = run_tiny(path)
    assert [row["result_key"] for row in first] == [row["result_key"] for row in second]
    assert len(read_rows(path)) == 2


def test_rows_carry_the_versions_the_plant_hash_and_the_resolved_gains(tmp_path):
    """Each row says which armbench, MuJoCo, code, plant and gains made it."""
    (row, _) = run_tiny(tmp_path / "tiny.csv")
    assert row["armbench_version"] and row["mujoco_version"] and len(row["code_hash"]) == 16
    assert len(row["plant_hash"]) == 16 and '"kp"' in row["gains"]


def test_a_torn_last_row_is_cut_off_and_its_episode_runs_again(tmp_path):
    """A kill mid-write leaves a line without newline: the next run drops it and re-runs that episode only."""
    path = tmp_path / "tiny.csv"
    run_tiny(path)
    text = path.read_text()
    path.write_text(text[: text.rstrip("\n").rfind("\n") + 1] + text.rstrip("\n").rsplit("\n", 1)[1][:30])
    rows = run_tiny(path)
    assert len(rows) == 2 and len(read_rows(path)) == 2
    assert path.read_text().endswith("\n") and path.read_text().count("\n") == 3


def test_rows_of_another_code_version_are_moved_aside_not_mixed(tmp_path, capsys):
    """A file whose rows come from other code is renamed intact; the new file holds this version's rows only."""
    path = tmp_path / "tiny.csv"
    run_tiny(path)
    rows = read_rows(path)
    for row in rows:
        row["code_hash"] = "0" * 16
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    old = path.read_text()
    run_tiny(path)
    (moved,) = tmp_path.glob("tiny.*.stale.csv")
    assert moved.read_text() == old
    assert all(row["code_hash"] != "0" * 16 for row in read_rows(path))
    assert "moved to" in capsys.readouterr().err


def test_a_file_armbench_did_not_write_is_refused_and_left_untouched(tmp_path):
    """A CSV with a foreign header is neither rewritten nor moved: the error names it."""
    path = tmp_path / "tiny.csv"
    path.write_text("name,score\nalice,3\n")
    with pytest.raises(ResultsFileError, match="not written by armbench"):
        run_tiny(path)
    assert path.read_text() == "name,score\nalice,3\n"
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix == ".csv") == ["tiny.csv"]


def test_a_second_writer_is_refused_while_the_first_holds_the_file(tmp_path):
    """While one ResultsFile is open, another open of the same file fails at once with a message."""
    path = tmp_path / "tiny.csv"
    with ResultsFile(path), pytest.raises(ResultsFileError, match="another armbench run is writing"):
        ResultsFile(path)
    ResultsFile(path).close()  # released


@pytest.mark.parametrize("name", ["../escape", "/etc/passwd", "a/b", ".hidden", "x" * 101, "", "a..b", "tab\tname"])
def test_a_results_name_that_is_a_path_is_refused(tmp_path, name):
    """Suite and sweep names become file names only: separators, dot-dot and odd characters are refused."""
    with pytest.raises(ResultsFileError, match="plain file name"):
        results_path(tmp_path, name)
    with pytest.raises(ValueError, match="plain file name"):
        parse_suite({**TINY, "name": name})


def test_plain_names_are_accepted():
    """Letters, digits, underscores, dots and dashes make a name."""
    assert check_name("default-v2.1_x") == "default-v2.1_x"


def test_workers_exit_when_the_parent_is_killed(tmp_path):
    """SIGKILL of a bench with two workers leaves no worker running two seconds later."""
    suite = tmp_path / "slow.toml"
    suite.write_text('name = "slow"\nrobots = ["puma560"]\ntasks = ["sinusoid"]\nduration = 30.0\n'
                     'controllers = [{name = "adaptive"}, {name = "sliding_mode"}]\n')  # fmt: skip
    command = [sys.executable, "-m", "armbench.cli", "bench", "--suite", str(suite), "--output", str(tmp_path / "out"),
               "--jobs", "2", "--no-progress"]  # fmt: skip
    parent = subprocess.Popen(command, start_new_session=True)
    deadline = time.time() + 60
    workers = []
    while time.time() < deadline and len(workers) < 2:
        time.sleep(0.2)
        workers = children(parent.pid)
    assert len(workers) == 2, "the workers did not start"
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait()
    time.sleep(2.5)
    alive = [pid for pid in workers if is_running(pid)]
    for pid in alive:
        os.kill(pid, signal.SIGKILL)
    assert not alive, f"workers {alive} outlived their parent"


def children(pid):
    """Returns the pids whose parent is pid (from /proc)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as handle:
                    fields = handle.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry))
    return found


def is_running(pid):
    """Returns True while the process exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_mean_interval_matches_the_student_t_formula():
    """Mean ± t(0.975, n-1) s / sqrt(n), computed by hand; one sample has no interval."""
    values = np.array([1.0, 2.0, 4.0, 3.5, 2.5])
    interval = mean_interval(values)
    expected = stats.t.ppf(0.975, 4) * np.std(values, ddof=1) / np.sqrt(5)
    assert interval.mean == pytest.approx(2.6) and interval.half_width == pytest.approx(expected)
    assert np.isnan(mean_interval([3.0]).half_width)


def test_paired_comparison_is_the_geometric_mean_ratio_with_its_interval_and_win_rate():
    """Law = baseline x (0.5, 0.5, 2): ratio (0.5*0.5*2)^(1/3), wins 2/3; a constant ratio has a zero-width CI."""
    baseline = np.array([1.0, 10.0, 100.0])
    result = paired_comparison(baseline * [0.5, 0.5, 2.0], baseline)
    assert result.ratio == pytest.approx(0.5 ** (1 / 3)) and result.win_rate == pytest.approx(2 / 3)
    constant = paired_comparison(baseline * 0.1, baseline)
    assert constant.ratio == pytest.approx(0.1) and constant.ratio_low == pytest.approx(0.1)
    with pytest.raises(ValueError, match="equal lengths"):
        paired_comparison(baseline[:2], baseline)
