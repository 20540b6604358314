"""The Sasaki 5-DOF MJCF against the thesis: Appendix B's parts and tables, Appendix C's model of joints 1-3.

References, transcribed from the thesis (`shared/reference/001_sasaki.md` §2.6-2.8), not from the MJCF:
- the part-by-part masses, inertias (kg cm^2, about the link's DH-frame origin) and centres (cm) of
  eqs. B.6-B.33, with B.23's OCR "2809" read as 0.2809;
- Tables B.2 (link mass and centre of mass, rounded to 0.1 cm) and B.3 (link inertia);
- Appendix C's closed-form H(q), C(q, qd) and g(q) of joints 1-3 as corrected in §2.8: its J's are Fu's
  pseudo-inertia second moments (Jxx = int x^2 dm), so Table B.3's classical moments are converted first,
  and H11's "(k11 + k14) f15" reads "(k11 + k4) f15" (k14 is a gravity constant). g3 (cut off in the OCR) is
  k13 c23, the re-derivation of §2.8.
"""

import mujoco
import numpy as np
import pytest

from armbench.envs.robot_spec import ASSETS_DIR

MODEL_FILE = ASSETS_DIR / "sasaki_5dof" / "sasaki_5dof.xml"
GRAVITY = 9.8062  # eq. 2.24
A2, D2, A3 = 0.26, 0.005, 0.22  # Table A.1, m

# Appendix B parts: (m kg, Jxx, Jyy, Jzz, Jxy, Jxz, Jyz kg cm^2, x, y, z cm); the products as printed.
PARTS = {
    "trunk_link": [  # link 1, eqs. B.6-B.12
        (1.0, 183, 201, 55, 26.1, 0, 0, -5.8, -4.5, 0), (0.95, 74, 48, 97, 30.4, 0, 0, -4, -8, 0),
        (0.08, 1, 1, 0.33, 0, 0, 0, 0, 0, -3), (0.5, 35, 5, 35, 0, 0, 0, 0, -8, 0),
        (0.4, 24, 30, 20, 1.98, 0, 0, -3.3, -1.5, 0), (0.08, 3.8, 3.8, 0.037, 0, 0, 0, 0, 0, 0),
        (0.06, 2.93, 2.93, 0.144, 0, 0, 0, 0, 0, 0),
    ],
    "upper_arm_link": [  # link 2, eqs. B.13-B.18
        (0.36, 11.3, 95, 89, 0, -2.14, 0, -13.2, 0, -0.45), (0.16, 6, 68, 70, 0, 0, 0, -20, 0, 0),
        (0.08, 1.47, 55.5, 54.4, 0, 8.32, 0, -26, 0, 4), (0.07, 1, 48.3, 48, 0, 0, 0, -26, 0, 0),
        (0.08, 2.2, 2.2, 0.037, 0, 0, 0, 0, 0, 0), (0.06, 1.74, 1.74, 0.24, 0, 0, 0, 0, 0, 0),
    ],
    "forearm_link": [  # link 3, eqs. B.19-B.29
        (0.24, 4.56, 37, 34.8, 0, 0, 0, -9, 0, 0), (0.18, 3.8, 43, 42, 0, 0, 0, -14.3, 0, 0),
        (0.72, 7.3, 866, 870, 0, 0, -2.808, -30.3, 0, 0), (0.14, 0.04, 23.8, 23.6, 0, 0, -0.264, -11.8, 0, 0),
        (0.03, 0.2809, 14.8, 14.52, 0, 0, 0, -22, 0, 0),
        (0.06, 0.1374, 2.42, 2.11, 0.027, -0.0648, -0.036, -5.8, 0, 0),
        (0.10, 2.16, 50.6, 48.6, 0, 9.9, 0, -22, 0, -4.5), (0.06, 0.109, 0.640, 0.553, 0, 0, 0, -3, 0, 0),
        (0.06, 0.206, 1.974, 1.87, 0, 0, 0, -5.25, 0, 0), (0.24, 2.04, 2.04, 1.11, 0, 0, 0, 0, 0, 0),
        (0.24, 2.56, 2.56, 0.95, 0, 0, 0, 0, 0, 0),
    ],
    "wrist_pitch_link": [  # link 4, eqs. B.30-B.31
        (0.03, 0.045, 0.03, 0.045, 0, 0, 0, 0, 0, 0), (0.04, 0.25, 0.25, 0.013, 0, 0, 0, 0, 0, 2.3),
    ],
    "wrist_roll_link": [  # link 5 without payload, eqs. B.32-B.33
        (0.08, 0.52, 0.52, 0.1, 0, 0, 0, 0, 0, 2.4), (0.04, 0.53, 0.53, 0.1, 0, 0, 0, 0, 0, 3.5),
    ],
}
# Table B.2: mass (kg) and centre of mass (cm); link 5 without payload: z_s = 0.332 / 0.12.
TABLE_B2 = {
    "trunk_link": (3.07, -3.6, -5.4, -0.1),
    "upper_arm_link": (0.81, -14.6, 0.0, 0.2),
    "forearm_link": (2.07, -15.4, 0.0, -0.2),
    "wrist_pitch_link": (0.07, 0.0, 0.0, 1.3),
    "wrist_roll_link": (0.12, 0.0, 0.0, 0.332 / 0.12),
}
# Table B.3: Jxx, Jyy, Jzz, Jxy, Jxz, Jyz, kg cm^2 (link 5 without payload).
TABLE_B3 = {
    "trunk_link": (323.73, 291.73, 207.511, 58.48, 0, 0),
    "upper_arm_link": (23.71, 270.74, 261.677, 0, 6.18, 0),
    "forearm_link": (23.1933, 1044.834, 1040.113, 0.027, 9.8352, -3.108),
    "wrist_pitch_link": (0.295, 0.28, 0.058, 0, 0, 0),
    "wrist_roll_link": (1.05, 1.05, 0.2, 0, 0, 0),
}


