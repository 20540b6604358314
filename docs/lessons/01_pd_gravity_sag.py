"""Lesson 1: PD sags under gravity; PD plus gravity compensation does not.

The planar 2R arm (Galhano 1992) moves in a vertical plane. A PD law tau = Kp e + Kd de has no model, so at
rest it can only hold the arm up with a position error: it settles where Kp e = g(q), the gravity torque at
the sagged posture q = q_ref - e. Adding the model's gravity, tau = Kp e + Kd de + g(q), removes the sag.

The script runs both laws on a set-point step, predicts the sag by solving Kp e = g(q_ref - e), and writes
a figure of the joint errors over time.

    python docs/lessons/01_pd_gravity_sag.py [--duration 3] [--output pd_gravity_sag.png]

Try: a larger Kp (``gains={"kp": [240, 46]}`` below) makes the sag smaller but never zero.
"""

import argparse

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import armbench  # noqa: E402, F401  (registers the environments)
from armbench.benchmarks import RunConfig, run_episode  # noqa: E402


def predicted_sag(kp: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """Returns the e that solves Kp e = g(q_ref - e) (fixed-point iteration, g from the robot's model)."""
    model = gym.make("armbench/Planar2R-v0").unwrapped.robot_model()
    e = np.zeros_like(q_ref)
    for _ in range(200):
        e = model.gravity(q_ref - e) / kp
    return e


def main(argv=None) -> dict:
    """Runs PD and PD+gravity, prints the steady-state errors and the prediction, writes the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="episode length, s")
    parser.add_argument("--output", default="pd_gravity_sag.png", help="figure file")
    args = parser.parse_args(argv)

    runs = {law: run_episode(RunConfig("planar_2r", law, task="step", duration=args.duration))
            for law in ("pd", "pd_gravity")}  # fmt: skip
    env = gym.make("armbench/Planar2R-v0").unwrapped
    kp = armbench.make_controller("pd", env).kp
    pd_history = runs["pd"].history
    sag = pd_history.q_ref[-1] - pd_history.q[-1]
    prediction = predicted_sag(np.asarray(kp, dtype=float), pd_history.q_ref[-1])
    gravity_history = runs["pd_gravity"].history
    remaining = gravity_history.q_ref[-1] - gravity_history.q[-1]

    print("PD settles where Kp e = g(q); PD + gravity compensation settles at the set point.")
    for i, joint in enumerate(("shoulder", "elbow")):
        print(f"  PD steady-state error, {joint} = {sag[i]:.4f} rad")
        print(f"  predicted sag Kp^-1 g, {joint} = {prediction[i]:.4f} rad")
    print(f"  PD+gravity steady-state error = {np.abs(remaining).max():.2e} rad")

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for ax, i, joint in zip(axes, range(2), ("shoulder", "elbow"), strict=True):
        for law, result in runs.items():
            history = result.history
            ax.plot(history.t, history.q_ref[:, i] - history.q[:, i], label=law)
        ax.axhline(prediction[i], color="grey", linestyle=":", label="Kp^-1 g (predicted sag)")
        ax.set_ylabel(f"{joint} error, rad")
    axes[0].legend()
    axes[-1].set_xlabel("time, s")
    fig.suptitle("Planar 2R set point: PD sags under gravity, PD + gravity does not")
    fig.savefig(args.output, dpi=100)
    print(f"figure written to {args.output}")
    return {"sag": sag, "prediction": prediction, "remaining": remaining}


if __name__ == "__main__":
    main()
