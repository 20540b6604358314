"""Graded sweeps: the level x law x seed grid, success fractions, robustness scores, and their errors."""

import numpy as np
import pytest

from armbench.benchmarks.runner import results_path, run_episodes
from armbench.benchmarks.sweep import (
    Sweep,
    load_sweep_set,
    parse_levels,
    parse_sweep_set,
    robustness_scores,
    summarize,
)
from armbench.cli import main


def tiny_sweep(**changes):
    """Returns a 2-level, 2-law, 2-seed model-error sweep on the 2R circle, 0.3 s per episode."""
    values = dict(robot="planar_2r", task="circle", controllers=("computed_torque", "pd"), vary="model_error.size",
                  levels=(0.0, 0.4), seeds=(0, 1), duration=0.3, threshold=1.0)  # fmt: skip
    return Sweep(**{**values, **changes})


def test_levels_are_evenly_spaced_with_both_ends():
    """0:0.5:6 is 0, 0.1, ..., 0.5 (the numbers typed, not float noise); a list is taken as it is."""
    assert parse_levels("0:0.5:6") == (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
    assert parse_levels([1, 2.5]) == (1.0, 2.5)
    for bad in ("0:1", "a:b:c", "0:1:0", "0:nan:3"):
        with pytest.raises(ValueError, match="levels"):
            parse_levels(bad)


def test_a_sweep_runs_every_level_law_and_seed_and_its_success_is_counted_from_the_rows(tmp_path):
    """The summary's success fractions are the fraction of rows under the threshold, recounted by hand."""
    sweep = tiny_sweep()
    rows = run_episodes(sweep.episodes(), results_path(tmp_path, sweep.name), progress=False)
    assert len(rows) == 2 * (1 + 2)  # two laws; the nominal level is deterministic: one seed
    assert {row["scenario"] for row in rows} == {"nominal", "model_error(size=0.4)"}
    summary = summarize(sweep, rows)
    for i, law in enumerate(sweep.controllers):
        for j, scenario in enumerate(("nominal", "model_error(size=0.4)")):
            cell = [row for row in rows if row["controller"] == law and row["scenario"] == scenario]
            values = [float(row["tool_rms_error_mm"]) for row in cell]
            assert summary.success[i, j] == np.mean([value <= 1.0 for value in values])
            assert summary.means[i, j] == pytest.approx(np.mean(values))
    assert summary.score[0] == pytest.approx(summary.success[0].mean())
    # Computed torque with the exact model tracks the circle to far below a millimetre; PD does not.
    assert summary.success[0, 0] == 1.0 and summary.success[1, 0] == 0.0


def test_robustness_score_is_the_mean_success_over_the_sweeps():
    """Two sweeps with success 1 and 0.5 for a law score it 0.75."""

    class Summary:
        def __init__(self, score):
            self.sweep = tiny_sweep()
            self.score = np.array(score)

    assert robustness_scores([Summary([1.0, 0.0]), Summary([0.5, 0.25])]) == {"computed_torque": 0.75, "pd": 0.125}


@pytest.mark.parametrize("changes, message", [
    ({"vary": "model_error.bogus"}, "cannot vary 'model_error.bogus'; valid scenario parameters"),
    ({"vary": "wind.speed"}, "cannot vary 'wind.speed'"),
    ({"levels": (0.0, 2.0)}, "model_error"),
    ({"controllers": ("nope",)}, "unknown controller 'nope'"),
    ({"task": "juggle"}, "unknown task 'juggle'"),
    ({"metric": "happiness", "threshold": None}, "unknown metric 'happiness'"),
    ({"metric": "energy", "threshold": None}, "no default success threshold"),
])  # fmt: skip
def test_a_bad_sweep_is_refused_naming_the_bad_value(changes, message):
    """Unknown parameters, out-of-range levels, unknown laws, tasks and metrics are clear errors."""
    with pytest.raises(ValueError, match=message):
        tiny_sweep(**changes)


def test_the_shipped_robustness_set_parses_with_a_valid_level_for_every_sweep():
    """The robustness set's sweeps are valid: every parameter exists and every level is in range."""
    sweep_set = load_sweep_set("robustness")
    assert len(sweep_set.sweeps) >= 5
    assert {sweep.vary.split(".")[0] for sweep in sweep_set.sweeps} >= {"model_error", "delay", "torque_noise"}
    with pytest.raises(ValueError, match="unknown sweep set key"):
        parse_sweep_set({"robot": "puma560", "task": "circle", "controllers": ["pd"], "sweeps": [], "colour": 1})


def test_the_sweep_command_writes_its_csv_and_plot_and_prints_the_scores(capsys, tmp_path):
    """The sweep command prints a line per law with its score and writes the results and the plot."""
    code = main(["sweep", "planar_2r", "-c", "computed_torque", "-c", "pd", "-t", "circle", "--vary",
                 "delay.periods", "--levels", "0:2:2", "--seeds", "1", "--duration", "0.2", "--threshold", "1",
                 "--output", str(tmp_path), "--jobs", "1", "--no-progress"])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0
    assert "computed_torque" in out and "score" in out
    assert (tmp_path / "sweep_planar_2r_circle_delay.periods.csv").exists()
    assert (tmp_path / "sweep_planar_2r_circle_delay.periods.png").stat().st_size > 1000
