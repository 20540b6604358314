"""The armbench command line: listings, runs, errors, replay and a small suite."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from armbench.cli import main


def run_cli(capsys, *args):
    """Runs the command line in-process; returns (exit code, stdout, stderr)."""
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_list_shows_robots_controllers_tasks_scenarios_and_suites(capsys):
    """List shows robots controllers tasks scenarios and suites."""
    code, out, _ = run_cli(capsys, "list")
    assert code == 0
    for word in ("planar_2r", "armbench/Planar2R-v0", "pd_gravity", "quintic", "circle", "payload", "default"):
        assert word in out


def test_list_shows_every_scenario_kind_with_its_parameters_units_and_defaults(capsys):
    """List shows each scenario kind, and each parameter's unit, range and default."""
    from armbench.envs.scenarios import scenario_parameters

    code, out, _ = run_cli(capsys, "list")
    assert code == 0
    for kind, parameters in scenario_parameters().items():
        assert f"  {kind}({', '.join(parameters)})" in out
        for name, info in parameters.items():
            line = next(line for line in out.splitlines() if line.strip().startswith(f"{name} ") and info.unit in line
                        and info.description in line)  # fmt: skip
            assert info.range_text in line and f"default {info.default!r}" in line


def test_run_json_prints_the_metrics(capsys):
    """Run json prints the metrics."""
    code, out, _ = run_cli(capsys, "run", "planar_2r", "-c", "pd_gravity", "-t", "step", "--duration", "0.5",
                           "--gain", "kp=80,15", "--json")  # fmt: skip
    assert code == 0
    result = json.loads(out)
    assert result["config"]["gains"] == {"kp": [80.0, 15.0]}
    assert result["steps"] == 500 and not result["diverged"]
    expected_metrics = {"rms_error_rad", "max_error_rad", "final_error_rad", "l2_error_rad", "rms_torque_Nm",
                        "peak_torque_Nm", "overshoot", "settling_time", "act_time_mean"}
    assert expected_metrics <= set(result["metrics"])


@pytest.mark.parametrize(
    "args, message",
    [
        (["run", "planar_9r", "-c", "pd"], "unknown robot 'planar_9r'; valid robots: planar_2r"),
        (["run", "planar_2r", "-c", "lqr"], "unknown controller 'lqr'; valid controllers: pd"),
        (["run", "planar_2r", "-c", "pd", "-t", "spiral"], "unknown task 'spiral'; valid tasks:"),
        (["run", "planar_2r", "-c", "pd", "-s", "icy"], "unknown scenario 'icy'; valid scenarios: nominal"),
        (["run", "planar_2r", "-c", "pd", "--gain", "ki=1"], "unknown gain(s) ['ki']"),
        (["run", "planar_2r", "-c", "pd", "--gain", "kp"], "--gain 'kp' must look like key=value"),
        (["replay", "missing.mcap"], "missing.mcap"),
        (["bench", "--suite", "nope"], "unknown suite 'nope'; shipped suites: default"),
    ],
)
def test_bad_input_is_one_clear_line_and_exit_code_2(capsys, tmp_path, monkeypatch, args, message):
    """Bad input is one clear line and exit code 2."""
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(capsys, *args)
    assert code == 2
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_run_log_replay_plot_video_and_verify(capsys, tmp_path):
    """Run log replay plot video and verify."""
    log, plot, video, movie = tmp_path / "run.mcap", tmp_path / "run.png", tmp_path / "run.gif", tmp_path / "run.mp4"
    assert run_cli(capsys, "run", "planar_2r", "-c", "pd_gravity", "-t", "circle", "--duration", "0.4",
                   "-o", str(log))[0] == 0  # fmt: skip
    code, out, _ = run_cli(capsys, "replay", str(log), "--plot", str(plot), "--video", str(video), "--verify")
    assert code == 0
    expected = ("robot      planar_2r", "controller pd_gravity", "task       circle", "tool_rms_error_mm",
                "verify: identical")
    for text in expected:
        assert text in out
    assert plot.stat().st_size > 10_000 and video.stat().st_size > 10_000
    assert run_cli(capsys, "replay", str(log), "--video", str(movie))[0] == 0
    assert movie.stat().st_size > 1_000


def test_bench_runs_a_suite_writes_the_report_and_skips_finished_episodes(capsys, tmp_path):
    """Bench runs a suite writes the report and skips finished episodes."""
    suite = tmp_path / "tiny.toml"
    suite.write_text('name = "tiny"\nrobots = ["planar_2r"]\ntasks = ["step", "circle"]\nduration = 0.3\n'
                     'controllers = [{name = "pd"}, {name = "pd_gravity", label = "PD+g"}]\n')  # fmt: skip
    output = tmp_path / "results"
    code, out, _ = run_cli(capsys, "bench", "--suite", str(suite), "--output", str(output), "--jobs", "2")
    assert code == 0 and "4 episodes (0 diverged, 0 failed)" in out
    rows = (output / "tiny.csv").read_text().splitlines()
    assert len(rows) == 5 and rows[0].startswith("robot,controller,label,task,scenario,seed,rms_error")
    assert "| planar_2r | nominal | circle | PD+g |" in (output / "tiny.md").read_text()
    assert (output / "tiny_planar_2r.png").exists()
    # A second run finds every episode done and appends nothing.
    run_cli(capsys, "bench", "--suite", str(suite), "--output", str(output), "--jobs", "1", "--no-progress")
    assert len((output / "tiny.csv").read_text().splitlines()) == 5


def test_console_script_answers():
    """The installed `armbench` script runs the CLI (skipped when armbench is not pip-installed here)."""
    script = Path(sys.executable).parent / "armbench"
    if not script.exists():
        pytest.skip("armbench is not installed in this interpreter's environment")
    result = subprocess.run([str(script), "list"], capture_output=True, text=True)
    assert result.returncode == 0 and "planar_2r" in result.stdout


def test_bench_moves_a_results_file_of_an_older_version_aside(capsys, tmp_path):
    """A CSV an earlier armbench wrote (other columns) is moved aside intact, not mixed with the new rows."""
    suite = tmp_path / "tiny.toml"
    suite.write_text(
        'name = "tiny"\nrobots = ["planar_2r"]\ntasks = ["step"]\nduration = 0.2\ncontrollers = [{name = "pd"}]\n'
    )
    output = tmp_path / "results"
    output.mkdir()
    old = "robot,controller,rms_error,config_id\nplanar_2r,pid,0.5,old\n"
    (output / "tiny.csv").write_text(old)
    code, _, err = run_cli(capsys, "bench", "--suite", str(suite), "--output", str(output), "--no-progress")
    assert code == 0
    (moved,) = output.glob("tiny.*.stale.csv")
    assert moved.read_text() == old and "moved to" in err
    rows = list(csv.DictReader((output / "tiny.csv").open()))
    assert [row["controller"] for row in rows] == ["pd"]
    assert rows[0]["task"] == "step" and float(rows[0]["rms_error_rad"]) > 0
