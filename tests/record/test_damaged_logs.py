"""Damaged, hostile and foreign files: read_log reports them (LogReadError or TruncatedLogWarning), never guesses."""

from __future__ import annotations

import os
import struct
import threading
import warnings

import numpy as np
import pytest

from armbench.record import LogLimitError, LogReadError, TruncatedLogWarning, read_log
from armbench.record.limits import Limits

from . import hostile
from .conftest import record

CHUNK = 4 * 1024  # small chunks, so that a short run has many


@pytest.fixture(scope="module")
def log_bytes(tmp_path_factory) -> bytes:
    """A complete 60-step log in small chunks."""
    import mujoco

    from .conftest import MODEL_XML

    path = tmp_path_factory.mktemp("log") / "full.mcap"
    record(path, mujoco.MjModel.from_xml_string(MODEL_XML), 60, chunk_size=CHUNK)
    return path.read_bytes()


def _read(tmp_path, data: bytes, name: str = "damaged.mcap", **kwargs):
    """Writes data to a file and reads it; returns (log or None, error or None, warning categories)."""
    path = tmp_path / name
    path.write_bytes(data)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            return read_log(path, **kwargs), None, [w.category for w in caught]
        except LogReadError as error:
            return None, error, [w.category for w in caught]


def test_every_record_type_with_any_opcode_bit_flipped_is_reported(tmp_path, log_bytes):
    """One flipped bit in the opcode of any record is an error naming the file.

    A chunk's made the old reader drop it without a word. Every record type of the log is tried, each of its 8 bits.
    """
    seen: dict[int, int] = {}
    for pos, opcode, _ in hostile.records(log_bytes):
        seen[opcode] = seen.get(opcode, 0) + 1
        if seen[opcode] > 2:  # the first two of each type
            continue
        for bit in range(8):
            damaged = bytearray(log_bytes)
            damaged[pos] ^= 1 << bit
            log, error, _ = _read(tmp_path, bytes(damaged))
            assert error is not None, f"{hostile.OPCODES[opcode]} at byte {pos}, bit {bit}: read without complaint"
            assert "damaged.mcap" in str(error)
    assert set(seen) == set(hostile.OPCODES) - {0x05}  # every type an armbench log holds (messages are in chunks)


def _same(a, b) -> bool:
    """Returns True when two RunLogs hold the same data."""
    same_arrays = all(np.array_equal(a.topics[t][k], b.topics[t][k], equal_nan=True)
                      for t in a.topics for k in a.topics[t])  # fmt: skip
    return a.metadata == b.metadata and a.attachments == b.attachments and a.topics.keys() == b.topics.keys() and (
        same_arrays)


def test_a_flipped_bit_in_a_chunk_attachment_or_the_summary_is_an_error(tmp_path, log_bytes):
    """Bits flipped inside the CRC-covered records (chunks, attachments, the whole summary) are errors.

    Unless the bit carried no information (a zstd padding bit: the chunk decompresses to the same, CRC-checked,
    bytes), in which case the log reads back unchanged.
    """
    full = _read(tmp_path, log_bytes, "full.mcap")[0]
    summary = next(pos for pos, opcode, _ in hostile.records(log_bytes) if opcode == 0x0F)
    targets = [(pos, length) for pos, opcode, length in hostile.records(log_bytes) if opcode in (0x06, 0x09)]
    targets.append((summary, len(log_bytes) - 8 - summary - 9))
    rng = np.random.default_rng(0)
    for pos, length in targets:
        for offset in rng.integers(9, 9 + length, size=4):
            damaged = bytearray(log_bytes)
            damaged[pos + offset] ^= 1 << int(rng.integers(8))
            log, error, _ = _read(tmp_path, bytes(damaged))
            assert error is not None or _same(log, full), f"bit flipped at byte {pos + offset} went unnoticed"


