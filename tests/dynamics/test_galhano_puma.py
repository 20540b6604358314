"""GalhanoPuma560 (Galhano 1992, Table 2.2 as a controller's belief) against the test's transcription of the table."""

import mujoco
import numpy as np
import pytest
from galhano_table_2_2 import TABLE_2_2_OFFSET, table_2_2

from armbench.benchmarks.episode import RunConfig, controller_model_for, make_env, run_episode
from armbench.benchmarks.suite import parse_suite
from armbench.dynamics import (
    DynamicsModel,
    GalhanoPuma560,
    RobotModel,
    fitted_galhano_puma560,
    simplified_model_for,
)
from armbench.envs.plant import build_plant_spec
from armbench.envs.robots import get_robot
from armbench.envs.scenarios import get_scenario

PUMA = get_robot("puma560")


@pytest.fixture(scope="module")
def mjcf() -> mujoco.MjModel:
    """Returns the compiled PUMA 560 MJCF."""
    return build_plant_spec(PUMA, get_scenario("nominal")).compile()


@pytest.fixture(scope="module")
def model(mjcf) -> GalhanoPuma560:
    """Returns the model with Table 2.2's printed constants."""
    return GalhanoPuma560(mjcf, PUMA.joints)


def _states(count: int, seed: int):
    """Returns random (q, qd, qdd, v) over the joint ranges and a few rad/s."""
    rng = np.random.default_rng(seed)
    return [tuple(rng.uniform(-a, a, 6) for a in (np.pi, 2.0, 3.0, 2.0)) for _ in range(count)]


def test_mass_matrix_coriolis_and_gravity_equal_the_transcription_of_table_2_2(model):
    """D(q), C(q, qd) qd and g(q) equal the term-by-term transcription at the table's angles (ours + offset)."""
    for q, qd, qdd, _ in _states(100, seed=1):
        d, coriolis, gravity = table_2_2(q + TABLE_2_2_OFFSET, qd, qdd)
        # Same numbers, different arithmetic order: round-off only.
        np.testing.assert_allclose(model.mass_matrix(q), d, rtol=0, atol=1e-12, err_msg=f"D at {q}")
        np.testing.assert_allclose(model.coriolis(q, qd, qd), coriolis, rtol=0, atol=1e-12, err_msg=f"C qd at {q}")
        np.testing.assert_allclose(model.gravity(q), gravity, rtol=0, atol=1e-12, err_msg=f"g at {q}")
        np.testing.assert_allclose(model.bias(q, qd), coriolis + gravity, rtol=0, atol=1e-12)


def test_it_satisfies_the_dynamics_protocol(model):
    """The runtime-checkable DynamicsModel protocol accepts it."""
    assert isinstance(model, DynamicsModel)
    assert model.n == 6 and model.joints == PUMA.joints
    assert len(model.parameter_names()) == len(model.parameters()) == 34 + 12


def test_regressor_times_parameters_is_its_own_inverse_dynamics(model):
    """Y(q, qd, v, a) theta = D a + C(q, qd) v + g + f(v), and Y(q, qd, qd, qdd) theta = inverse_dynamics."""
    theta = model.parameters()
    for q, qd, qdd, v in _states(50, seed=2):
        expected = model.mass_matrix(q) @ qdd + model.coriolis(q, qd, v) + model.gravity(q) + model.friction(q, v)
        # Sums of ~100 products of O(10) numbers: 1e-9 N m is far above their round-off.
        np.testing.assert_allclose(model.regressor(q, qd, v, qdd) @ theta, expected, rtol=0, atol=1e-9)
        np.testing.assert_allclose(
            model.regressor(q, qd, qd, qdd) @ theta, model.inverse_dynamics(q, qd, qdd), rtol=0, atol=1e-9
        )


