"""Tests of armbench.record.read_log on cut, corrupt and foreign files."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from armbench.record import LogReadError, TruncatedLogWarning, read_log
from armbench.record.scan import scan_mcap

from .conftest import record
from .hostile import records

REPO = Path(__file__).resolve().parents[2]
CHUNK = 16 * 1024  # small chunks, so that a short run has many


@pytest.fixture
def full_log(tmp_path, model):
    """Records a complete 1500-step run in small chunks; returns its path and what read_log gives."""
    path = tmp_path / "full.mcap"
    record(path, model, 1500, chunk_size=CHUNK)
    return path, read_log(path)


@pytest.mark.parametrize("fraction", [0.35, 0.6, 0.95])
def test_a_file_cut_mid_chunk_gives_its_prefix_and_a_warning(tmp_path, full_log, fraction):
    """A file cut mid chunk gives its prefix and a warning."""
    path, full = full_log
    raw = path.read_bytes()
    chunks = [(pos, length) for pos, opcode, length in records(raw) if opcode == 0x06]
    start, length = chunks[int(fraction * len(chunks))]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(raw[:start + 9 + length // 2])  # half-way through that chunk
    with pytest.warns(TruncatedLogWarning, match=r"recovered \d+ messages .* complete chunks"):
        log = read_log(cut)
    assert log.truncated and log.outcome is None
    assert log.config == full.config and log.model_xml == full.model_xml
    n = len(log.topics["/armbench/state"]["t"])
    assert 0 < n < 1500
    for topic, fields in log.topics.items():
        for name, values in fields.items():
            np.testing.assert_array_equal(values, full.topics[topic][name][:len(values)])
            assert len(values) >= (0 if topic == "/tf" else n - 1), (topic, name)


@pytest.mark.parametrize("cut_from_end", [1, 30, 200])
def test_a_file_cut_in_its_summary_keeps_every_message(tmp_path, full_log, cut_from_end):
    """A file cut in its summary keeps every message."""
    path, full = full_log
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[:-cut_from_end])
    with pytest.warns(TruncatedLogWarning, match="recovered"):
        log = read_log(cut)
    assert log.truncated
    for topic, fields in full.topics.items():
        for name, values in fields.items():
            np.testing.assert_array_equal(log.topics[topic][name], values)


def test_a_file_cut_before_its_run_metadata_raises_log_read_error(tmp_path, full_log):
    """A file cut before its run metadata raises log read error."""
    path, _ = full_log
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[:60])
    with pytest.raises(LogReadError, match=r"cut\.mcap .*no metadata 'armbench'.*cut short"):
        read_log(cut)


@pytest.mark.parametrize("content, message", [
    (b"", "is not an MCAP file: it is empty"),
    (os.urandom(4096), "is not an MCAP file"),
    (b"<mujoco/>\n", "is not an MCAP file"),
    (b"\x89MCAP0\r\n" + bytes(range(256)) * 8, "not a valid MCAP file|not a readable"),
])
def test_garbage_bytes_raise_log_read_error_naming_the_file(tmp_path, content, message):
    """Garbage bytes raise log read error naming the file."""
    path = tmp_path / "garbage.mcap"
    path.write_bytes(content)
    with pytest.raises(LogReadError, match=message) as info:
        read_log(path)
    assert str(path) in str(info.value)


def test_a_corrupt_chunk_raises_log_read_error_not_a_truncation(tmp_path, full_log):
    """A corrupt chunk raises log read error not a truncation."""
    path, _ = full_log
    raw = bytearray(path.read_bytes())
    pos, _, length = [r for r in records(bytes(raw)) if r[1] == 0x06][3]
    raw[pos + 9 + length // 2] ^= 0xFF
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(raw))
    match = rf"bad\.mcap is corrupt: the chunk record at byte {pos}"
    with pytest.raises(LogReadError, match=match):
        read_log(bad)


def test_a_run_killed_hard_loses_at_most_the_chunk_being_written(tmp_path):
    """SIGKILL in the middle of a run: only the chunk in progress is lost."""
    path = tmp_path / "killed.mcap"
    script = textwrap.dedent(f"""
        import os, signal, mujoco
        from armbench.record import Recorder
        from tests.record.conftest import MODEL_XML, run
        model = mujoco.MjModel.from_xml_string(MODEL_XML)
        rec = Recorder({str(path)!r}, model, model_xml=MODEL_XML, config={{}}, metadata={{}})
        run(rec, model, 2000)
        os.kill(os.getpid(), signal.SIGKILL)
    """)
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    result = subprocess.run([sys.executable, "-c", script], env=env, cwd=REPO, timeout=120)
    assert result.returncode == -9
    with pytest.warns(TruncatedLogWarning, match="recovered"):
        log = read_log(path)
    state = log.topics["/armbench/state"]
    lost_steps = 2000 - len(state["t"])
    # Uncompressed bytes per step, from the messages that survived (9 + 22 bytes of framing each).
    messages = scan_mcap(path).messages
    per_step = sum(len(m.data) + 31 for m in messages) / len(state["t"])
    assert 0 <= lost_steps * per_step <= 256 * 1024 + per_step
