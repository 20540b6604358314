"""Lesson 2: computed torque turns the arm into a linear second-order error system.

Computed torque applies tau = M(q) (qdd_ref + Kd de + Kp e) + C(q, qd) qd + g(q) + f(qd). With an exact
model it cancels the arm's nonlinear dynamics, and every joint's error obeys the same linear equation

    e'' + Kd e' + Kp e = 0,

whatever the posture or the speed. With armbench's default gains Kp = w^2 and Kd = 2 w (w = 15 rad/s on
the 2R, critically damped), a step of size e0 decays as e(t) = e0 (1 + w t) exp(-w t). The script runs a
step and compares the measured error of each joint with this closed form.

    python docs/lessons/02_computed_torque_error_dynamics.py [--duration 1] [--output computed_torque.png]

Try: ``gains={"kp": 100, "kd": 8}`` (under-damped: zeta = 0.4) and change the closed form to match.
"""

import argparse

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import armbench  # noqa: E402
from armbench.benchmarks import RunConfig, run_episode  # noqa: E402


def main(argv=None) -> dict:
    """Runs computed torque on a step, prints the deviation from the closed form, writes the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="episode length, s")
    parser.add_argument("--output", default="computed_torque.png", help="figure file")
    args = parser.parse_args(argv)

    controller = armbench.make_controller("computed_torque", gym.make("armbench/Planar2R-v0").unwrapped)
    kp, kd = np.asarray(controller.kp, dtype=float), np.asarray(controller.kd, dtype=float)
    w = np.sqrt(kp)
    result = run_episode(RunConfig("planar_2r", "computed_torque", task="step", duration=args.duration))
    history = result.history
    t, error = history.t, history.q_ref - history.q
    e0 = error[0]
    closed_form = e0 * (1 + w * t[:, None]) * np.exp(-w * t[:, None])  # critically damped: kd = 2 sqrt(kp)
    deviation = np.abs(error - closed_form).max(axis=0) / np.abs(e0)

    print("With an exact model the error obeys e'' + Kd e' + Kp e = 0: e(t) = e0 (1 + w t) exp(-w t).")
    print(f"  gains: Kp = {kp.tolist()}, Kd = {kd.tolist()} (critically damped: Kd^2 = 4 Kp)")
    for i, joint in enumerate(("shoulder", "elbow")):
        print(f"  step e0, {joint} = {e0[i]:.3f} rad")
        print(f"  max |e - closed form| / |e0|, {joint} = {deviation[i]:.4f}")
    print(f"  torque saturation ratio = {result.metrics['saturation_ratio']:.3f}")

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for ax, i, joint in zip(axes, range(2), ("shoulder", "elbow"), strict=True):
        ax.plot(t, error[:, i], label="measured e")
        ax.plot(t, closed_form[:, i], "--", label="e0 (1 + w t) exp(-w t)")
        ax.set_ylabel(f"{joint} error, rad")
    axes[0].legend()
    axes[-1].set_xlabel("time, s")
    fig.suptitle("Computed torque on the planar 2R: the error is a linear second-order response")
    fig.savefig(args.output, dpi=100)
    print(f"figure written to {args.output}")
    return {"deviation": deviation, "saturation": result.metrics["saturation_ratio"]}


if __name__ == "__main__":
    main()
