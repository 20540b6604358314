"""Galhano's (1992) statistical experiments on the 2R: the conclusions the thesis states, and its figures.

The thesis's plots were lost; what it states in words (000_galhano.md §3, line numbers of the thesis in the
docstrings) is checked here, and the IP95 figures are reproduced independently: by the closed form of
eqs. 4.14-4.16 on the same draws, and by the independent re-run in 000_galhano.md §8 (400 000 draws).
4000 draws per category is the thesis's own sample count (L666).
"""

import numpy as np
import pytest
from test_statistics import galhano_2r_parts, ip95

from armbench.analysis.galhano_experiments import (
    LINK_RATIOS,
    TABLE_3_1,
    joint_space_categories,
    link_lengths,
    link_ratio_kinematics,
    link_ratio_torques,
    manipulability,
    speed_versus_acceleration,
    standard_task_variates,
    task_space_states,
)

THESIS_SAMPLES = 4000
# 000_galhano.md §8: IP95 of qd1, qd2 (rad/s) and qdd1, qdd2 (rad/s^2) for mu = 0.4 ... 1.6, category 1
# (sigma_pd = sigma_pdd = 0.1), 400 000 draws, an implementation independent of armbench's.
RERUN = {
    "qd1": [3.85, 2.95, 2.47, 2.21, 2.02, 1.90, 1.79],
    "qd2": [4.06, 3.31, 3.03, 2.98, 3.01, 3.13, 3.27],
    "qdd1": [16.0, 9.55, 7.13, 6.33, 6.00, 6.05, 6.20],
    "qdd2": [17.2, 11.1, 8.99, 8.45, 8.71, 9.75, 10.9],
}


@pytest.fixture(scope="module")
def kinematics_rows():
    """Returns the E1 link-ratio sweep of the joint rates, category 1, 100 000 draws."""
    return link_ratio_kinematics(samples=100_000, seed=0)


@pytest.fixture(scope="module")
def joint_rows():
    """Returns the E6 joint-space categories of Table 3.2."""
    return joint_space_categories(samples=THESIS_SAMPLES, seed=1)


@pytest.fixture(scope="module")
def task_rows():
    """Returns the E7 task-space categories of Table 3.3."""
    return speed_versus_acceleration(samples=THESIS_SAMPLES, seed=2)


def test_link_ratio_sweep_reproduces_the_independent_rerun(kinematics_rows):
    """Every IP95 of qd and qdd agrees with the independent 400 000-draw re-run of E1."""
    for key, index in (("qd1", 0), ("qd2", 1), ("qdd1", 0), ("qdd2", 1)):
        ours = [getattr(row, key[:-1])[index] for row in kinematics_rows]
        # Both are Monte Carlo estimates (1e5 and 4e5 draws) of heavy-tailed percentiles: ~1 % each.
        np.testing.assert_allclose(ours, RERUN[key], rtol=0.03, err_msg=key)


def test_elbow_rates_are_smallest_at_equal_links_and_shoulder_rates_settle_beyond(kinematics_rows):
    """The elbow's rates are smallest at mu = 1, the shoulder's settle for mu >= 1 (L692).

    IP95 of qd2 and qdd2 has its minimum at mu = 1; qd1 and qdd1 are high for mu < 1 and stabilise beyond.
    """
    ratios = [row.settings["ratio"] for row in kinematics_rows]
    at_one = ratios.index(1.0)
    for name in ("qd", "qdd"):
        elbow = [getattr(row, name)[1] for row in kinematics_rows]
        assert int(np.argmin(elbow)) == at_one, f"{name}2: {elbow}"
        shoulder = np.array([getattr(row, name)[0] for row in kinematics_rows])
        assert np.all(np.diff(shoulder[: at_one + 1]) < 0) and shoulder[0] > 1.5 * shoulder[at_one], shoulder
        # Beyond mu = 1 the shoulder stays within 25 % of its mu = 1 value (qd1 falls by 19 %, qdd1 by 5 %).
        assert np.all(np.abs(shoulder[at_one:] / shoulder[at_one] - 1) < 0.25), shoulder


