"""Lesson 3: what a wrong model costs computed torque, and how Slotine-Li adaptation wins it back.

Computed torque is only as good as its model. On the ``model_error`` scenario every mass, inertia, centre of
mass and friction coefficient of the controller's model is off by up to 30 % (the plant stays exact): the
cancellation leaves a residual torque that the PD part must fight, and the tracking error grows by orders
of magnitude. The Slotine-Li adaptive law starts from the same wrong model but updates its parameter
estimate along the run (theta_hat' = -Gamma Y' s), so its error shrinks as it learns.

The script tracks a joint sinusoid three times: computed torque with the exact model, computed torque with
the wrong one, and Slotine-Li with the wrong one, and compares the RMS error over the last quarter.

    python docs/lessons/03_wrong_model_and_slotine_li.py [--duration 10] [--output wrong_model.png]
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armbench.benchmarks import RunConfig, run_episode  # noqa: E402

CASES = {
    "computed torque, exact model": ("computed_torque", "nominal"),
    "computed torque, 30 % wrong model": ("computed_torque", "model_error"),
    "Slotine-Li, same wrong start": ("adaptive", "model_error"),
}


def main(argv=None) -> dict:
    """Runs the three cases, prints their late RMS errors, writes the figure of the error norms."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="episode length, s")
    parser.add_argument("--output", default="wrong_model.png", help="figure file")
    args = parser.parse_args(argv)

    late = {}
    fig, ax = plt.subplots(figsize=(7, 4))
    print("A wrong model multiplies computed torque's error; Slotine-Li adapts and recovers.")
    for label, (law, scenario) in CASES.items():
        history = run_episode(RunConfig("planar_2r", law, task="sinusoid", scenario=scenario,
                                        duration=args.duration)).history  # fmt: skip
        norm = np.linalg.norm(history.q_ref - history.q, axis=1)
        late[label] = float(np.sqrt(np.mean(norm[-len(norm) // 4 :] ** 2)))
        ax.semilogy(history.t, norm, label=label)
        print(f"  late RMS error, {label} = {late[label]:.2e} rad")
    print(f"  cost of the wrong model (error ratio) = {late['computed torque, 30 % wrong model'] / late['computed torque, exact model']:.1f}")  # noqa: E501
    print(f"  Slotine-Li gain over wrong computed torque (error ratio) = {late['computed torque, 30 % wrong model'] / late['Slotine-Li, same wrong start']:.1f}")  # noqa: E501
    ax.set_xlabel("time, s")
    ax.set_ylabel("|q_ref - q|, rad")
    ax.legend()
    ax.set_title("Planar 2R sinusoid: a 30 % wrong model, and adaptation")
    fig.savefig(args.output, dpi=100)
    print(f"figure written to {args.output}")
    return late


if __name__ == "__main__":
    main()
