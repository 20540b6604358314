"""The per-step messages: flat objects of fixed fields, encoded fast when the values allow it, checked otherwise.

Every per-step topic carries ``{"t": t, field: scalar or vector, ...}`` with the fields and vector lengths of
the first step. :class:`FlatMessage` encodes such a message two ways:

- :meth:`FlatMessage.encode`, the obvious way: every value converted to float64 and its shape checked
  (a wrong one raises ``ValueError`` naming it), then :func:`~armbench.record.jsonenc.encode_flat`, which
  writes NaN and +-inf as ``jsonenc`` says;
- :meth:`FlatMessage.plain` (and the recorder's own dict for its fixed topics), the fast way: numpy arrays
  become lists by ``tolist()`` (exact: Python floats are float64), scalars become floats, nothing is
  checked, and ``orjson.dumps`` writes the result.

The fast text is then checked as a whole: with every byte that can belong to a number deleted
(:data:`NUMBER_BYTES`), the JSON of a valid message is a fixed string, its :attr:`FlatMessage.skeleton`
(keys, brackets and one comma between two numbers). A vector of another length changes its number of
commas, a matrix adds brackets, booleans add ``true``/``false``, NaN and the infinities add ``null``
(orjson's spelling of both); so a message whose skeleton differs is encoded again the obvious way, which
raises the right error or writes the right text. Integer arrays pass as JSON integers (the same numbers).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from armbench.record.jsonenc import encode_flat

# The bytes of a JSON number as orjson writes a finite float or an integer (1e+16, -0.0, 0.00001, 3).
NUMBER_BYTES = b"0123456789.e+-"


def skeleton(text: bytes) -> bytes:
    """Returns JSON text with every number byte deleted (keys that hold such bytes lose them alike)."""
    return text.translate(None, NUMBER_BYTES)


def as_vector(name: str, value: Any, length: int) -> np.ndarray:
    """Returns value (array-like of shape (length,)) as a float64 array (value itself if it is one).

    Raises:
        ValueError: when value does not have shape (length,); the message names it.
    """
    array = np.asarray(value, dtype=np.float64)
    if array.shape != (length,):
        raise ValueError(f"{name} must have shape ({length},), got shape {array.shape}")
    return array


class FlatMessage:
    """The message of a per-step topic: ``{"t": t, field: value, ...}`` with fixed fields and lengths.

    Args:
        topic: the topic, for error messages.
        shapes: field name -> vector length, or None for a scalar, in message order.
        names: field name -> how errors call it (default: the topic and the quoted name).
    """

    def __init__(self, topic: str, shapes: Mapping[str, int | None], names: Mapping[str, str] | None = None):
        """Keeps the fields and computes the skeleton of their message."""
        self.topic = topic
        self.shapes = dict(shapes)
        self.keys = frozenset(self.shapes)
        self._names = dict(names) if names is not None else {key: f"{topic} {key!r}" for key in self.shapes}
        self._vectors = tuple((key, length is not None) for key, length in self.shapes.items())
        example = {"t": 0.0, **{k: 0.0 if n is None else [0.0] * n for k, n in self.shapes.items()}}
        self.skeleton = skeleton(encode_flat(example))

    def encode(self, t: float, values: Mapping[str, Any]) -> bytes:
        """Returns the JSON message {"t": t, key: value, ...} for values, checking every value.

        Raises:
            ValueError: when the keys or a vector's length differ from the fixed ones.
        """
        if values.keys() != self.keys:
            missing, extra = sorted(self.keys - values.keys()), sorted(values.keys() - self.keys)
            raise ValueError(
                f"{self.topic}: keys are fixed per run; missing {missing}, unexpected {extra}"
            )
        message: dict[str, Any] = {"t": t}
        for key, length in self.shapes.items():
            value = values[key]
            message[key] = float(value) if length is None else as_vector(self._names[key], value, length)
        return encode_flat(message)

    def plain(self, t: float, values: Mapping[str, Any]) -> dict[str, Any]:
        """Returns the message as plain Python data for orjson, unchecked (see the module docstring).

        Raises:
            KeyError: when values lacks a key or has more (any other error is possible for bad values).
        """
        if len(values) != len(self._vectors):
            raise KeyError("keys differ")
        message: dict[str, Any] = {"t": t}
        for key, vector in self._vectors:
            message[key] = values[key].tolist() if vector else float(values[key])
        return message


class SignalPacker(FlatMessage):
    """The message of a fixed-key dict of scalars and 1-D vectors (controller signals, plant info).

    The keys and the shape of every value are fixed by the first dict seen; booleans are written as
    floats (True = 1.0), integers as JSON numbers.

    Args:
        topic: the topic, for error messages.
        first: the first step's dict.

    Raises:
        ValueError: for the reserved key ``t`` or a value of more than one dimension.
    """

    def __init__(self, topic: str, first: Mapping[str, Any]):
        """Fixes the keys and shapes from the first dict."""
        if "t" in first:
            raise ValueError(f"{topic}: the key 't' is reserved for the time; rename it")
        shapes: dict[str, int | None] = {}
        for key, value in first.items():
            shape = np.shape(value)
            if len(shape) > 1:
                raise ValueError(
                    f"{topic}: {key!r} has shape {shape}; log scalars or 1-D vectors only "
                    "(flatten it and say so in the key name)"
                )
            shapes[str(key)] = shape[0] if shape else None
        super().__init__(topic, shapes)
