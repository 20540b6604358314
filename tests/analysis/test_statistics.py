"""Torque statistics (armbench.analysis.statistics, .sampling) against closed forms and their plain reference paths."""

import json

import mujoco
import numpy as np
import pytest

from armbench.analysis.sampling import draw_states, joint_ranges, joint_states_from_task, task_ranges
from armbench.analysis.statistics import PARTS, torque_parts, torque_parts_plain, torque_statistics
from armbench.cli import main
from armbench.dynamics import GalhanoPuma560, RobotModel
from armbench.envs.kinematics import planar_2r
from armbench.envs.plant import build_plant_spec
from armbench.envs.robots import get_robot
from armbench.envs.scenarios import get_scenario

# Table 3.1 and the planar_2r README's assumptions (centres of mass at mid-link, no payload).
L1, L2, M1, M2, I1, I2, R1, R2, GRAVITY = 0.3, 0.3, 2.16, 1.68, 0.01755, 0.01324, 0.15, 0.15, 9.81


def galhano_2r_parts(q, qd, qdd, lengths=(L1, L2), masses=(M1, M2), inertias=(I1, I2)):
    """Returns the inertial, Coriolis and gravity torques of eqs. 4.14-4.16 (m0 = 0), vectorised, each (N, 2)."""
    (l1, l2), (m1, m2), (i1, i2) = lengths, masses, inertias
    r1, r2 = l1 / 2, l2 / 2
    c2, s2, c1, c12 = np.cos(q[:, 1]), np.sin(q[:, 1]), np.cos(q[:, 0]), np.cos(q[:, 0] + q[:, 1])
    a2, j1, j2 = m2 * r2, i1 + m1 * r1**2, i2 + m2 * r2**2
    d11, d12, d22 = j1 + j2 + m2 * l1**2 + 2 * l1 * a2 * c2, j2 + l1 * a2 * c2, j2
    inertial = np.column_stack([d11 * qdd[:, 0] + d12 * qdd[:, 1], d12 * qdd[:, 0] + d22 * qdd[:, 1]])
    velocity = l1 * a2 * s2
    coriolis = np.column_stack([-velocity * (2 * qd[:, 0] * qd[:, 1] + qd[:, 1] ** 2), velocity * qd[:, 0] ** 2])
    gravity = GRAVITY * np.column_stack([(m1 * r1 + m2 * l1) * c1 + a2 * c12, a2 * c12])
    return {"inertial": inertial, "coriolis": coriolis, "gravity": gravity}


def ip95(values):
    """Returns P97.5 - P2.5 per column, the percentiles interpolated linearly between order statistics by hand."""
    ordered = np.sort(values, axis=0)

    def percentile(p):
        position = p / 100 * (len(ordered) - 1)
        below = int(np.floor(position))
        above = min(below + 1, len(ordered) - 1)
        return ordered[below] + (position - below) * (ordered[above] - ordered[below])

    return percentile(97.5) - percentile(2.5)


def _model(robot: str) -> mujoco.MjModel:
    return build_plant_spec(get_robot(robot), get_scenario("nominal")).compile()


@pytest.mark.parametrize("space", ["joint", "task"])
def test_2r_ip95_equals_galhanos_closed_form_on_the_same_draws(space):
    """Every part's IP95 from torque_statistics equals eqs. 4.14-4.16 evaluated on the same seeded draws."""
    robot, seed, count = get_robot("planar_2r"), 7, 3000
    model = _model("planar_2r")
    rng = np.random.default_rng(seed)
    home = model.key("home").qpos.copy()
    if space == "joint":
        q, qd, qdd = draw_states(joint_ranges(robot, model), "uniform", count, rng)
    else:
        x, xd, xdd = draw_states(task_ranges(robot, home), "uniform", count, rng)
        q, qd, qdd, reachable = joint_states_from_task(robot.task_space, x, xd, xdd, home, np.ones(2, bool))
        assert reachable.all()  # the default box of 0.1 m about home is inside the workspace
    stats = torque_statistics("planar_2r", samples=count, space=space, seed=seed)
    expected = galhano_2r_parts(q, qd, qdd)
    expected["total"] = sum(expected.values())
    for part, values in expected.items():
        # The same states through MuJoCo and through the closed form: round-off only.
        np.testing.assert_allclose(stats.parts[part]["ip95"], ip95(values), rtol=1e-9, err_msg=part)
    assert stats.rejected == 0 and np.all(stats.parts["friction"]["ip95"] == 0)  # the 2R has no friction


