"""Lesson 5: sampling at 22 ms, the period of Sasaki's (1997) DSP controller.

A digital controller holds its torque for one sampling period T. At T = 1 ms the arm barely notices; at
T = 22 ms (``sampling_22ms``) the loop acts on 22 ms old information. Two effects follow:

- tracking degrades: computed torque's residual grows about in proportion to T;
- gains that are safe at 1 ms become unstable. With an exact model computed torque makes each joint a double
  integrator driven by u = -(Kp e + Kd de), held for T; per sample (exactly, zero-order hold)

      [e, de]_k+1 = A [e, de]_k,   A = [[1 - Kp T^2 / 2, T - Kd T^2 / 2], [-Kp T, 1 - Kd T]],

  stable while the spectral radius of A is below 1.

The script tracks a sinusoid with computed torque at both periods, with the default gains (Kp = 225,
Kd = 30) and with fast gains (Kp = 3600, Kd = 120), and prints the spectral radius of each case next to its
RMS error. An unstable linear loop does not always blow up: the torque limits bound it to an oscillation.

    python docs/lessons/05_sampling_22ms.py [--duration 4] [--output sampling_22ms.png]
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from armbench.benchmarks import RunConfig, run_episode  # noqa: E402

DEFAULT = {"kp": 225.0, "kd": 30.0}  # armbench's design for the 2R: w = 15 rad/s, critically damped
FAST = {"kp": 3600.0, "kd": 120.0}  # w = 60 rad/s


def spectral_radius(kp: float, kd: float, period: float) -> float:
    """Returns the spectral radius of the sampled error dynamics of computed torque (see the module doc)."""
    a = np.array([[1 - kp * period**2 / 2, period - kd * period**2 / 2], [-kp * period, 1 - kd * period]])
    return float(np.abs(np.linalg.eigvals(a)).max())


def main(argv=None) -> dict:
    """Runs the four cases, prints their RMS errors and whether they diverged, writes the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0, help="episode length, s")
    parser.add_argument("--output", default="sampling_22ms.png", help="figure file")
    args = parser.parse_args(argv)

    results = {}
    fig, ax = plt.subplots(figsize=(7, 4))
    print("Sampling at 22 ms degrades tracking and destabilises gains that are safe at 1 ms.")
    for scenario, period, seconds in (("nominal", "1 ms", 0.001), ("sampling_22ms", "22 ms", 0.022)):
        for gains, name in ((DEFAULT, "default gains"), (FAST, "fast gains")):
            config = RunConfig("planar_2r", "computed_torque", task="sinusoid", scenario=scenario,
                               duration=args.duration, gains=gains)  # fmt: skip
            result = run_episode(config)
            label = f"{period}, {name}"
            results[label] = result
            history = result.history
            ax.semilogy(history.t, np.linalg.norm(history.q_ref - history.q, axis=1) + 1e-9, label=label)
            print(f"  spectral radius, {label} = {spectral_radius(gains['kp'], gains['kd'], seconds):.3f}")
            print(f"  RMS error, {label} = {result.metrics['rms_error_rad']:.2e} rad")
            print(f"  torque saturation ratio, {label} = {result.metrics['saturation_ratio']:.3f}")
    slow, fast = results["22 ms, default gains"], results["1 ms, default gains"]
    ratio = slow.metrics["rms_error_rad"] / fast.metrics["rms_error_rad"]
    print(f"  error ratio 22 ms / 1 ms, default gains = {ratio:.1f}")
    ax.set_xlabel("time, s")
    ax.set_ylabel("|q_ref - q|, rad")
    ax.legend()
    ax.set_title("Computed torque on the planar 2R sampled at 1 ms and 22 ms")
    fig.savefig(args.output, dpi=100)
    print(f"figure written to {args.output}")
    return {label: (r.metrics["rms_error_rad"], r.diverged) for label, r in results.items()}


if __name__ == "__main__":
    main()
