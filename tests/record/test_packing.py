"""Tests of armbench.record.packing: fixed shapes and keys of the per-step values."""

import json

import numpy as np
import orjson
import pytest

from armbench.record.packing import FlatMessage, SignalPacker, as_vector, skeleton


def test_signals_are_written_as_floats_with_booleans_as_zero_and_one():
    """Signals are written as floats with booleans as zero and one."""
    packer = SignalPacker("/armbench/plant", {"clipped": np.array([True, False]), "n": 3})
    message = json.loads(packer.encode(0.5, {"clipped": [False, True], "n": np.int64(4)}))
    assert message == {"t": 0.5, "clipped": [0.0, 1.0], "n": 4.0}
    assert packer.shapes == {"clipped": 2, "n": None}


def test_the_time_key_is_reserved():
    """The time key is reserved."""
    with pytest.raises(ValueError, match="'t' is reserved"):
        SignalPacker("/armbench/controller", {"t": 1.0})


def test_matrices_are_rejected_with_their_shape():
    """Matrices are rejected with their shape."""
    with pytest.raises(ValueError, match=r"'M' has shape \(2, 2\); log scalars or 1-D vectors"):
        SignalPacker("/armbench/controller", {"M": np.eye(2)})


def test_a_vector_of_the_wrong_shape_is_rejected_with_both_shapes():
    """A vector of the wrong shape is rejected with both shapes."""
    with pytest.raises(ValueError, match=r"tau must have shape \(3,\), got shape \(3, 1\)"):
        as_vector("tau", np.zeros((3, 1)), 3)


def _fast(message: FlatMessage, t: float, values: dict) -> bytes | None:
    """The fast path as the recorder takes it: plain data, orjson, then the skeleton check (None: rejected)."""
    try:
        data = orjson.dumps(message.plain(t, values))
    except Exception:  # noqa: BLE001 - any failure means the checked path
        return None
    return data if skeleton(data) == message.skeleton else None


def _bits(data: bytes) -> dict:
    """Returns each field of a JSON message as the uint64 bit patterns of its float64 values."""
    return {k: np.asarray(v, dtype=np.float64).view(np.uint64).tolist() for k, v in json.loads(data).items()}


SHAPES = {"s": 3, "act_time": None, "theta_hat": 7, "clipped": None}


def test_the_fast_path_writes_the_values_of_the_checked_path_bit_for_bit():
    """For float64 arrays and scalars of every magnitude, the fast path is taken and reads back exactly."""
    message = FlatMessage("/armbench/controller", SHAPES)
    rng = np.random.default_rng(3)
    for k in range(300):
        scale = 10.0 ** rng.integers(-300, 300)
        values = {"s": rng.standard_normal(3) * scale, "act_time": np.float64(rng.random() * 1e-5),
                  "theta_hat": rng.standard_normal(20)[::3].copy() * scale, "clipped": float(k % 3)}  # fmt: skip
        if k % 10 == 0:
            values["s"] = rng.standard_normal(3).astype(np.float32)  # tolist() widens float32 exactly
        t = 0.001 * k
        fast = _fast(message, t, values)
        assert fast is not None, values
        assert _bits(fast) == _bits(message.encode(t, values))


@pytest.mark.parametrize("name, value", [
    ("NaN", np.array([1.0, np.nan, 2.0])),
    ("infinity", np.array([1.0, np.inf, -np.inf])),
    ("booleans", np.array([True, False, True])),
    ("too long", np.zeros(4)),
    ("too short", np.zeros(2)),
    ("a matrix", np.zeros((3, 1))),
    ("a list", [1.0, 2.0, 3.0]),
    ("a scalar", np.float64(1.0)),
])
def test_values_the_fast_path_cannot_write_exactly_are_left_to_the_checked_path(name, value):
    """NaN, infinities, booleans, wrong shapes and non-arrays fail the skeleton check (or raise)."""
    message = FlatMessage("/armbench/controller", SHAPES)
    values = {"s": value, "act_time": 1e-6, "theta_hat": np.zeros(7), "clipped": 0.0}
    assert _fast(message, 0.5, values) is None, name


def test_a_shorter_and_a_longer_vector_that_compensate_are_caught():
    """Lengths that keep the total number of values (and of commas) still change the skeleton."""
    message = FlatMessage("/armbench/state", {"q": 2, "qd": 2})
    assert _fast(message, 0.0, {"q": np.zeros(2), "qd": np.zeros(2)}) is not None
    assert _fast(message, 0.0, {"q": np.zeros(3), "qd": np.zeros(1)}) is None


def test_the_checked_path_writes_booleans_and_integers_as_floats():
    """The checked path converts what the fast path refuses."""
    message = FlatMessage("/armbench/plant", {"clipped": 2, "n": None})
    assert json.loads(message.encode(0.5, {"clipped": np.array([True, False]), "n": 3})) == {
        "t": 0.5, "clipped": [1.0, 0.0], "n": 3.0}
