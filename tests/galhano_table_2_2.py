"""Galhano (1992), Table 2.2, transcribed term by term: the test reference for the simplified PUMA 560 model.

Shared by tests/assets/test_puma560_dynamics.py (the MJCF against the table) and
tests/dynamics/test_galhano_puma.py (armbench.dynamics.GalhanoPuma560 against the table).
"""

import numpy as np

# Angle convention: Table 2.2 angles are ours + (0, pi, pi, 0, 0, 0). AKB's base frame is turned by
# pi about the vertical and its shoulder and elbow zeros sit on the other side, so G2 = -37.2
# cos(q2) is -37.2 at AKB's zero but +37.2 at our qz, which is the same physical L-pose (RTB
# gravload: +37.48). The joint axes coincide physically, so torques keep their sign. q1 and q6 do
# not enter the table.
TABLE_2_2_OFFSET = np.array([0.0, np.pi, np.pi, 0.0, 0.0, 0.0])


def table_2_2(q, qd, qdd, mu=1.0, lam=1.0, c2c2=1.0):
    """Returns (D (6, 6), Coriolis/centripetal (6,), gravity (6,)) of Table 2.2 at its angles q.

    mu, lam and c2c2 scale the printed coefficients of the three parameter groups in which the
    parameter sets differ (tests/assets/test_puma560_dynamics.py; 1 = as printed). Terms are transcribed as
    printed, with two readings:
    - "2C2[2,5]", used but never defined on its own, is read from the line that defines
      2C2[2,5] v2v5 + 2C2[3,5] v3v5;
    - in tau[5] the table defines (2C4[2,5] v2v4 + 2C4[3,5] v3v4) as -2C4[2,5] v2v4v3v4 and then
      subtracts it. That double minus makes the q2' q4' q5' terms of tau[4] and tau[5] do work
      2 * 2C4[2,5] q2' q4' q5' although D44, D55 and D45 do not depend on q2 or q3; velocity terms
      that do work only through dD/dt must cancel, so tau[5] gets a single minus,
      -2C4[2,5] v2v4v3v4.
    """
    s2, c2, s3, c3 = np.sin(q[1]), np.cos(q[1]), np.sin(q[2]), np.cos(q[2])
    s4, c4, s5, c5 = np.sin(q[3]), np.cos(q[3]), np.sin(q[4]), np.cos(q[4])
    s23, c23, c223 = np.sin(q[1] + q[2]), np.cos(q[1] + q[2]), np.cos(q[1] + q[1] + q[2])
    ss23, sc23 = s23 * s23, s23 * c23
    v = lambda i, j: qd[i - 1] * qd[j - 1]  # noqa: E731  (vivj of the table)
    v2v3v3v3, v2v4v3v4, v2v5v3v5 = v(2, 3) + 0.5 * v(3, 3), v(2, 4) + v(3, 4), v(2, 5) + v(3, 5)
    z1 = -8.4 * mu * s23
    z2 = -0.134 * lam * c23
    z3 = -0.0025 * s5
    z4 = (0.00164 + 0.0003 * (1 - 2 * s4 * s4)) * s23 - 0.0025 * c23 * c4 * s5
    z5 = -(0.0025 * c5 + 0.000642) * c23 * s4
    z6 = 0.6 * sc23 - 0.0213 * (1 - 2 * ss23)
    z7 = 0.022 * s3 + 0.744 * mu * c3

    d = np.zeros((6, 6))
    d[0, 0] = 2.57 + 1.38 * c2c2 * c2 * c2 + 0.3 * ss23 + 0.744 * mu * c2 * s23
    d[0, 1] = 0.69 * s2 + z2 + 0.0238 * c2
    d[0, 2] = z2 - 0.00397 * s23
    d[1, 1] = 6.79 + 0.744 * mu * s3
    d[1, 2] = 0.333 + 0.372 * mu * s3 - 0.011 * c3
    d[2, 2] = 1.16
    d[2, 3] = -0.00125 * s4 * s5
    d[2, 4] = 0.00125 * c4 * c5
    d[3, 3], d[4, 4], d[5, 5] = 0.2, 0.18, 0.19
    d = np.triu(d) + np.triu(d, 1).T

    c1_12 = -2.76 * c2c2 * s2 * c2 + 0.744 * mu * c223 + z6  # 2C1[1,2]
    c1_13 = 0.744 * mu * c2 * c23 + 0.022 * c2 * s23 + z6  # 2C1[1,3]
    c1_14 = -0.0025 * sc23 * s4 * s5 + 0.00086 * c4 * s5 - 0.00248 * c2 * c23 * s4 * s5  # 2C1[1,4]
    c1_15 = (
        -0.0025 * (ss23 * s5 - sc23 * c4 * c5)
        - 0.00248 * c2 * (s23 * s5 - c23 * c4 * c5)
        + 0.00086 * s4 * c5
    )  # 2C1[1,5]
    c1_22 = 0.69 * c2 + 0.134 * lam * s23 - 0.0238 * s2  # C1[2,2]
    c2_14 = z4 + 0.00248 * s2 * c4 * s5  # 2C2[1,4]
    c2_15 = z5 + 0.00248 * s2 * s4 * c5  # 2C2[1,5]
    c2_24 = -0.00248 * c3 * s4 * s5  # 2C2[2,4]
    c2_25 = z3 + 0.00248 * (c3 * c4 * c5 - s3 * s5)  # 2C2[2,5]
    c3_45 = -0.0025 * s4 * c5  # 2C3[4,5]
    c4_15 = -0.000642 * s23 * c4  # 2C4[1,5]
    c4_25 = 0.000642 * s4  # 2C4[2,5]
    coriolis = np.array(
        [
            c1_12 * v(1, 2)
            + c1_13 * v(1, 3)
            + c1_14 * v(1, 4)
            + c1_15 * v(1, 5)
            + (0.267 * lam * s23 - 0.00758 * c23) * v2v3v3v3
            + c1_22 * v(2, 2),
            c2_14 * v(1, 4)
            + c2_15 * v(1, 5)
            + z7 * v2v3v3v3
            + c2_24 * v2v4v3v4
            + c2_25 * v2v5v3v5
            - 0.5 * c1_12 * v(1, 1),
            z4 * v(1, 4)
            + z5 * v(1, 5)
            + z3 * v2v5v3v5
            + c3_45 * v(4, 5)
            - 0.5 * c1_13 * v(1, 1)
            - 0.5 * z7 * v(2, 2)
            - 0.00125 * c4 * s5 * (v(4, 4) + v(5, 5)),
            -c2_14 * v(1, 2)
            - z4 * v(1, 3)
            + c4_15 * v(1, 5)
            + c4_25 * v2v5v3v5
            - 0.5 * (c1_14 * v(1, 1) + c2_24 * v(2, 2)),
            -c2_15 * v(1, 2)
            - z5 * v(1, 3)
            - c4_15 * v(1, 4)
            - z3 * v2v3v3v3
            - c4_25 * v2v4v3v4
            - 0.5 * (c1_15 * v(1, 1) + c2_25 * v(2, 2)),
            0.0,
        ]
    )
    gravity = np.array(
        [
            0.0,
            -37.2 * c2 + z1 + 1.02 * s2,
            z1 + 0.25 * c23,
            0.028 * s23 * s4 * s5,
            -0.028 * (c23 * s5 + s23 * c4 * c5),
            0.0,
        ]
    )
    return d, coriolis, gravity