def test_elbow_angle_density_is_proportional_to_abs_sin_q2_with_maxima_at_plus_minus_half_pi():
    """For p uniform on the annulus, q1 is uniform and q2 has density |S2| / 4 (L679, eq. 2.4).

    Its maxima are at q2 = +-pi/2, its minima at 0 and +-pi.
    """
    variates = standard_task_variates(100_000, seed=3)
    q, _, _ = task_space_states(TABLE_3_1["length"], 0.1, 0.1, variates)
    edges = np.linspace(-np.pi, np.pi, 13)
    counts, _ = np.histogram(q[:, 1], edges)
    expected = len(q) * np.abs(np.cos(edges[1:]) - np.cos(edges[:-1])) / 4  # the integral of |sin| / 4 per bin
    # Poisson noise of the bins: 5 sigma of sqrt(expected).
    assert np.all(np.abs(counts - expected) < 5 * np.sqrt(expected)), (counts, expected)
    assert set(np.argsort(counts)[-4:]) == {2, 3, 8, 9}  # the bins either side of -pi/2 and of +pi/2
    np.testing.assert_allclose(np.histogram(q[:, 0], edges)[0], len(q) / 12, rtol=0.05)


def test_manipulability_is_largest_at_equal_links_and_a_right_angle_elbow():
    """MuJoCo's |det J| is l1 l2 |S2|, largest at mu = 1 and q2 = +-pi/2 (eqs. 2.7-2.8).

    For l1 + l2 = 0.6 m its maximum is 0.09 m^2.
    """
    q2 = np.linspace(-np.pi, np.pi, 73)
    grid = manipulability(LINK_RATIOS, q2, q1=0.4)
    lengths = np.array([link_lengths(ratio) for ratio in LINK_RATIOS])
    np.testing.assert_allclose(grid, np.outer(lengths[:, 0] * lengths[:, 1], np.abs(np.sin(q2))), atol=1e-12)
    best = np.argwhere(grid >= grid.max() - 1e-12)
    assert {LINK_RATIOS[r] for r, _ in best} == {1.0}
    np.testing.assert_allclose(sorted(q2[c] for _, c in best), [-np.pi / 2, np.pi / 2], atol=1e-12)
    np.testing.assert_allclose(grid.max(), 0.09, rtol=1e-12)


def test_gravity_is_always_a_significant_share_of_the_torque(joint_rows):
    """In each of Table 3.2's 16 categories, gravity's IP95 is at least 10 % of the total's (L1662).

    That holds at both joints; the least share measured is 12 %, at the elbow when qd1 is large.
    """
    for number, row in enumerate(joint_rows, start=1):
        share = row.torque["gravity"] / row.torque["total"]
        assert np.all(share >= 0.10), f"category {number} {row.settings}: gravity share {share}"


def test_each_joints_coriolis_torque_is_driven_by_the_other_joints_speed(joint_rows):
    """T_C2 depends only on qd1; T_C1 mostly on qd2; at high speed both totals ignore qdd (L1615-L1623, L1643)."""
    by_speed = {}
    for row in joint_rows:
        key = (row.settings["qd1_sigma"], row.settings["qd2_sigma"])
        by_speed.setdefault(key, []).append(row)
        # T_C2 = l1 A2 S2 qd1^2: the same for every category with the same sigma_qd1 (the same draws).
        same_qd1 = [r for r in joint_rows if r.settings["qd1_sigma"] == row.settings["qd1_sigma"]]
        np.testing.assert_allclose([r.torque["coriolis"][1] for r in same_qd1], row.torque["coriolis"][1], rtol=1e-12)
    slow_1, slow_2 = by_speed[(0.1, 10.0)][0], by_speed[(10.0, 0.1)][0]
    assert slow_1.torque["coriolis"][0] > 50 * slow_2.torque["coriolis"][0]  # T_C1: qd2 = 10 vs qd1 = 10
    assert slow_2.torque["coriolis"][1] > 50 * slow_1.torque["coriolis"][1]  # T_C2: qd1 = 10 vs qd2 = 10
    for rows in (by_speed[(10.0, 10.0)], by_speed[(0.1, 10.0)]):
        totals = np.array([row.torque["total"][0] for row in rows])  # the four qdd categories
        assert np.ptp(totals) < 0.05 * totals.mean(), totals


