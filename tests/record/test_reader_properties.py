"""Property-based tests of read_log: whatever the bytes, it returns a RunLog or raises LogReadError.

Accepted outcomes are exactly the documented ones: a RunLog (with at most a TruncatedLogWarning) or
LogReadError and its subclasses. Anything else (IndexError, struct.error, MemoryError, RecursionError, a
hang, a file opened other than the log) fails the property.
"""

from __future__ import annotations

import sys
import warnings

import mujoco
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armbench.record import LogReadError, TruncatedLogWarning, read_log

from . import hostile
from .conftest import MODEL_XML, record

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
_opened: list[str] = []
_watching = [False]


def _audit(event: str, args) -> None:
    """Notes every file Python opens while a property is being checked."""
    if _watching[0] and event == "open" and isinstance(args[0], str):
        _opened.append(args[0])


sys.addaudithook(_audit)


@pytest.fixture(scope="module")
def small_log(tmp_path_factory) -> bytes:
    """A complete 60-step log in 4 kB chunks."""
    path = tmp_path_factory.mktemp("log") / "small.mcap"
    record(path, mujoco.MjModel.from_xml_string(MODEL_XML), 60, chunk_size=4096)
    return path.read_bytes()


def _check(path, data: bytes) -> None:
    """Reads data from path and asserts the outcome is a documented one, and that nothing else was opened."""
    path.write_bytes(data)
    _opened.clear()
    _watching[0] = True
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                log = read_log(path)
            except LogReadError as error:
                assert str(path) in str(error)
                log = None
    finally:
        _watching[0] = False
    assert {w.category for w in caught} <= {TruncatedLogWarning}, [str(w.message) for w in caught]
    if log is not None:
        assert log.truncated == bool(caught)
        assert isinstance(log.config, dict) and isinstance(log.model_xml, str)  # the properties readers use
        assert log.outcome is None or log.outcome["status"] in ("completed", "interrupted")
    assert all(p == str(path) or p.endswith((".py", ".pyc", ".so")) for p in _opened), _opened


@SETTINGS
@given(data=st.binary(max_size=2048), magic=st.booleans())
def test_random_bytes_are_refused_cleanly(tmp_path, data, magic):
    """Random bytes, with or without the MCAP magic in front."""
    _check(tmp_path / "random.mcap", (b"\x89MCAP0\r\n" if magic else b"") + data)


@SETTINGS
@given(edits=st.lists(st.tuples(st.integers(0, 10**9), st.integers(0, 255)), min_size=1, max_size=6))
def test_a_log_with_bytes_overwritten_anywhere(tmp_path, small_log, edits):
    """A valid log with a few bytes set to random values (opcodes, lengths, bodies, CRCs...)."""
    data = bytearray(small_log)
    for where, value in edits:
        data[where % len(data)] = value
    _check(tmp_path / "edited.mcap", bytes(data))


@SETTINGS
@given(cut=st.integers(0, 10**9), flip=st.one_of(st.none(), st.tuples(st.integers(0, 10**9), st.integers(0, 7))))
def test_a_log_cut_anywhere_and_perhaps_damaged(tmp_path, small_log, cut, flip):
    """A valid log cut at any offset, with or without one bit flipped before the cut."""
    data = bytearray(small_log[:cut % (len(small_log) + 1)])
    if flip is not None and data:
        data[flip[0] % len(data)] ^= 1 << flip[1]
    _check(tmp_path / "cut.mcap", bytes(data))


@SETTINGS
@given(records=st.lists(st.tuples(st.integers(0, 255), st.binary(max_size=64)), max_size=8))
def test_well_framed_records_of_any_kind_after_a_valid_start(tmp_path, small_log, records):
    """The valid start of a log followed by records with any opcode and body (framing intact)."""
    data = hostile.prefix_before_chunks(small_log) + b"".join(hostile.record(op, body) for op, body in records)
    _check(tmp_path / "framed.mcap", data)
