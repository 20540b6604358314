"""Flattening of the per-step values (joint vectors, signal dicts) into lists of floats."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from armbench.record.jsonenc import FlatEncoder


def as_vector(name: str, value: Any, length: int) -> list[float]:
    """Returns value (array-like of shape (length,)) as a list of Python floats.

    Raises:
        ValueError: when value does not have shape (length,); the message names it.
    """
    array = np.asarray(value, dtype=np.float64)
    if array.shape != (length,):
        raise ValueError(f"{name} must have shape ({length},), got shape {array.shape}")
    return array.tolist()


class SignalPacker:
    """Encodes a fixed-key dict of scalars and 1-D vectors (controller signals, plant info).

    The keys and the shape of every value are fixed by the first dict seen; booleans and integers
    are written as floats (True = 1.0).

    Args:
        topic: the topic, for error messages.
        first: the first step's dict.

    Raises:
        ValueError: for the reserved key ``t`` or a value of more than one dimension.
    """

    def __init__(self, topic: str, first: Mapping[str, Any]):
        """Fixes the keys and shapes from the first dict and builds its encoder."""
        self.topic = topic
        self.keys = frozenset(first)
        if "t" in self.keys:
            raise ValueError(f"{topic}: the key 't' is reserved for the time; rename it")
        self.shapes: dict[str, int | None] = {}
        for key, value in first.items():
            shape = np.shape(value)
            if len(shape) > 1:
                raise ValueError(
                    f"{topic}: {key!r} has shape {shape}; log scalars or 1-D vectors only "
                    "(flatten it and say so in the key name)"
                )
            self.shapes[str(key)] = shape[0] if shape else None
        self.encoder = FlatEncoder({"t": None, **self.shapes})

    def encode(self, t: float, values: Mapping[str, Any]) -> bytes:
        """Returns the JSON message {"t": t, key: value, ...} for values.

        Raises:
            ValueError: when the keys or a vector's length differ from the first dict's.
        """
        if values.keys() != self.keys:
            missing, extra = sorted(self.keys - values.keys()), sorted(values.keys() - self.keys)
            raise ValueError(
                f"{self.topic}: keys are fixed per run; missing {missing}, unexpected {extra}"
            )
        flat = [t]
        for key, length in self.shapes.items():
            if length is None:
                flat.append(float(values[key]))
            else:
                flat += as_vector(f"{self.topic} {key!r}", values[key], length)
        return self.encoder.encode(flat)