def test_2r_gravity_ip95_of_the_elbow_is_the_arcsine_law():
    """The elbow's gravity IP95 follows the arcsine law of cos(q1 + q2).

    With q uniform on [-pi, pi]^2, q1 + q2 is uniform mod 2 pi, so G2 = g A2 cos(q12) has
    IP95 = 2 g A2 cos(pi / 40) exactly in the limit (A2 = m2 r2).
    """
    stats = torque_statistics("planar_2r", samples=20_000, seed=3)
    expected = 2 * GRAVITY * M2 * R2 * np.cos(np.pi / 40)
    # Near P97.5 the arcsine density is 1 / (pi sqrt(1 - x^2)) per unit of x / (g A2): the percentile of 2e4
    # draws has a standard deviation of ~0.1 % there.
    np.testing.assert_allclose(stats.parts["gravity"]["ip95"][1], expected, rtol=5e-3)


@pytest.mark.parametrize("robot", ["planar_2r", "puma560", "roboturb"])
def test_serial_fast_path_equals_the_protocol_loop(robot):
    """torque_parts' lean MuJoCo loop gives the protocol's M qdd, bias - g, g and f at every state."""
    model = RobotModel(_model(robot), get_robot(robot).joints)
    ranges = joint_ranges(get_robot(robot), model.model)
    q, qd, qdd = draw_states(ranges, "normal", 40, np.random.default_rng(1))
    fast, fast_valid = torque_parts(model, q, qd, qdd)
    plain, plain_valid = torque_parts_plain(model, q, qd, qdd)
    assert fast_valid.all() and plain_valid.all()
    for part in PARTS:
        np.testing.assert_allclose(fast[part], plain[part], rtol=0, atol=1e-10, err_msg=part)


def test_vectorised_simplified_model_equals_the_protocol_loop():
    """The batched Table 2.2 path equals the same model evaluated state by state."""
    model = GalhanoPuma560(_model("puma560"), get_robot("puma560").joints)
    q, qd, qdd = draw_states(joint_ranges(get_robot("puma560"), model.model), "uniform", 40, np.random.default_rng(2))
    fast, _ = torque_parts(model, q, qd, qdd)
    plain, _ = torque_parts_plain(model, q, qd, qdd)
    for part in PARTS:
        np.testing.assert_allclose(fast[part], plain[part], rtol=0, atol=1e-12, err_msg=part)


@pytest.mark.parametrize(("step", "tolerance"), [(1e-3, 1e-3), (1e-4, 1e-6)])
def test_task_space_draws_match_the_2r_closed_form_rates(step, tolerance):
    """Central differences through the IK give eqs. 4.11b-c's qd and qdd.

    The error is the truncation h^2 |d3q/dt3| / 6 (which reaches ~1e2 rad/s^3 near the singular draws) plus a
    round-off 1e-16 / h^2: 1e-3 relative at the shipped h = 1 ms, 1e-6 at h = 0.1 ms.
    """
    robot = get_robot("planar_2r")
    home = _model("planar_2r").key("home").qpos.copy()
    x, xd, xdd = draw_states(task_ranges(robot, home), "normal", 200, np.random.default_rng(3))
    q, qd, qdd, reachable = joint_states_from_task(robot.task_space, x, xd, xdd, home, np.ones(2, bool), step)
    expected_qd, expected_qdd = planar_2r.inverse_rates(q[reachable], xd[reachable], xdd[reachable])
    np.testing.assert_allclose(planar_2r.forward_kinematics(q[reachable]), x[reachable], rtol=0, atol=1e-12)
    np.testing.assert_allclose(qd[reachable], expected_qd, rtol=tolerance, atol=tolerance)
    np.testing.assert_allclose(qdd[reachable], expected_qdd, rtol=tolerance, atol=tolerance)


