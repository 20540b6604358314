"""JSON encoding for armbench logs: exact floats, valid JSON for non-finite values.

Every float is written with Python's ``repr`` (the shortest string that parses back to the same
float64), so a value read back with :func:`json.loads` is bit-identical to the one written,
including ``-0.0``.

JSON has no NaN or infinity, and Python's :func:`json.dumps` would write the invalid tokens ``NaN``
and ``Infinity``. armbench writes instead:

=========  =========  ===============================================================
value      written    read back
=========  =========  ===============================================================
NaN        ``null``   ``None`` by :func:`json.loads`; NaN in the arrays of ``read_log``
+inf       ``1e999``  ``inf`` (the number overflows to infinity in Python and JavaScript)
-inf       ``-1e999`` ``-inf``
=========  =========  ===============================================================

``1e999`` is valid JSON syntax (RFC 8259 leaves the range of numbers to the parser), and both
Python's ``json`` and JavaScript's ``JSON.parse`` turn it into infinity, so a diverged run keeps
the sign of its overflow. The NaN payload bits are not kept: every NaN reads back as the default
quiet NaN.

:class:`FlatEncoder` is the fast path for the per-step messages: a fixed set of scalar and
vector fields, formatted with one ``%`` operation into the same text :func:`dumps` gives.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import PurePath
from typing import Any

import numpy as np

_NONFINITE_TOKENS = ("NaN", "Infinity")
_ENCODER = json.JSONEncoder(separators=(",", ":"))


def to_jsonable(obj: Any) -> Any:
    """Returns a JSON-ready stand-in for numpy values and paths (the ``default`` hook of dumps).

    Raises:
        TypeError: for any other type, naming it; logs carry data only, never objects.
    """
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, PurePath):
        return str(obj)
    if isinstance(obj, (tuple, set, frozenset)):
        return list(obj)
    raise TypeError(
        f"cannot write a {type(obj).__name__} to an armbench log; use numbers, strings, "
        "lists, dicts, numpy arrays or paths"
    )


def dumps(obj: Any) -> str:
    """Returns compact JSON for obj, with exact floats and the non-finite encoding above.

    Args:
        obj: dicts, lists, strings, numbers, bools, None, numpy arrays and scalars, paths.

    Raises:
        TypeError: when obj holds anything else (see :func:`to_jsonable`).
    """
    text = json.dumps(obj, separators=(",", ":"), default=to_jsonable)
    # Fast path: finite data never produces these tokens. A key or string that happens to
    # contain them only sends us down the exact slow path below.
    if _NONFINITE_TOKENS[0] in text or _NONFINITE_TOKENS[1] in text:
        return _dumps_slow(obj)
    return text


def _float_token(x: float) -> str:
    if math.isnan(x):
        return "null"
    if math.isinf(x):
        return "1e999" if x > 0 else "-1e999"
    return float.__repr__(x)


def _dumps_slow(obj: Any) -> str:
    """Encodes obj recursively, writing each float with :func:`_float_token`."""
    if isinstance(obj, float):
        return _float_token(obj)
    if isinstance(obj, Mapping):
        items = (f"{_ENCODER.encode(str(k))}:{_dumps_slow(v)}" for k, v in obj.items())
        return "{" + ",".join(items) + "}"
    if isinstance(obj, list):
        return "[" + ",".join(_dumps_slow(v) for v in obj) + "]"
    if isinstance(obj, (str, int, bool)) or obj is None:
        return _ENCODER.encode(obj)
    return _dumps_slow(to_jsonable(obj))


class _Token:
    """An object whose repr is a fixed JSON token, for ``%r`` slots holding non-finite values."""

    __slots__ = ("text",)

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text


_NULL, _POS_INF, _NEG_INF = _Token("null"), _Token("1e999"), _Token("-1e999")


def _finite_or_token(x: float) -> float | _Token:
    if math.isfinite(x):
        return x
    return _NULL if math.isnan(x) else (_POS_INF if x > 0 else _NEG_INF)


class FlatEncoder:
    """Encodes a flat object of fixed fields (scalars and fixed-length vectors of floats) fast.

    The JSON skeleton is built once; :meth:`encode` takes the values of all fields in order,
    flattened, and returns exactly the text ``dumps`` would give for the same dict.

    Args:
        fields: field name -> vector length, or None for a scalar, in message order.
    """

    def __init__(self, fields: Mapping[str, int | None]):
        """Builds the JSON template, one ``%r`` slot per scalar and per vector element."""
        parts = []
        for name, length in fields.items():
            key = _ENCODER.encode(str(name)).replace("%", "%%")
            slots = "%r" if length is None else "[" + ",".join(["%r"] * length) + "]"
            parts.append(f"{key}:{slots}")
        self._template = "{" + ",".join(parts) + "}"
        self.size = sum(1 if n is None else n for n in fields.values())

    def encode(self, values: list[float]) -> bytes:
        """Returns the UTF-8 JSON of the flattened field values (floats, len == self.size)."""
        # sum() is NaN or inf if any value is (or, harmlessly, if finite values overflow).
        if not math.isfinite(sum(values)):
            values = [_finite_or_token(x) for x in values]
        return (self._template % tuple(values)).encode()
