"""Tests of armbench.record.packing: fixed shapes and keys of the per-step values."""

import json

import numpy as np
import pytest

from armbench.record.packing import SignalPacker, as_vector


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