def test_draws_follow_the_documented_distributions():
    """Draws follow the module docstring's distributions.

    Uniform draws stay in their box with the uniform's variance; normal ones have sigma = h / 2 and q is
    truncated to the joint range.
    """
    robot, model = get_robot("puma560"), _model("puma560")
    ranges = joint_ranges(robot, model)
    q, qd, qdd = draw_states(ranges, "uniform", 50_000, np.random.default_rng(4))
    assert np.all(q >= ranges.low) and np.all(q <= ranges.high)
    # Standard deviation of a uniform on +-h is h / sqrt(3); 5e4 draws estimate it to ~0.3 %.
    np.testing.assert_allclose(qd.std(axis=0), ranges.speed / np.sqrt(3), rtol=0.02)
    np.testing.assert_allclose(ranges.acceleration, ranges.speed / 0.5)
    q, qd, qdd = draw_states(ranges, "normal", 50_000, np.random.default_rng(5))
    assert np.all(q >= ranges.low) and np.all(q <= ranges.high)
    np.testing.assert_allclose(qdd.std(axis=0), ranges.acceleration / 2, rtol=0.02)
    # The Roboturb planar model's source gives joint speed limits; they are the speed ranges.
    planar = joint_ranges(get_robot("roboturb_planar"), _model("roboturb_planar"))
    np.testing.assert_array_equal(planar.speed, [0.2, 4.0, 5.0, 5.0])


def test_closed_chain_statistics_run_in_task_space_and_refuse_the_joint_space():
    """The 3-RRR defaults to task-space draws (closure solved per draw); joint-space draws are refused."""
    stats = torque_statistics("parallel_3rrr", samples=30, seed=1)
    assert stats.space == "task" and all(np.isfinite(v["ip95"]).all() for v in stats.parts.values())
    with pytest.raises(ValueError, match="closed chain"):
        torque_statistics("parallel_3rrr", samples=10, space="joint")


def test_statistics_of_the_simplified_puma_differ_from_the_full_model_where_table_2_2_does():
    """Through the same draws, Table 2.2 differs from the full model where its constants do.

    The shoulder's inertial IP95 is about D22's 6.79 / 4.43 higher; the friction is the same.
    """
    exact = torque_statistics("puma560", samples=20_000, seed=2)
    table = torque_statistics("puma560", samples=20_000, seed=2, model="galhano_table_2_2")
    np.testing.assert_array_equal(table.parts["friction"]["ip95"], exact.parts["friction"]["ip95"])
    ratio = table.parts["inertial"]["ip95"][1] / exact.parts["inertial"]["ip95"][1]
    # D22 = 6.79 + 0.744 S3 against our 4.43 + 0.77 S3 (README "Galhano's Table 2.2"): 1.45 with the D23 coupling.
    assert 1.3 < ratio < 1.6, ratio


def test_cli_prints_strict_json_and_writes_the_plot(capsys, tmp_path):
    """``armbench statistics ... --json --plot`` prints one strict JSON object and writes the figure."""
    plot = tmp_path / "statistics.png"
    assert main(["statistics", "planar_2r", "--samples", "500", "--json", "--plot", str(plot), "--seed", "4"]) == 0
    result = json.loads(capsys.readouterr().out, parse_constant=lambda name: pytest.fail(f"non-strict {name}"))
    assert result["robot"] == "planar_2r" and result["samples"] == 500 and result["plot"] == str(plot)
    assert set(result["parts"]) == {*PARTS, "total"} and len(result["parts"]["gravity"]["ip95"]) == 2
    assert plot.stat().st_size > 10_000
    assert main(["statistics", "planar_2r", "--speed", "fast"]) == 2
    assert "--speed must be a number" in capsys.readouterr().err


def test_cli_rejects_what_the_statistics_cannot_do(capsys):
    """Unknown models and robots without a task space fail with a one-line error naming the choices."""
    assert main(["statistics", "planar_2r", "--model", "galhano_table_2_2", "--samples", "10"]) == 2
    assert "describes puma560, not planar_2r" in capsys.readouterr().err
    assert main(["statistics", "puma560", "--model", "nope", "--samples", "10"]) == 2
    assert "valid: galhano_table_2_2" in capsys.readouterr().err
