"""Re-runs Galhano's (1992) statistical experiments on the planar 2R arm and prints their IP95 tables.

    python examples/galhano_experiments.py [--samples N] [--seed S]

E1: the link-ratio sweep (l1 + l2 = 0.6 m) of the joint rates, and of the torques with Table 3.1's links
scaled as uniform rods; E6: Table 3.2's 16 joint-space categories; E7: Table 3.3's 9 task-space categories
(speed against acceleration). The setups and the conclusions they check are in
``armbench/analysis/galhano_experiments.py`` and ``tests/analysis/test_galhano_experiments.py``.
"""

import argparse

from armbench.analysis.galhano_experiments import (
    joint_space_categories,
    link_ratio_kinematics,
    link_ratio_torques,
    speed_versus_acceleration,
)


def _table(title, rows, quantities):
    """Prints one markdown table: the row settings, then each quantity's IP95 at joints 1 and 2."""
    settings = list(rows[0].settings)
    print(f"\n### {title}\n")
    print("| " + " | ".join(settings + [f"{q} {j}" for q in quantities for j in (1, 2)]) + " |")
    print("|" + "---|" * (len(settings) + 2 * len(quantities)))
    for row in rows:
        values = [row.qd if q == "qd" else row.qdd if q == "qdd" else row.torque[q] for q in quantities]
        cells = [f"{row.settings[s]:g}" for s in settings] + [f"{v[j]:.3g}" for v in values for j in (0, 1)]
        print("| " + " | ".join(cells) + " |")


def main():
    """Runs the four experiments and prints their tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20_000, help="draws per row (default 20000)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torques = ["inertial", "coriolis", "gravity", "total"]
    _table("E1: link ratio, joint rates (sigma_pd = sigma_pdd = 0.1; rad/s, rad/s^2)",
           link_ratio_kinematics(samples=max(args.samples, 100_000), seed=args.seed), ["qd", "qdd"])
    _table("E1: link ratio, torques (sigma_pd = sigma_pdd = 1; N m)",
           link_ratio_torques(samples=args.samples, seed=args.seed), torques)
    _table("E6: joint-space categories of Table 3.2 (N m)",
           joint_space_categories(samples=args.samples, seed=args.seed), torques)
    _table("E7: task-space categories of Table 3.3, speed against acceleration (N m)",
           speed_versus_acceleration(samples=args.samples, seed=args.seed), ["qd", "qdd", *torques])


if __name__ == "__main__":
    main()
