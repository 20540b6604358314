"""PUMA 560 kinematics against the toolbox's poses, MuJoCo's site pose and IK round trips."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from armbench.envs.kinematics import UnreachablePoseError
from armbench.envs.kinematics import puma560 as kin

MODEL_PATH = Path(__file__).parents[3] / "armbench" / "assets" / "puma560" / "puma560.xml"

# RTB 1.5.0 Puma560.fkine at its named poses, printed to 4 decimals (anchors.md §2.1 gives the qz
# and qn translations; the rotations and the qr/qs rows were printed by the same toolbox version).
TOOLBOX_FKINE = {
    "qz": ([0.4521, -0.15, 1.1036], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
    "qr": ([0.0203, -0.15, 1.5354], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
    "qs": ([0.8636, -0.1501, 0.6515], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
    "qn": ([0.5963, -0.1501, 0.6575], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
}
# Half a unit in the 4th printed decimal, plus slack for y = -0.15005 printed as -0.15.
PRINTED_ATOL = 5.01e-5
# Poses composed from a dozen float64 operations on O(1) numbers agree to ~1e-15; 1e-12 leaves room.
FLOAT_ATOL = 1e-12
# The brief for the IK: position and orientation error below 1e-9.
IK_ATOL = 1e-9
BRANCHES = [(a, e, w) for a in kin.ARMS for e in kin.ELBOWS for w in kin.WRISTS]


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    """Returns the robot as shipped."""
    return mujoco.MjModel.from_xml_path(str(MODEL_PATH))


def _site_pose(model: mujoco.MjModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    site = data.site("end_effector")
    return site.xpos.copy(), site.xmat.reshape(3, 3).copy()


def _random_configurations(count: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, size=(count, 6))


@pytest.mark.parametrize("key", sorted(TOOLBOX_FKINE))
def test_forward_kinematics_matches_toolbox_fkine_at_named_poses(model, key):
    """FK at qz, qr, qs and qn equals the RTB 1.5.0 fkine values to their printed precision."""
    q = model.key(key).qpos
    position, rotation = kin.forward_kinematics(q)
    expected_position, expected_rotation = TOOLBOX_FKINE[key]
    np.testing.assert_allclose(position, expected_position, rtol=0, atol=PRINTED_ATOL, err_msg=key)
    np.testing.assert_allclose(rotation, expected_rotation, rtol=0, atol=PRINTED_ATOL, err_msg=key)


def test_forward_kinematics_matches_mujoco_end_effector_site(model):
    """FK equals the pose MuJoCo computes for the `end_effector` site at random configurations."""
    for q in _random_configurations(50, seed=1):
        position, rotation = kin.forward_kinematics(q)
        site_position, site_rotation = _site_pose(model, q)
        np.testing.assert_allclose(
            position, site_position, rtol=0, atol=FLOAT_ATOL, err_msg=f"q={q}"
        )
        np.testing.assert_allclose(
            rotation, site_rotation, rtol=0, atol=FLOAT_ATOL, err_msg=f"q={q}"
        )


def test_jacobian_matches_mujoco_site_jacobian(model):
    """The geometric Jacobian equals `mj_jacSite` (linear rows first, world frame)."""
    data = mujoco.MjData(model)
    site_id = model.site("end_effector").id
    for q in _random_configurations(20, seed=2):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        jacp, jacr = np.zeros((3, 6)), np.zeros((3, 6))
        mujoco.mj_jacSite(model, data, jacp, jacr, site_id)
        np.testing.assert_allclose(
            kin.jacobian(q), np.vstack([jacp, jacr]), rtol=0, atol=FLOAT_ATOL, err_msg=f"q={q}"
        )


def test_inverse_kinematics_round_trips_on_all_eight_branches(model):
    """Every branch reproduces a random pose, in FK and in MuJoCo, and carries its own label."""
    for q in _random_configurations(40, seed=3):
        position, rotation = _site_pose(model, q)
        solutions = kin.inverse_kinematics_all(position, rotation)
        assert sorted(solutions) == sorted(BRANCHES)
        for branch, solution in solutions.items():
            for reached_position, reached_rotation in (
                kin.forward_kinematics(solution),
                _site_pose(model, solution),
            ):
                np.testing.assert_allclose(
                    reached_position, position, rtol=0, atol=IK_ATOL, err_msg=f"{branch} from q={q}"
                )
                np.testing.assert_allclose(
                    reached_rotation, rotation, rtol=0, atol=IK_ATOL, err_msg=f"{branch} from q={q}"
                )
            assert kin.branch_of(solution) == branch, f"{branch} from q={q}"
            assert np.all(solution > -np.pi) and np.all(solution <= np.pi), f"{branch}: {solution}"


def test_inverse_kinematics_on_the_branch_of_a_configuration_returns_that_configuration(model):
    """branch_of(q) picks the branch whose solution is q itself (up to 2 pi)."""
    for q in _random_configurations(40, seed=4):
        solution = kin.inverse_kinematics(*kin.forward_kinematics(q), **_labels(kin.branch_of(q)))
        np.testing.assert_allclose(
            kin.wrap_angle(solution - q), 0.0, rtol=0, atol=1e-8, err_msg=f"q={q}"
        )


def _labels(branch: tuple[str, str, str]) -> dict[str, str]:
    return dict(zip(("arm", "elbow", "wrist"), branch, strict=True))


def test_branch_labels_describe_the_arm_geometry():
    """Right is positive reach, up is elbow above the shoulder-wrist line, flip is q5 > 0."""
    # qn of the toolbox is its 'ruf' configuration (right arm, elbow up, wrist flipped).
    assert kin.branch_of(np.array([0, np.pi / 4, -np.pi, 0, np.pi / 4, 0])) == (
        "right",
        "up",
        "flip",
    )
    # Upper arm horizontal and forward; forearm hanging down puts the elbow above the shoulder-wrist
    # line, forearm pointing up (qz) puts it below.
    assert kin.branch_of(np.array([0, 0, -np.pi, 0, -0.5, 0])) == ("right", "up", "noflip")
    assert kin.branch_of(np.zeros(6))[:2] == ("right", "down")
    # Waist turned by pi and upper arm pointing back: the wrist is in front again, on the other side
    # of the waist axis.
    assert kin.branch_of(np.array([np.pi, np.pi, 0.0, 0, -0.5, 0]))[0] == "left"


def test_wrist_singular_pose_uses_the_requested_q4(model):
    """At q5 = 0 both wrist branches set q4 = q4_if_singular and put the rest of q4 + q6 into q6."""
    q = np.array([0.3, 0.7, -2.0, 0.4, 0.0, -0.9])
    position, rotation = _site_pose(model, q)
    # Only q's own arm and elbow branch is wrist-singular; the other three place frame 3 elsewhere.
    arm, elbow, _ = kin.branch_of(q)
    for q4 in (0.0, 1.1, -2.5):
        for wrist in kin.WRISTS:
            solution = kin.inverse_kinematics(
                position, rotation, arm=arm, elbow=elbow, wrist=wrist, q4_if_singular=q4
            )
            assert solution[3] == pytest.approx(q4, abs=1e-15), wrist
            assert solution[4] == 0.0, wrist
            np.testing.assert_allclose(solution[:3], q[:3], rtol=0, atol=1e-12, err_msg=wrist)
            np.testing.assert_allclose(
                kin.wrap_angle(solution[3] + solution[5] - q[3] - q[5]),
                0.0,
                atol=1e-12,
                err_msg=wrist,
            )
            for reached, target in zip(
                kin.forward_kinematics(solution), (position, rotation), strict=True
            ):
                np.testing.assert_allclose(reached, target, rtol=0, atol=IK_ATOL, err_msg=wrist)


@pytest.mark.parametrize(
    "position, reason",
    [
        (
            np.array([1.5, 0.0, 0.7]),
            "outside",
        ),  # 1.5 m away: the wrist reaches 0.865 m from the shoulder.
        (
            np.array([0.05, 0.0, 0.9]),
            "shoulder offset",
        ),  # inside the 0.15 m cylinder round the waist axis.
    ],
)
def test_unreachable_target_raises_unreachable_pose_error(position, reason):
    """Targets out of reach raise UnreachablePoseError naming the target and the reason."""
    with pytest.raises(UnreachablePoseError, match=reason) as error:
        kin.inverse_kinematics(position, np.eye(3))
    assert isinstance(error.value, ValueError)
    assert str(position[0]) in str(error.value)


def test_inverse_kinematics_rejects_bad_labels_and_non_rotations():
    """An unknown branch label or a non-rotation matrix is a ValueError naming the problem."""
    position = kin.forward_kinematics(np.zeros(6))[0]
    with pytest.raises(ValueError, match="elbow='middle'"):
        kin.inverse_kinematics(position, np.eye(3), elbow="middle")
    with pytest.raises(ValueError, match="not a proper rotation"):
        kin.inverse_kinematics(position, 2.0 * np.eye(3))