def test_coriolis_is_the_polarization_of_the_tables_velocity_products(model):
    """C(q, qd) v = [c(q, qd + v) - c(q, qd - v)] / 4 with c the transcription's velocity products."""
    for q, qd, qdd, v in _states(30, seed=3):
        plus = table_2_2(q + TABLE_2_2_OFFSET, qd + v, qdd)[1]
        minus = table_2_2(q + TABLE_2_2_OFFSET, qd - v, qdd)[1]
        np.testing.assert_allclose(model.coriolis(q, qd, v), (plus - minus) / 4, rtol=0, atol=1e-12)


def test_mdot_minus_2c_is_skew_but_for_the_terms_the_pruning_kept_in_c_and_dropped_from_d(model):
    """dD/dt - 2C is skew-symmetric except where the pruning dropped a term from D but kept its C counterpart.

    With S = dD/dt - (C + C'), the symmetric part of dD/dt - 2C: D11 dropped the terms whose derivatives
    2C1[1,2] and 2C1[1,3] keep as -0.0213 (1 - 2 S23^2) and 0.022 C2 S23, so along qd = e3
    S11 = -0.022 C2 S23 + 0.0213 (1 - 2 S23^2), along e2 S11 = 0.0213 (1 - 2 S23^2); every other entry of S
    (the wrist terms 2C1[1,4], 2C1[1,5] whose D11 terms were dropped, ...) stays below that pair's
    0.0433 kg m^2 per rad/s.
    """
    for q, _, _, _ in _states(50, seed=4):
        t = q + TABLE_2_2_OFFSET
        c2, s23 = np.cos(t[1]), np.sin(t[1] + t[2])
        expected = {1: 0.0213 * (1 - 2 * s23**2), 2: -0.022 * c2 * s23 + 0.0213 * (1 - 2 * s23**2)}
        for axis in range(6):
            qd = np.eye(6)[axis]
            h = 1e-6  # central differences of D: truncation ~h^2 and round-off ~1e-16 / h, both below 1e-8
            m_dot = (model.mass_matrix(q + h * qd) - model.mass_matrix(q - h * qd)) / (2 * h)
            c_matrix = model.coriolis_matrix(q, qd)
            symmetric = m_dot - (c_matrix + c_matrix.T)
            if axis in expected:
                np.testing.assert_allclose(symmetric[0, 0], expected[axis], rtol=0, atol=1e-8,
                                           err_msg=f"S11 along e{axis + 1} at {q}")  # fmt: skip
                symmetric[0, 0] = 0.0
            assert np.abs(symmetric).max() < 0.0213 + 0.022, f"S along e{axis + 1} at {q}: {symmetric}"


def test_friction_and_torque_limits_are_the_full_models(model, mjcf):
    """The simplified model compensates friction as the full model does: the MJCF's viscous and Coulomb levels."""
    exact = RobotModel(mjcf, PUMA.joints)
    for q, qd, _, v in _states(10, seed=5):
        np.testing.assert_array_equal(model.friction(q, v, sign_velocity=qd), exact.friction(q, v, sign_velocity=qd))
    np.testing.assert_array_equal(model.joint_friction(np.zeros(6)), exact.joint_friction(np.zeros(6)))
    np.testing.assert_array_equal(model.torque_limit, exact.torque_limit)


