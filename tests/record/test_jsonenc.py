"""Tests of armbench.record.jsonenc: exact floats and valid JSON for non-finite values."""

import json
import math
import struct

import numpy as np
import pytest

from armbench.record.jsonenc import FlatEncoder, dumps


def _strict_loads(text: str):
    """json.loads that fails on the non-standard tokens NaN, Infinity, -Infinity."""

    def reject(token):
        raise ValueError(f"invalid JSON token {token}")

    return json.loads(text, parse_constant=reject)


def _bits(x: float) -> int:
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def test_floats_round_trip_bit_exactly():
    """Floats round trip bit exactly."""
    rng = np.random.default_rng(0)
    values = [*rng.standard_normal(200), *(rng.standard_normal(50) * 1e300), 5e-324,
              2.2250738585072014e-308, -0.0, 0.1, 1 / 3, 1e16, 2.0**53 + 2]
    back = _strict_loads(dumps({"v": [float(v) for v in values]}))["v"]
    assert [_bits(v) for v in back] == [_bits(v) for v in values]


def test_non_finite_values_are_written_as_valid_json_and_read_back():
    """Non finite values are written as valid json and read back."""
    text = dumps({"a": [1.5, math.nan, math.inf, -math.inf], "b": math.nan})
    assert text == '{"a":[1.5,null,1e999,-1e999],"b":null}'
    decoded = _strict_loads(text)
    back = np.asarray(decoded["a"], dtype=float)
    assert back[0] == 1.5 and math.isnan(back[1]) and back[2] == math.inf and back[3] == -math.inf


def test_keys_that_spell_nan_do_not_break_the_encoding():
    """Keys that spell nan do not break the encoding."""
    assert _strict_loads(dumps({"NaN_count": 1.0, "Infinity": [2.0]})) == {
        "NaN_count": 1.0, "Infinity": [2.0]}


def test_numpy_values_and_tuples_are_written_as_plain_json():
    """Numpy values and tuples are written as plain json."""
    obj = {"arr": np.array([1.0, np.nan]), "f32": np.float32(0.5), "i": np.int64(3), "t": (1, 2)}
    assert _strict_loads(dumps(obj)) == {"arr": [1.0, None], "f32": 0.5, "i": 3, "t": [1, 2]}


def test_objects_that_are_not_data_are_rejected_with_their_type():
    """Objects that are not data are rejected with their type."""
    with pytest.raises(TypeError, match="cannot write a object"):
        dumps({"x": object()})


@pytest.mark.parametrize("values", [
    [0.25, 1.0, -2.0, 3.5, 1e-300],
    [0.25, math.nan, math.inf, -math.inf, -0.0],
    [1e308, 1e308, 1.0, 2.0, 3.0],  # a finite sum overflows: the slow path must still be exact
])
def test_flat_encoder_gives_the_same_text_as_dumps(values):
    """Flat encoder gives the same text as dumps."""
    fields = {"t": None, "q": 3, "%odd key\"": 1}
    expected = dumps({"t": values[0], "q": values[1:4], "%odd key\"": values[4:5]}).encode()
    assert FlatEncoder(fields).encode(values) == expected
