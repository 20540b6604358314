"""Gains are checked where they are resolved: finite, of the right length, in the range each law declares."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from armbench.checks import FINITE
from armbench.controllers import controller_names, gain_names, get_controller_class
from armbench.controllers.base import gain_ranges, resolve_gains

BUILT_IN = [name for name in controller_names() if get_controller_class(name).__module__.startswith("armbench.")]


@pytest.mark.parametrize("name", BUILT_IN)
def test_every_gain_of_a_built_in_law_declares_its_range(name):
    """A law says what its equations need of each gain (a gain without a declared range is only checked finite)."""
    cls = get_controller_class(name)
    declared = {}
    for base in reversed(cls.__mro__):
        declared.update(base.__dict__.get("gain_ranges", {}))
    assert set(gain_names(cls)) <= set(declared), sorted(set(gain_names(cls)) - set(declared))


@pytest.mark.parametrize(
    "name, gains, message",
    [
        ("pd", {"kp": float("nan")}, "gain 'kp' of 'pd' must be a finite number > 0"),
        ("pd", {"kp": [1.0, float("inf")]}, "gain 'kp' of 'pd' must be a finite number > 0"),
        ("pd", {"kd": -1.0}, "gain 'kd' of 'pd' must be a finite number >= 0"),
        ("pd", {"kp": "100"}, "got '100'"),
        ("pd", {"kp": True}, "got True"),
        ("pd", {"kp": [[1.0, 2.0]]}, "got [[1.0, 2.0]]"),
        ("pid", {"ki": -0.1}, "gain 'ki' of 'pid' must be a finite number >= 0"),
        ("pd_compensation", {"kd": 0.0}, "gain 'kd' of 'pd_compensation' must be a finite number > 0"),
        ("computed_torque", {"kp": 0.0}, "gain 'kp' of 'computed_torque' must be a finite number > 0"),
        ("computed_torque_plus", {"filter_rate": -1.0}, "gain 'filter_rate' of 'computed_torque_plus'"),
        ("adaptive", {"adaptation_rate": [1.0, 2.0]}, "gain 'adaptation_rate' of 'adaptive' must be a finite number"),
        ("adaptive", {"sliding_rate": 0.0}, "gain 'sliding_rate' of 'adaptive' must be a finite number > 0"),
        ("adaptive", {"parameter_bound": -0.5}, "gain 'parameter_bound' of 'adaptive' must be a finite number >= 0"),
        ("sliding_mode", {"model_error": 1.0}, "'model_error' of 'sliding_mode' must be a finite number in [0, 1)"),
        ("sliding_mode", {"layer_gain": 0.0}, "gain 'layer_gain' of 'sliding_mode' must be a finite number > 0"),
        ("sliding_mode", {"reaching_margin": -1.0}, "gain 'reaching_margin' of 'sliding_mode'"),
        ("pd", {"kp": [1.0, 2.0, 3.0]}, "gain 'kp' of 'pd' needs 1 or 2 values, got 3"),
        ("pd", {1: 2.0}, "gains must be a table"),
    ],
)
def test_a_bad_gain_is_a_value_error_that_names_it_and_its_range(name, gains, message):
    """NaN, infinite, negative, zero-where-divided, text and wrong-length gains are refused, naming the gain."""
    with pytest.raises(ValueError) as error:
        resolve_gains(get_controller_class(name), 2, None, gains)
    assert message in str(error.value)


VALUES = st.one_of(
    st.none(), st.booleans(), st.text(max_size=3), st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5), st.text(max_size=2)),
             max_size=4),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
)  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(BUILT_IN), n=st.integers(1, 7), data=st.data())
def test_resolved_gains_are_finite_and_in_range_or_refused_with_value_error(name, n, data):
    """resolve_gains on random names and values returns only finite gains in the law's ranges, else ValueError."""
    cls = get_controller_class(name)
    keys = st.one_of(st.sampled_from(gain_names(cls) or ["kp"]), st.text(max_size=3))
    overrides = data.draw(st.dictionaries(keys, VALUES, max_size=3))
    try:
        gains = resolve_gains(cls, n, None, overrides)
    except ValueError:
        return
    ranges = gain_ranges(cls)
    for key, value in gains.items():
        values = np.atleast_1d(value)
        assert np.isfinite(values).all() and all(float(x) in ranges.get(key, FINITE) for x in values), (key, value)
        assert values.shape in ((1,), (n,))
