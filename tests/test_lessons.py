"""The lessons in docs/lessons/: each runs (short), writes its figure, and prints numbers that bear out its claim.

The checks read the numbers the lesson prints, as a student would, and hold them to the claim the lesson
makes in its docstring and first printed line.
"""

import importlib.util
import re
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

LESSONS = Path(__file__).resolve().parents[1] / "docs" / "lessons"
NUMBER = re.compile(r"^\s+(?P<label>.+?) = (?P<value>[-+]?\d[\d.]*(?:e[-+]?\d+)?)", re.MULTILINE)


def printed_numbers(text: str) -> dict[str, float]:
    """Returns label -> number for every printed line '  <label> = <number> ...'."""
    return {match["label"]: float(match["value"]) for match in NUMBER.finditer(text)}


def pd_gravity_sag(n):
    """PD's sag is Kp^-1 g at the sagged posture; PD+gravity leaves (almost) none."""
    for joint in ("shoulder", "elbow"):
        sag, predicted = n[f"PD steady-state error, {joint}"], n[f"predicted sag Kp^-1 g, {joint}"]
        assert abs(sag) > 0.05  # the 2R sags by a tenth of a radian or so: a visible effect
        assert sag == pytest.approx(predicted, abs=2e-4)  # printed to 4 decimals; settled within 1.5 s
        assert n["PD+gravity steady-state error"] < 1e-3 * abs(sag)


def computed_torque_error_dynamics(n):
    """The measured error follows the closed form of e'' + Kd e' + Kp e = 0 within 1 % of the step."""
    assert n["torque saturation ratio"] == 0  # a saturated torque would break the linear dynamics
    for joint in ("shoulder", "elbow"):
        assert abs(n[f"step e0, {joint}"]) > 0.1
        # The sampled loop's residual is first order in the 1 ms period: 0.3 % measured.
        assert n[f"max |e - closed form| / |e0|, {joint}"] < 0.01


def wrong_model_and_slotine_li(n):
    """A 30 % wrong model costs computed torque over 10x; Slotine-Li is over 10x better than that."""
    exact = n["late RMS error, computed torque, exact model"]
    wrong = n["late RMS error, computed torque, 30 % wrong model"]
    adaptive = n["late RMS error, Slotine-Li, same wrong start"]
    assert wrong > 10 * exact and wrong > 10 * adaptive
    assert n["cost of the wrong model (error ratio)"] == pytest.approx(wrong / exact, rel=0.05)
    assert n["Slotine-Li gain over wrong computed torque (error ratio)"] == pytest.approx(wrong / adaptive, rel=0.05)


def sliding_mode_chattering(n):
    """Layers thinner than the designed one chatter: the torque varies over 10x faster."""
    designed = n["elbow torque variation, layer 1x thinner"]
    for factor in (6, 12):
        assert n[f"elbow torque variation, layer {factor}x thinner"] > 10 * designed
        assert n[f"RMS error, layer {factor}x thinner"] > 0.2 * n["RMS error, layer 1x thinner"]  # no free lunch
    assert n["chattering ratio, 12x thinner layer vs designed"] > 10


def sampling_22ms(n):
    """22 ms degrades tracking about in proportion to T and makes the fast gains' linear loop unstable."""
    assert n["spectral radius, 22 ms, fast gains"] > 1
    for case in ("1 ms, default gains", "1 ms, fast gains", "22 ms, default gains"):
        assert n[f"spectral radius, {case}"] < 1
        assert n[f"torque saturation ratio, {case}"] == 0
    assert n["torque saturation ratio, 22 ms, fast gains"] > 0.1  # the oscillation runs into the limits
    assert n["RMS error, 22 ms, fast gains"] > n["RMS error, 22 ms, default gains"]
    assert 5 < n["error ratio 22 ms / 1 ms, default gains"] < 50  # first order: 22 times the period


CASES = {
    "01_pd_gravity_sag.py": (1.5, pd_gravity_sag),
    "02_computed_torque_error_dynamics.py": (0.5, computed_torque_error_dynamics),
    "03_wrong_model_and_slotine_li.py": (2.0, wrong_model_and_slotine_li),
    "04_sliding_mode_chattering.py": (1.0, sliding_mode_chattering),
    "05_sampling_22ms.py": (2.0, sampling_22ms),
}


def test_every_lesson_is_tested_and_listed_in_the_readme():
    """Each script in docs/lessons/ has a case here and a line in the lessons' README."""
    scripts = sorted(path.name for path in LESSONS.glob("*.py"))
    assert scripts == sorted(CASES)
    readme = (LESSONS / "README.md").read_text()
    for script in scripts:
        assert script in readme, script


@pytest.mark.parametrize("script", sorted(CASES))
def test_lesson_writes_its_figure_and_prints_numbers_that_bear_out_its_claim(script, tmp_path, capsys):
    """The lesson runs with a short duration, writes a non-blank PNG and its printed numbers hold its claim."""
    duration, claim = CASES[script]
    spec = importlib.util.spec_from_file_location(f"lesson_{script[:2]}", LESSONS / script)
    lesson = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(lesson)
    figure = tmp_path / "figure.png"
    lesson.main(["--duration", str(duration), "--output", str(figure)])
    out = capsys.readouterr().out
    assert f"figure written to {figure}" in out
    image = matplotlib.image.imread(figure)
    assert image.shape[0] > 200 and np.std(image[..., :3]) > 0.05  # a drawn figure, not a blank page
    claim(printed_numbers(out))
