"""The sliding surface shared by the Slotine-Li adaptive law and sliding-mode control."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from armbench.controllers.base import Observation


class SlidingReference(NamedTuple):
    """The reference motion of a sliding surface, each shape (n,).

    Attributes:
        qd_r: reference velocity qd_ref + L e, rad/s.
        qdd_r: reference acceleration qdd_ref + L de, rad/s^2.
        s: sliding variable qd - qd_r = -(de + L e), rad/s; s = 0 makes e decay as e' = -L e.
    """

    qd_r: np.ndarray
    qdd_r: np.ndarray
    s: np.ndarray


def sliding_reference(obs: Observation, rate: np.ndarray) -> SlidingReference:
    """Returns the sliding reference of an observation for the surface slope L = ``rate`` (1/s)."""
    e, de = obs["q_ref"] - obs["q"], obs["qd_ref"] - obs["qd"]
    qd_r = obs["qd_ref"] + rate * e
    return SlidingReference(qd_r, obs["qdd_ref"] + rate * de, obs["qd"] - qd_r)