def part_sums(link):
    """Returns the link's mass (kg), centre of mass (m) and summed J's about its frame origin (kg m^2)."""
    parts = np.array(PARTS[link], dtype=float)
    mass = parts[:, 0].sum()
    centre = (parts[:, :1] * parts[:, 7:10]).sum(axis=0) / mass
    return mass, 1e-2 * centre, 1e-4 * parts[:, 1:7].sum(axis=0)


@pytest.mark.parametrize("link", list(PARTS))
def test_appendix_b_parts_sum_to_tables_b2_and_b3(link):
    """Each link's parts give Table B.2's mass and centre (to its 0.1 cm rounding) and Table B.3's J's."""
    mass, centre, moments = part_sums(link)
    table_mass, *table_centre = TABLE_B2[link]
    assert mass == pytest.approx(table_mass, abs=1e-12)
    np.testing.assert_allclose(100 * centre, table_centre, atol=0.05 + 1e-9, err_msg=f"{link} centre, cm")
    # Table B.3 prints the sums themselves (3-7 significant digits): they agree to round-off.
    np.testing.assert_allclose(1e4 * moments, TABLE_B3[link], rtol=1e-12, atol=1e-9, err_msg=f"{link} J")


@pytest.mark.parametrize("link", list(PARTS))
def test_mjcf_link_inertia_is_the_sum_of_its_parts(link):
    """Mass, centre and inertia about the DH-frame origin of each MJCF body are the parts' sums.

    The printed products are taken as +int xy dm (link 1's parts are exactly m x y), so the tensor's
    off-diagonal entries are minus the printed ones.
    """
    model = mujoco.MjModel.from_xml_path(str(MODEL_FILE))
    body = model.body(link)
    mass, centre, (jxx, jyy, jzz, jxy, jxz, jyz) = part_sums(link)
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, body.iquat)
    rotation = rotation.reshape(3, 3)
    about_centre = rotation @ np.diag(body.inertia) @ rotation.T
    c = body.ipos
    about_origin = about_centre + body.mass[0] * (c @ c * np.eye(3) - np.outer(c, c))
    expected = np.array([[jxx, -jxy, -jxz], [-jxy, jyy, -jyz], [-jxz, -jyz, jzz]])
    assert body.mass[0] == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(body.ipos, centre, rtol=1e-9, atol=1e-12)
    # The XML carries 10 significant digits of the derived centroidal inertia.
    np.testing.assert_allclose(about_origin, expected, rtol=1e-9, atol=1e-13, err_msg=link)


def pseudo_inertia(link):
    """Returns Fu's second moments (xx, yy, zz) and the printed products (xy, xz, yz), kg m^2, from Table B.3."""
    ixx, iyy, izz, jxy, jxz, jyz = 1e-4 * np.array(TABLE_B3[link])
    return (-ixx + iyy + izz) / 2, (ixx - iyy + izz) / 2, (ixx + iyy - izz) / 2, jxy, jxz, jyz