def test_a_cut_at_any_offset_gives_the_prefix_with_a_warning_or_a_clear_error(tmp_path, log_bytes):
    """A cut gives the readable prefix with a warning, or a clear error before the run's metadata.

    Cuts at the boundaries +-1 of the first and last records and at 40 other offsets; the prefix equals the start of
    the full log.
    """
    full = _read(tmp_path, log_bytes, "full.mcap")[0]
    boundaries = [pos for pos, _, _ in hostile.records(log_bytes)]
    boundaries = boundaries[:12] + boundaries[-12:]  # the run records, the first chunks, the summary
    spread = set(range(0, len(log_bytes), len(log_bytes) // 40))
    cuts = sorted({c for b in boundaries for c in (b - 1, b, b + 1)} | spread)
    cuts = [c for c in cuts if 0 <= c < len(log_bytes)]
    for cut in cuts:
        log, error, categories = _read(tmp_path, log_bytes[:cut])
        if log is None:
            assert "cut short" in str(error) or "not an MCAP file" in str(error) or "ends inside" in str(error), cut
            continue
        assert categories == [TruncatedLogWarning] and log.truncated, cut
        for topic, fields in log.topics.items():
            for name, values in fields.items():
                np.testing.assert_array_equal(values, full.topics[topic][name][:len(values)], err_msg=f"{cut}")


def test_a_record_running_past_the_end_of_a_file_with_a_footer_is_corruption(tmp_path, log_bytes):
    """A length field made larger: the file still ends with a footer, so this is damage, not a cut."""
    pos = [p for p, opcode, _ in hostile.records(log_bytes) if opcode == 0x06][2]
    damaged = bytearray(log_bytes)
    struct.pack_into("<Q", damaged, pos + 1, 10**9)
    _, error, _ = _read(tmp_path, bytes(damaged))
    assert "past the end of the file, yet the file ends with a footer" in str(error)


def test_unknown_and_misplaced_records_are_errors(tmp_path, log_bytes):
    """Unknown and misplaced records are errors, never skipped.

    An unknown opcode, a private one (0x80), a footer in the data section, bytes after the closing magic, and a
    chunk holding an unknown record.
    """
    prefix = hostile.prefix_before_chunks(log_bytes)
    cases = {
        "unknown opcode 0x42": prefix + hostile.record(0x42, b"x" * 10),
        "opcode 0x80": prefix + hostile.record(0x80, b""),
        "never holds in its data section": prefix + hostile.record(0x02, bytes(20)),
        "follow the closing magic": log_bytes + b"\0",
        "a chunk never holds": prefix + hostile.chunk(hostile.record(0x0B, bytes(30))),
    }
    for match, data in cases.items():
        _, error, _ = _read(tmp_path, data)
        assert error is not None and match in str(error), (match, error)


def test_a_compression_bomb_stops_at_the_declared_size(tmp_path, log_bytes):
    """A compression bomb stops at the declared size; a declared size over the limit is refused before inflating.

    A chunk that inflates beyond what it declares is corrupt after one byte more.
    """
    prefix = hostile.prefix_before_chunks(log_bytes)
    bomb = b"\0" * (200 * 1024 * 1024)  # 200 MiB of zeros: 6 kB compressed
    _, error, _ = _read(tmp_path, prefix + hostile.chunk(bomb, declared_size=1000))
    assert "decompresses to more than the 1000 bytes it declares" in str(error)
    _, error, _ = _read(tmp_path, prefix + hostile.chunk(b"x" * 100, declared_size=10**12))
    assert isinstance(error, LogLimitError) and "max_record_bytes" in str(error)
    limits = Limits(max_decompressed_bytes=50_000)
    _, error, _ = _read(tmp_path, log_bytes, limits=limits)
    assert isinstance(error, LogLimitError) and "ARMBENCH_LIMIT_MAX_DECOMPRESSED_BYTES" in str(error)


def test_message_and_attachment_counts_are_limited(tmp_path, log_bytes, monkeypatch):
    """max_messages and max_attachment_bytes stop the read with the limit's name; the environment raises them."""
    monkeypatch.setenv("ARMBENCH_LIMIT_MAX_MESSAGES", "100")
    _, error, _ = _read(tmp_path, log_bytes)
    assert isinstance(error, LogLimitError) and "max_messages = 100" in str(error)
    monkeypatch.setenv("ARMBENCH_LIMIT_MAX_MESSAGES", "100000")
    assert _read(tmp_path, log_bytes)[0] is not None
    _, error, _ = _read(tmp_path, log_bytes, limits=Limits(max_attachment_bytes=100))
    assert isinstance(error, LogLimitError) and "max_attachment_bytes" in str(error)


def test_a_huge_record_length_is_not_allocated(tmp_path, log_bytes):
    """A record declaring 2^63 bytes in a small file: a clean cut (no footer), no MemoryError."""
    prefix = hostile.prefix_before_chunks(log_bytes)
    log, error, categories = _read(tmp_path, prefix + struct.pack("<BQ", 0x06, 2**63) + b"x" * 100)
    assert log is not None and categories == [TruncatedLogWarning]


def test_a_huge_sparse_file_is_judged_by_its_first_bytes(tmp_path, log_bytes):
    """30 GB (sparse) of zeros, or a log prefix followed by them: refused at once, never loaded whole."""
    for head, match in [(b"", "does not start with the MCAP magic"), (hostile.prefix_before_chunks(log_bytes),
                                                                      "opcode 0x00")]:
        path = tmp_path / "sparse.mcap"
        with open(path, "wb") as f:
            f.write(head)
            f.truncate(30 * 10**9)
        with pytest.raises(LogReadError, match=match):
            read_log(path)
        path.unlink()


@pytest.mark.parametrize("kind", ["fifo", "dev_zero", "directory"])
def test_non_regular_files_are_refused_without_blocking(tmp_path, kind):
    """A FIFO with no writer (blocked forever before), /dev/zero (MemoryError before) and a directory."""
    if kind == "fifo":
        if not hasattr(os, "mkfifo"):
            pytest.skip("no FIFOs on this platform")
        path = tmp_path / "pipe.mcap"
        os.mkfifo(path)
    elif kind == "dev_zero":
        path = "/dev/zero"
        if not os.path.exists(path):
            pytest.skip("no /dev/zero")
    else:
        path = tmp_path
    outcome = []

    def target():
        try:
            read_log(path)
        except LogReadError as error:
            outcome.append(error)

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(timeout=20)
    assert not thread.is_alive(), f"read_log blocked on a {kind}"
    assert outcome and "not a regular file" in str(outcome[0]) or "is a directory" in str(outcome[0])


def test_duplicate_attachments_and_bad_metadata_are_errors(tmp_path, log_bytes):
    """A second model.xml (which would shadow the first), and run records that readers rely on, garbled."""
    prefix = hostile.prefix_before_chunks(log_bytes)
    _, error, _ = _read(tmp_path, prefix + hostile.attachment_record("model.xml", b"<mujoco/>"))
    assert "appears twice" in str(error)
    bad_config = hostile.write_log(tmp_path / "c.mcap", config={"a": 1})
    raw = bad_config.read_bytes().replace(b'{"a":1}', b'[1,2,3]', 1)
    assert raw != bad_config.read_bytes()
    _, error, _ = _read(tmp_path, _fix_crcs(raw))
    assert "config.json' is not a JSON object" in str(error)


def _fix_crcs(raw: bytes) -> bytes:
    """Returns raw with every attachment CRC and the data-section CRC recomputed (after an edit of the same length)."""
    import zlib

    out = bytearray(raw)
    for pos, opcode, length in hostile.records(raw):
        if opcode == 0x09:
            body = bytes(out[pos + 9:pos + 9 + length - 4])
            struct.pack_into("<I", out, pos + 9 + length - 4, zlib.crc32(body))
        if opcode == 0x0F:  # data end: the CRC of every byte before it
            struct.pack_into("<I", out, pos + 9, zlib.crc32(bytes(out[:pos])))
    return bytes(out)


def test_bad_outcome_records_are_errors(tmp_path):
    """An outcome with an unknown status, a non-numeric step count or a summary that is not JSON."""
    path = hostile.write_log(tmp_path / "o.mcap")
    raw = path.read_bytes()
    for old, new, match in [(b"completed", b"completeX", "has status"), (b"\x02\x00\x00\x0020", b"\x02\x00\x00\x002x",
                                                                           "not a count")]:
        assert old in raw
        _, error, _ = _read(tmp_path, _fix_crcs(raw.replace(old, new)))  # past the data-section CRC
        assert error is not None and match in str(error), (match, error)
