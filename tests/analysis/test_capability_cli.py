"""armbench capability: the JSON answer, the polygon plot and the one-line errors."""

import json

import pytest

from armbench.cli import main


def run_json(capsys, *argv: str) -> dict:
    """Returns the JSON answer of ``armbench capability ARGV --json``."""
    assert main(["capability", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_default_3rrr_answer_has_every_field_and_is_verified(capsys):
    """Home pose, every mode searched: 46.46 N (Table 7.4), MuJoCo agreeing within 0.1 %."""
    result = run_json(capsys, "parallel_3rrr")
    assert result["force"] == pytest.approx(46.46, abs=0.01)
    assert result["direction"] == 0.0 and result["mode"] in ("a", "b")
    assert set(result["joint_torques"]) == {"a1_joint", "a2_joint", "a3_joint"}
    assert result["saturated"] == ["a3_joint"]
    assert len(result["configuration"]) == 7 and result["pose"]["y"] == pytest.approx(0.1443376, abs=1e-7)
    assert result["verified_force"] == pytest.approx(result["force"], rel=1e-3)


def test_prrr_with_a_pinned_rail_and_a_free_moment(capsys):
    """--fix and --free reach the search: rail at 0.3 m, elbow-down, M_z free (Table 7.13's 50.0 N, and more)."""
    held = run_json(capsys, "roboturb_planar", "--mode", "down", "--fix", "rail=0.3")
    free = run_json(capsys, "roboturb_planar", "--mode", "down", "--fix", "rail=0.3", "--free", "secondary_moment")
    assert held["force"] == pytest.approx(50.0, abs=0.01) and held["redundancy"] == {"rail": 0.3}
    assert free["force"] > held["force"] and free["secondary_moment"][0] != 0.0
    assert free["verified_force"] == pytest.approx(free["force"], rel=1e-3)


def test_pose_box_and_direction_options(capsys):
    """--pose, --free position with --box, --direction in degrees (the 3-RRR's 60 degree symmetry)."""
    boxed = run_json(capsys, "parallel_3rrr", "--mode", "mmm", "--free", "position", "--box", "0.2:0.3,0.094:0.194")
    assert boxed["force"] == pytest.approx(56.87, abs=0.02) and boxed["pose"]["x"] == pytest.approx(0.2)
    turned = run_json(
        capsys, "parallel_3rrr", "--mode", "d", "--direction", "60", "--pose", "0.25,0.14433756729740643,0"
    )
    assert turned["force"] == pytest.approx(44.77, abs=0.01)


def test_plot_writes_the_polygon(capsys, tmp_path):
    """--plot writes the polygon PNG and says where."""
    path = tmp_path / "polygon.png"
    assert main(["capability", "parallel_3rrr", "--mode", "d", "--plot", str(path)]) == 0
    assert path.stat().st_size > 10_000 and "polygon written" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["sasaki_5dof"], "unknown robot 'sasaki_5dof' for capability; valid robots: parallel_3rrr, roboturb_planar"),
        (["parallel_3rrr", "--variant", "4rrr"], "unknown variant '4rrr' of parallel_3rrr; valid variants: b_actuated"),
        (["parallel_3rrr", "--mode", "z"], "unknown mode 'z' for parallel_3rrr; valid modes: a, b, c"),
        (
            ["planar_2r", "--free", "orientation"],
            "cannot free 'orientation' on planar_2r; valid: position, secondary_force",
        ),
        (["roboturb_planar", "--fix", "d1=0"], "unknown coordinate 'd1' to fix on roboturb_planar; valid: rail"),
        (["roboturb_planar", "--fix", "rail"], "--fix 'rail' must look like NAME=VALUE"),
        (["parallel_3rrr", "--free", "position", "--box", "0.2,0.3"], "--box '0.2,0.3' must look like x0:x1,y0:y1"),
        (["parallel_3rrr", "--pose", "0.25,0.1"], "pose must give x, y, phi (3 values)"),
    ],
)
def test_bad_values_are_one_line_errors_listing_the_valid_ones(capsys, argv, message):
    """Exit status 2 and one line on stderr that names the bad value and the valid ones."""
    assert main(["capability", *argv]) == 2
    error = capsys.readouterr().err
    assert message in error and error.count("\n") == 1, error