def appendix_c_constants(rounded_centres=False):
    """Returns k1 ... k14 of Appendix C (SI), with the links' masses and their part-sum centres.

    Args:
        rounded_centres: take Table B.2's centres (rounded to 0.1 cm) instead of the parts' exact ones.
    """
    m2, (xc2, _, zc2), _ = part_sums("upper_arm_link")
    m3, (xc3, _, zc3), _ = part_sums("forearm_link")
    if rounded_centres:
        (_, xc2, _, zc2), (_, xc3, _, zc3) = (1e-2 * np.array(TABLE_B2[link]) for link in ("upper_arm_link",
                                                                                          "forearm_link"))
    jxx1, _, jzz1, *_ = pseudo_inertia("trunk_link")
    jxx2, jyy2, jzz2, _, jxz2, _ = pseudo_inertia("upper_arm_link")
    jxx3, jyy3, jzz3, jxy3, jxz3, jyz3 = pseudo_inertia("forearm_link")
    a2, a3, d2, g = A2, A3, D2, GRAVITY
    return {
        1: a3**2 * m3 + 2 * a3 * m3 * xc3 + jxx3 - jyy3,
        2: a2 * a3 * m3 + a2 * m3 * xc3,
        3: jxy3,
        4: jyy3,
        5: d2**2 * (m2 + m3) + 2 * d2 * (m2 * zc2 + m3 * zc3) + jxx1 + jzz1 + jyy2 + jzz2 + jzz3,
        6: jyz3,
        7: a2 * d2 * (m2 + m3) + a2 * (m2 * zc2 + m3 * zc3) + d2 * m2 * xc2 + jxz2,
        8: a3 * d2 * m3 + a3 * m3 * zc3 + d2 * m3 * xc3 + jxz3,
        9: a2**2 * (m2 + m3) + 2 * a2 * m2 * xc2 + jxx2 + jyy2,
        10: a3**2 * m3 + 2 * a3 * m3 * xc3 + jxx3 + jyy3,
        11: a2**2 * (m2 + m3) + 2 * a2 * m2 * xc2 + jxx2 - jyy2,
        13: a3 * g * m3 + g * m3 * xc3,
        14: a2 * g * (m2 + m3) + g * m2 * xc2,
    }


def appendix_c(q, qd, rounded_centres=False):
    """Returns H(q), C(q, qd) and g(q) of Appendix C (corrected), joints 1-3 (see ``appendix_c_constants``)."""
    k = appendix_c_constants(rounded_centres)
    q2, q3 = q[1], q[2]
    c2, s2, c3, s3 = np.cos(q2), np.sin(q2), np.cos(q3), np.sin(q3)
    c23, s23 = np.cos(q2 + q3), np.sin(q2 + q3)
    f = {1: c23**2, 2: 2 * c2 * c23, 3: -np.sin(2 * q2 + 2 * q3), 4: s2**2, 5: -c23, 6: -s23, 7: -s2, 8: c3,
         9: -np.cos(2 * q2 + 2 * q3), 10: -np.sin(2 * q2 + q3), 11: -s2 * c2, 12: -c2 * s23, 13: -c2, 14: -s3,
         15: c2**2}  # fmt: skip
    h11 = k[1] * f[1] + k[2] * f[2] + k[3] * f[3] + k[4] * f[4] + k[5] + (k[11] + k[4]) * f[15]
    h12 = k[6] * f[5] + k[7] * f[7] + k[8] * f[6]
    h13 = k[6] * f[5] + k[8] * f[6]
    h22, h23, h33 = 2 * k[2] * f[8] + k[10] + k[9], k[2] * f[8] + k[10], k[10]
    h = np.array([[h11, h12, h13], [h12, h22, h23], [h13, h23, h33]])
    d1, d2, d3 = qd
    common = k[3] * f[9] * d1 + 0.5 * k[1] * f[3] * d1
    c = np.array([
        [k[3] * f[9] * (d2 + d3) + 0.5 * k[1] * f[3] * (d2 + d3) + k[2] * (f[10] * d2 + f[12] * d3)
         + k[11] * f[11] * d2,
         common + k[2] * f[10] * d1 + k[11] * f[11] * d1 + k[8] * f[5] * d2 - k[6] * f[6] * (d2 + d3)
         + k[7] * f[13] * d2 + k[8] * f[5] * d3,
         common + k[2] * f[12] * d1 + k[8] * f[5] * (d2 + d3) - k[6] * f[6] * (d2 + d3)],
        [-common - k[2] * f[10] * d1 - k[11] * f[11] * d1, k[2] * f[14] * d3, k[2] * f[14] * (d2 + d3)],
        [-common - k[2] * f[12] * d1, -k[2] * f[14] * d2, 0.0],
    ])  # fmt: skip
    g = np.array([0.0, -k[13] * f[5] - k[14] * f[13], -k[13] * f[5]])
    return h, c, g


