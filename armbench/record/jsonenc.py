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

:func:`encode_flat` encodes a per-step message with orjson (about 50 times faster than ``repr`` on the
development machine), and with :func:`dumps` when it holds a non-finite value: the values :func:`dumps`
gives, not always the same text. (The recorder's fastest path, without any conversion or check, is
described in :mod:`armbench.record.packing`.)
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import PurePath
from typing import Any

import numpy as np
import orjson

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


def encode_flat(message: Mapping[str, Any]) -> bytes:
    """Returns the UTF-8 JSON of a per-step message: the values :func:`dumps` gives, fast.

    orjson writes each float64 as the shortest text that parses back to it (as ``repr`` does; the text
    can differ, e.g. ``0.00001`` for ``1e-05``), numpy arrays in bulk, and NaN and +-inf as ``null``.
    Output holding ``null`` is therefore re-encoded by :func:`dumps`, which keeps the infinities; so is
    anything orjson refuses (a non-contiguous array, a key that is not a string).

    Args:
        message: str keys -> Python floats, numpy float64 scalars or 1-D float64 arrays. Other numpy
            dtypes would be written in their own precision (float32 0.1 as ``0.1``), so convert first.

    Raises:
        TypeError: when message holds something that is not data (see :func:`to_jsonable`).
    """
    try:
        data = orjson.dumps(message, option=orjson.OPT_SERIALIZE_NUMPY)
    except orjson.JSONEncodeError:
        return dumps(message).encode()
    if b"null" in data:  # a NaN or an infinity (or a key spelling null: exact, only slower)
        return dumps(message).encode()
    return data
