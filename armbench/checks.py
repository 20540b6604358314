"""Checks of user input shared by every layer: a value's type, finiteness and range, with one-line errors.

Every boundary of armbench (``ArmEnv(...)`` and ``gymnasium.make`` keyword arguments, task parameters, gains,
suite and sweep files, the run configuration, the command line) checks its values with these functions, so
a bad value fails where it enters, with a ``ValueError`` that names it, says what it must be and quotes it:
``duration must be a finite number > 0 (s), got inf``. The command line turns that into one line and exit
status 2.

This module imports nothing of armbench, so every layer may use it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

# Seeds are stored in logs and results as JSON integers and handed to numpy, which takes 64-bit values.
SEED_LIMIT = 2**63


@dataclass(frozen=True)
class Range:
    """An interval of valid values, closed unless ``low_open`` / ``high_open``; the default is every number."""

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: float) -> bool:
        """Returns True when value lies in the interval."""
        above_low = value > self.low if self.low_open else value >= self.low
        below_high = value < self.high if self.high_open else value <= self.high
        return above_low and below_high

    def __str__(self) -> str:
        """Returns the interval as text: ``> 0``, ``>= 1``, ``in [0, 1)``, or empty for every number."""
        low, high = (_bound_text(x) for x in (self.low, self.high))
        if math.isinf(self.low) and math.isinf(self.high):
            return ""
        if math.isinf(self.high):
            return f"{'>' if self.low_open else '>='} {low}"
        if math.isinf(self.low):
            return f"{'<' if self.high_open else '<='} {high}"
        return f"in {'(' if self.low_open else '['}{low}, {high}{')' if self.high_open else ']'}"


def _bound_text(x: float) -> str:
    """Returns an interval's end as text: 2^63 for the seed limit, an integer exactly, else 6 digits."""
    if x == SEED_LIMIT:
        return "2^63"
    if math.isfinite(x) and float(x).is_integer() and abs(x) < 1e16:
        return str(int(x))
    return f"{x:g}"


FINITE = Range()
POSITIVE = Range(0.0, low_open=True)
NON_NEGATIVE = Range(0.0)


def _what(kind: str, valid: Range, unit: str) -> str:
    """Returns ``a finite number > 0 (s)``: the description of the valid values in an error message."""
    return " ".join(part for part in (kind, str(valid), f"({unit})" if unit else "") if part)


def _short(value: Any) -> str:
    """Returns repr(value), cut to 80 characters (an error message stays one readable line)."""
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _is_number(value: Any) -> bool:
    """Returns True for an int or float (numpy's too), not a bool."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def number(value: Any, name: str, valid: Range = FINITE, unit: str = "") -> float:
    """Returns value as a float after checking that it is a finite number in ``valid``.

    Args:
        value: the user's value.
        name: how the error message names it (``duration``, ``task parameter 'radius' of 'circle'``).
        valid: the valid interval.
        unit: the unit, for the message.

    Raises:
        ValueError: for a non-number (a bool, text, a list, None), NaN, an infinity or a value out of range.
    """
    what = _what("a finite number", valid, unit)
    if not _is_number(value):
        raise ValueError(f"{name} must be {what}, got {_short(value)}")
    try:
        result = float(value)
    except OverflowError:  # an int beyond the float range
        result = math.inf
    if not math.isfinite(result) or result not in valid:
        raise ValueError(f"{name} must be {what}, got {_short(value)}")
    return result


def optional_number(value: Any, name: str, valid: Range = FINITE, unit: str = "") -> float | None:
    """Returns None for None, else ``number(value, ...)``."""
    return None if value is None else number(value, name, valid, unit)


def integer(value: Any, name: str, valid: Range = FINITE, unit: str = "") -> int:
    """Returns value as an int after checking that it is an integer in ``valid`` (2.0 counts, 2.5 does not).

    Raises:
        ValueError: for a non-integer (a bool, text, 2.5, NaN) or a value out of range.
    """
    what = _what("an integer", valid, unit)
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        result = int(value)
    elif isinstance(value, (float, np.floating)) and math.isfinite(value) and float(value).is_integer():
        result = int(value)
    else:
        raise ValueError(f"{name} must be {what}, got {_short(value)}")
    if result not in valid:
        raise ValueError(f"{name} must be {what}, got {_short(value)}")
    return result


def seed(value: Any, name: str = "seed") -> int:
    """Returns a seed: an integer in [0, 2^63)."""
    return integer(value, name, Range(0, SEED_LIMIT, high_open=True))


def numbers(value: Any, name: str, valid: Range = FINITE, length: int | None = None, unit: str = "") -> np.ndarray:
    """Returns a number or a flat sequence of numbers as a float array, each finite and in ``valid``.

    Args:
        value: a number, a list or tuple of numbers, or a 1-D numeric array.
        name: how the message names the value.
        valid: the valid interval of every entry.
        length: when given, the result has this many entries: a single number is repeated, a sequence must
            have 1 or ``length`` entries.
        unit: the unit, for the message.

    Returns:
        shape (length,) when ``length`` is given, else () for a number and (k,) for a sequence.

    Raises:
        ValueError: for text, nested sequences, a bool, a non-finite or out-of-range entry, or a wrong length.
    """
    what = _what("a finite number", valid, unit)
    what += " or a list of them" if length is None else f" or a list of {length} of them" if length > 1 else ""
    if _is_number(value):
        entries = [value]
        scalar = True
    elif isinstance(value, np.ndarray) and value.ndim <= 1 and value.dtype.kind in "iuf":
        entries, scalar = list(value.reshape(-1)), value.ndim == 0
    elif isinstance(value, Sequence) and not isinstance(value, (str, bytes)) and all(map(_is_number, value)):
        entries, scalar = list(value), False
    else:
        raise ValueError(f"{name} must be {what}, got {_short(value)}")
    try:
        array = np.array([float(entry) for entry in entries], dtype=float)
    except OverflowError:
        array = np.array([math.inf])
    if not array.size or not np.isfinite(array).all() or not all(float(x) in valid for x in array):
        raise ValueError(f"{name} must be {what}, got {_short(value)}")
    if length is not None:
        if len(array) == 1:
            return np.full(length, array[0])
        if len(array) != length:
            raise ValueError(f"{name} needs 1 or {length} values, got {len(array)}: {_short(value)}")
        return array
    return array[0] if scalar else array


def text(value: Any, name: str) -> str:
    """Returns value after checking that it is a string.

    Raises:
        ValueError: for any other type.
    """
    if not isinstance(value, str):
        raise ValueError(f"{name} must be text, got {_short(value)}")
    return value


def table(value: Any, name: str) -> Mapping[str, Any]:
    """Returns value after checking that it is a mapping with text keys (a TOML table, a dict of kwargs).

    Raises:
        ValueError: for any other type, or a key that is not text.
    """
    if not isinstance(value, Mapping) or not all(isinstance(key, str) for key in value):
        raise ValueError(f"{name} must be a table of names to values, got {_short(value)}")
    return value


def names(value: Any, name: str) -> tuple[str, ...]:
    """Returns a list of distinct strings as a tuple.

    Raises:
        ValueError: for another type, an entry that is not text, or a name given twice.
    """
    if not isinstance(value, (list, tuple)) or not all(isinstance(entry, str) for entry in value):
        raise ValueError(f"{name} must be a list of names, got {_short(value)}")
    twice = sorted({entry for entry in value if value.count(entry) > 1})
    if twice:
        raise ValueError(f"{name} names {twice} more than once")
    return tuple(value)