def test_high_task_space_speed_costs_far_more_than_high_acceleration(task_rows):
    """A high task-space speed costs far more torque than a high acceleration (L693-L696, L1713-L1718).

    Swapping sigma_pd and sigma_pdd always favours acceleration, by more than 10x at 10 against 0.1
    (measured 190x and 130x); qd ignores pdd, qdd follows pdd only at low speed; at low pd and pdd gravity
    dominates.
    """
    rows = {(row.settings["speed_sigma"], row.settings["acceleration_sigma"]): row for row in task_rows}
    for (speed, acceleration), row in rows.items():
        if speed > acceleration:
            swapped = rows[(acceleration, speed)]
            assert np.all(row.torque["total"] > swapped.torque["total"]), (speed, acceleration)
    assert np.all(rows[(10.0, 0.1)].torque["total"] > 10 * rows[(0.1, 10.0)].torque["total"])
    for speed in (0.1, 1.0, 10.0):
        np.testing.assert_array_equal(rows[(speed, 0.1)].qd, rows[(speed, 10.0)].qd)
    assert np.all(rows[(0.1, 10.0)].qdd > 10 * rows[(0.1, 0.1)].qdd)
    np.testing.assert_allclose(rows[(10.0, 10.0)].qdd, rows[(10.0, 0.1)].qdd, rtol=0.01)
    low = rows[(0.1, 0.1)].torque
    assert np.all(low["gravity"] > 10 * (low["inertial"] + low["coriolis"]))


@pytest.mark.parametrize("ratio", [0.4, 1.0, 1.6])
def test_link_ratio_torque_ip95_equals_the_closed_form_of_the_scaled_arm(ratio):
    """Each torque part's IP95 of the sweep equals eqs. 4.14-4.16 of the rod-scaled arm on the same draws."""
    samples, seed = 2000, 5
    row = link_ratio_torques(ratios=(ratio,), samples=samples, seed=seed)[0]
    lengths = link_lengths(ratio)
    scale = np.array(lengths) / 0.3
    q, qd, qdd = task_space_states(lengths, 1.0, 1.0, standard_task_variates(samples, seed))
    expected = galhano_2r_parts(q, qd, qdd, lengths, tuple(np.array(TABLE_3_1["mass"]) * scale),
                                tuple(np.array(TABLE_3_1["inertia"]) * scale**3))  # fmt: skip
    expected["total"] = sum(expected.values())
    for part, values in expected.items():
        np.testing.assert_allclose(row.torque[part], ip95(values), rtol=1e-9, err_msg=part)
    np.testing.assert_allclose(row.qd, ip95(qd), rtol=1e-12)


def test_speed_versus_acceleration_ip95_equals_the_closed_form(task_rows):
    """The E7 IP95 figures equal eqs. 4.14-4.16 on the same draws, for every category."""
    variates = standard_task_variates(THESIS_SAMPLES, seed=2)
    for row in task_rows:
        states = task_space_states(TABLE_3_1["length"], row.settings["speed_sigma"],
                                   row.settings["acceleration_sigma"], variates)  # fmt: skip
        expected = galhano_2r_parts(*states)
        for part, values in expected.items():
            np.testing.assert_allclose(row.torque[part], ip95(values), rtol=1e-9, err_msg=f"{row.settings} {part}")
