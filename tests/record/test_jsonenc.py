"""Tests of armbench.record.jsonenc: exact floats and valid JSON for non-finite values."""

import json
import math
import struct

import numpy as np
import pytest

from armbench.record.jsonenc import dumps, encode_flat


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


def _bit_patterns(message: dict) -> dict:
    """Returns each field of a decoded message as the uint64 bit patterns of its float64 values."""
    return {k: np.asarray(v, dtype=np.float64).view(np.uint64).tolist() for k, v in message.items()}


def _hard_floats() -> np.ndarray:
    """Returns float64 values whose shortest text is awkward: extremes, subnormals, exponents, random bits."""
    rng = np.random.default_rng(1)
    special = [5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, -0.0, 0.0, 0.1, 1 / 3, 1e-5, 1e-7,
               1e16, 1e21, 1e22, 2.0**53 + 2, 123456789012345678.0, 1.0, 100.0]  # fmt: skip
    bits = rng.integers(0, 2**64, 2000, dtype=np.uint64, endpoint=False).view(np.float64)
    scaled = rng.standard_normal(2000) * 10.0 ** rng.integers(-300, 300, 2000)
    values = np.concatenate([special, rng.standard_normal(2000), scaled, bits])
    return values[np.isfinite(values)]


def test_encode_flat_reads_back_the_values_of_dumps_bit_for_bit():
    """The fast encoder and the plain one give the same float64 values, for every awkward float."""
    values = _hard_floats()
    message = {"t": float(values[0]), "np_scalar": values[1], "q": values[2:8], "%odd key\"": values,
               "ünïcode": values[::-1].copy()}  # fmt: skip
    fast, plain = _strict_loads(encode_flat(message)), _strict_loads(dumps(message))
    assert list(fast) == list(message)
    assert _bit_patterns(fast) == _bit_patterns(plain)
    assert _bit_patterns(fast)["%odd key\""] == values.view(np.uint64).tolist()


@pytest.mark.parametrize("values", [
    [0.25, math.nan, math.inf, -math.inf, -0.0],
    [math.inf, 1.0, 2.0, 3.0, 4.0],
    [1e308, 1e308, 1.0, 2.0, -math.inf],
])
def test_encode_flat_writes_non_finite_values_as_dumps_does(values):
    """NaN and the infinities give exactly the text of dumps (null, 1e999, -1e999)."""
    message = {"t": values[0], "q": np.array(values[1:4]), "s": values[4]}
    assert encode_flat(message) == dumps(message).encode()


def test_encode_flat_falls_back_to_dumps_for_arrays_orjson_refuses():
    """A strided (non-contiguous) array is encoded all the same, with the values of dumps."""
    values = np.arange(12.0) / 7
    message = {"t": 0.5, "q": values[::3]}
    assert _bit_patterns(_strict_loads(encode_flat(message))) == _bit_patterns(_strict_loads(dumps(message)))


def test_encode_flat_rejects_objects_that_are_not_data_with_their_type():
    """Encode flat rejects objects that are not data with their type."""
    with pytest.raises(TypeError, match="cannot write a object"):
        encode_flat({"x": object()})