def joints_1_to_3_model():
    """Returns the arm's MJCF with links 4-5 removed and no rotor inertia: the system Appendix C models."""
    spec = mujoco.MjSpec.from_file(str(MODEL_FILE))
    spec.delete(spec.body("wrist_pitch_link"))  # its subtree and the wrist actuators go with it
    spec.delete(spec.key("home"))
    for joint in spec.joints:
        joint.armature = 0.0
    return spec.compile()


def random_states(n, seed):
    """Returns n random (q, qd) pairs: angles over a full turn, rates up to 3 rad/s."""
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, 3), rng.uniform(-3, 3, 3)) for _ in range(n)]


def test_mass_matrix_gravity_and_coriolis_of_joints_1_to_3_match_appendix_c():
    """mj_fullM = H(q), gravity = g(q) and the velocity torque = C(q, qd) qd at 50 random states, 1e-9 relative."""
    model = joints_1_to_3_model()
    data = mujoco.MjData(model)
    mass_matrix = np.zeros((3, 3))
    for q, qd in random_states(50, seed=3):
        h, c, g = appendix_c(q, qd)
        data.qpos[:], data.qvel[:] = q, 0.0
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, mass_matrix)
        # The thesis's model and the MJCF hold the same numbers: only round-off (~1e-16) separates them.
        np.testing.assert_allclose(mass_matrix, h, rtol=1e-9, atol=1e-9 * np.abs(h).max(), err_msg=f"H at {q}")
        np.testing.assert_allclose(data.qfrc_bias, g, rtol=1e-9, atol=1e-9 * np.abs(g).max(), err_msg=f"g at {q}")
        data.qvel[:] = qd
        mujoco.mj_forward(model, data)
        velocity_torque = data.qfrc_bias - g
        np.testing.assert_allclose(velocity_torque, c @ qd, rtol=1e-9, atol=1e-9 * np.abs(c @ qd).max(),
                                   err_msg=f"C qd at {q}, {qd}")  # fmt: skip


def test_appendix_c_as_printed_is_wrong_without_the_corrections():
    """The two defects matter: plugging Table B.3 into H11 as printed is off by far more than round-off.

    At q2 = pi/2 the printed H11 (classical moments, k14 in it) is ~0.32 kg m^2; the corrected one is 0.034.
    """
    model = joints_1_to_3_model()
    data = mujoco.MjData(model)
    data.qpos[:] = [0.0, np.pi / 2, 0.0]
    mujoco.mj_forward(model, data)
    mass_matrix = np.zeros((3, 3))
    mujoco.mj_fullM(model, data, mass_matrix)
    h, _, _ = appendix_c(data.qpos.copy(), np.zeros(3))
    assert mass_matrix[0, 0] == pytest.approx(h[0, 0], rel=1e-9)
    assert mass_matrix[0, 0] == pytest.approx(0.0339, abs=5e-4)  # the reference's derived value, §2.8


def test_appendix_c_with_table_b2_centres_gives_the_reference_numbers():
    """The transcription of Appendix C reproduces the independent evaluation tabulated in `001_sasaki.md` §2.8.

    That table was computed with Table B.2's centres (rounded to 0.1 cm) and printed to 5 decimals.
    """
    expected = {
        (0.0, 0.0, 0.0): ([[0.32494, 0.00031, 0.00031], [0.00031, 0.29434, 0.09946], [0.00031, 0.09946, 0.06394]],
                          [0.0, 7.52292, 1.33972]),
        (0.0, np.pi / 4, -np.pi / 2): ([[0.17943, -0.00145, 0.00075], [-0.00145, 0.22330, 0.06394],
                                        [0.00075, 0.06394, 0.06394]], [0.0, 5.31951, 0.94733]),
        (0.0, np.pi / 2, 0.0): ([[0.03391, -0.00387, -0.00076], [-0.00387, 0.29434, 0.09946],
                                 [-0.00076, 0.09946, 0.06394]], [0.0, 0.0, 0.0]),
        (0.3, -0.7, 1.2): ([[0.22178, 0.00192, -0.00009], [0.00192, 0.24904, 0.07681],
                            [-0.00009, 0.07681, 0.06394]], [0.0, 5.90489, 1.17572]),
    }  # fmt: skip
    for q, (h, g) in expected.items():
        actual_h, _, actual_g = appendix_c(np.array(q), np.zeros(3), rounded_centres=True)
        np.testing.assert_allclose(actual_h, h, atol=5e-6 + 1e-12, err_msg=f"H at {q}")
        np.testing.assert_allclose(actual_g, g, atol=5e-6 + 1e-12, err_msg=f"g at {q}")