def test_batches_give_the_same_numbers_as_single_states(model):
    """Each method on a batch (N, 6) equals the method on each state."""
    states = _states(8, seed=6)
    q, qd, qdd, v = (np.array(column) for column in zip(*states, strict=True))
    np.testing.assert_allclose(model.inverse_dynamics(q, qd, qdd), [model.inverse_dynamics(*s[:3]) for s in states],
                               rtol=0, atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(model.regressor(q, qd, v, qdd), [model.regressor(a, b, d, c) for a, b, c, d in states],
                               rtol=0, atol=1e-12)  # fmt: skip


def test_parameter_error_bound_is_the_one_factor_rule(model):
    """The bound is e / (1 - e) |theta|, and a relative error outside [0, 1) is refused."""
    np.testing.assert_allclose(model.parameter_error_bound(0.2), 0.25 * np.abs(model.parameters()), rtol=1e-15)
    with pytest.raises(ValueError, match=r"\[0, 1\)"):
        model.parameter_error_bound(1.0)


def test_fitted_constants_recover_this_pumas_parameter_groups(mjcf):
    """Fitted to the MJCF, the constants become the consensus set's (README "Galhano's Table 2.2", ours (fit)).

    Independent of the fit here: the README's table comes from fitting M and g alone, entry by entry.
    """
    fitted = dict(zip([n.split(".", 1)[1] for n in GalhanoPuma560(mjcf, PUMA.joints).parameter_names()],
                      fitted_galhano_puma560(mjcf, PUMA.joints).parameters(), strict=False))  # fmt: skip
    readme = {"I_D11_C2C2": 1.602, "I_D11_C2S23": 0.769, "I_D12_C23": 0.1384, "I_D22": 4.432, "I_D23": 0.359,
              "I_D33": 0.936, "I_D44": 0.1925, "I_D55": 0.1714, "I_D66": 0.1941, "G_G2_C2": 37.235}  # fmt: skip
    for name, value in readme.items():
        # The README's values carry 3-4 digits; the least-squares compromise with the other rows moves a few %.
        np.testing.assert_allclose(fitted[name], value, rtol=0.03, err_msg=name)


def test_simplified_model_scenario_gives_the_controller_table_2_2(mjcf):
    """The ``simplified_model`` scenario's belief is GalhanoPuma560; other robots and model_error are refused."""
    env = make_env(RunConfig("puma560", "computed_torque", "sinusoid", "simplified_model", duration=0.01))
    belief = controller_model_for(env, RunConfig("puma560", "computed_torque", scenario="simplified_model"))
    assert isinstance(belief, GalhanoPuma560)
    np.testing.assert_array_equal(belief.constants, GalhanoPuma560(mjcf, PUMA.joints).constants)
    with pytest.raises(ValueError, match="describes puma560, not planar_2r"):
        simplified_model_for("galhano_table_2_2", "planar_2r", mjcf, PUMA.joints)
    with pytest.raises(ValueError, match="cannot also be perturbed"):
        run_episode(RunConfig("puma560", "pd_plus", "step", "simplified_model+model_error", duration=0.01))


def test_computed_torque_on_the_simplified_model_runs_and_tracks(tmp_path):
    """A short computed-torque episode on Table 2.2 stays within 1e-2 rad, and --verify reproduces its log."""
    from armbench.benchmarks.replay import verify
    from armbench.record import read_log

    config = RunConfig("puma560", "computed_torque", "sinusoid", "simplified_model", duration=0.3)
    result = run_episode(config, log_path=tmp_path / "run.mcap")
    assert not result.diverged and result.metrics["max_error_rad"] < 1e-2
    assert verify(read_log(tmp_path / "run.mcap")).identical


def test_suites_run_a_simplified_model_only_on_the_robot_it_describes():
    """A suite that runs ``simplified_model`` on another robot is refused; ``scenario_robots`` limits it."""
    raw = {"robots": ["planar_2r", "puma560"], "scenarios": ["nominal", "simplified_model"], "tasks": ["step"],
           "controllers": [{"name": "pd_plus"}]}  # fmt: skip
    with pytest.raises(ValueError, match=r"model of puma560 only.*\['planar_2r'\]"):
        parse_suite(raw)
    suite = parse_suite({**raw, "scenario_robots": {"simplified_model": ["puma560"]}})
    runs = {(e.config.robot, e.config.scenario) for e in suite.episodes()}
    assert runs == {("planar_2r", "nominal"), ("puma560", "nominal"), ("puma560", "simplified_model")}


@pytest.mark.parametrize("name", ["default", "full"])
def test_shipped_suites_run_the_simplified_model_on_the_puma(name):
    """The default and full suites have ``simplified_model`` episodes, all of them on the PUMA."""
    from armbench.benchmarks.suite import load_suite

    episodes = [e.config for e in load_suite(name).episodes() if get_scenario(e.config.scenario).simplified_model]
    assert {config.scenario for config in episodes} >= {"simplified_model"}
    assert {config.robot for config in episodes} == {"puma560"}
