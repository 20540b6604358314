"""Lesson 4: sliding mode, its boundary layer, and chattering.

A sliding-mode law drives s = qd - qd_r to zero with a switching term -K sat(s / Phi) whose gain K covers the
model's error bound. An ideal switch (Phi -> 0) would flip the torque between +-K at every sample: that is
chattering, hard on motors and gearboxes. The boundary layer |s| < Phi replaces the switch by a linear
damping of slope K / Phi (``layer_gain``). armbench designs the thinnest layer the sampled loop tolerates
(the discrete pole of m s' = -layer_gain s at 0.75); a thinner layer makes that pole negative, then
unstable, and the torque starts to chatter across the layer.

The script tracks a sinusoid on the ``model_error`` plant with the designed layer and with layers 6 and
12 times thinner, and measures chattering as the torque's total variation per second, sum |tau_k+1 - tau_k| / T.

    python docs/lessons/04_sliding_mode_chattering.py [--duration 3] [--output chattering.png]
"""

import argparse

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import armbench  # noqa: E402
from armbench.benchmarks import RunConfig, run_episode  # noqa: E402

THINNER = (12, 6, 1)  # layer_gain multiples of the designed one (the layer Phi = K / layer_gain shrinks)


def main(argv=None) -> dict:
    """Runs the three layers, prints tracking error and torque variation, writes the torque figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="episode length, s")
    parser.add_argument("--output", default="chattering.png", help="figure file")
    args = parser.parse_args(argv)

    designed = np.asarray(armbench.make_controller("sliding_mode", gym.make("armbench/Planar2R-v0").unwrapped)
                          .layer_gain, dtype=float)  # fmt: skip
    variation, rms = {}, {}
    fig, ax = plt.subplots(figsize=(7, 4))
    print("A thinner boundary layer than the sampled loop tolerates makes the torque chatter.")
    for factor in THINNER:
        config = RunConfig("planar_2r", "sliding_mode", task="sinusoid", scenario="model_error",
                           duration=args.duration, gains={"layer_gain": (factor * designed).tolist()})  # fmt: skip
        result = run_episode(config)
        history = result.history
        variation[factor] = float(np.abs(np.diff(history.tau[:, 1])).sum() / (history.t[-1] - history.t[0]))
        rms[factor] = result.metrics["rms_error_rad"]
        print(f"  RMS error, layer {factor}x thinner = {rms[factor]:.2e} rad")
        print(f"  elbow torque variation, layer {factor}x thinner = {variation[factor]:.3g} N m/s")
        window = history.t < 0.25
        name = "designed layer" if factor == 1 else f"layer {factor}x thinner"
        ax.plot(history.t[window], history.tau[window, 1], label=name, lw=2.0 if factor == 1 else 0.7)
    print(f"  chattering ratio, 12x thinner layer vs designed = {variation[12] / variation[1]:.1f}")
    ax.set_xlabel("time, s")
    ax.set_ylabel("elbow torque, N m")
    ax.legend()
    ax.set_title("Sliding mode, planar 2R, 30 % wrong model: a thin layer chatters")
    fig.savefig(args.output, dpi=100)
    print(f"figure written to {args.output}")
    return {"variation": variation, "rms": rms}


if __name__ == "__main__":
    main()
