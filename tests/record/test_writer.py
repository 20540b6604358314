"""Tests of armbench.record.writer.McapWriter against the mcap library's Writer and readers."""

import io
import random
import shutil
import zlib

import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer

from armbench.record.errors import LogReadError
from armbench.record.scan import scan_mcap
from armbench.record.writer import McapWriter, crc32_combine


def _script(writer, add_message, add_messages):
    """Makes the same calls on either writer: records of every kind, messages across many small chunks.

    Returns the messages written, as (channel id, log time, data) in order.
    """
    written = []
    writer.add_metadata("run", {"robot": "record_test", "seed": "7"})
    writer.add_attachment(5, 0, "model.xml", "application/xml", b"<mujoco/>" * 300)
    schema = writer.register_schema("armbench.JointState", "jsonschema", b'{"type":"object"}')
    state = writer.register_channel("/armbench/state", "json", schema)
    tf = writer.register_channel("/tf", "json", schema)
    rng = random.Random(0)
    late = None
    for k in range(3000):
        t = 1_000_000 * k + 17
        group = [(state, b'{"t":%d,"q":[%s]}' % (k, b",".join([b"0.125"] * rng.randint(0, 40))))]
        if k % 17 == 0:
            group.append((tf, b'{"transforms":[]}'))
        if k == 900:  # a schema and a channel registered mid-stream land in the open chunk
            late = writer.register_channel("/late", "json", writer.register_schema("late", "jsonschema", b"{}"))
        if late is not None and k % 3 == 0:
            group.append((late, b""))  # an empty message
        if k % 2:
            for channel, data in group:
                add_message(channel, t, data)
        else:
            add_messages(t, group)
        written += [(channel, t, data) for channel, data in group]
    writer.add_attachment(6, 7, "late.bin", "application/octet-stream", bytes(range(256)))
    writer.add_metadata("outcome", {"status": "completed"})
    writer.finish()
    return written


def _mcap_library_file(chunk_size: int, compression: CompressionType, enable_data_crcs: bool = False) -> bytes:
    stream = io.BytesIO()
    writer = Writer(stream, chunk_size=chunk_size, compression=compression, enable_data_crcs=enable_data_crcs)
    writer.start(library="test")

    def add_messages(log_time, group):
        for channel, data in group:
            writer.add_message(channel, log_time, data, log_time)

    _script(writer, lambda channel, t, data: writer.add_message(channel, t, data, t), add_messages)
    return stream.getvalue()


@pytest.mark.parametrize("enable_data_crcs", [False, True])
def test_uncompressed_files_are_byte_identical_to_the_mcap_library_writer(enable_data_crcs):
    """Every record, index, statistic, offset and CRC matches mcap's Writer byte for byte.

    With many chunks of 4 KiB, messages on three channels (one registered mid-stream), attachments and
    metadata before and after. A group of messages closes the chunk only after its last message, so the
    groups are written one message at a time here, where the two writers close chunks alike. With the
    data-section CRC too (the recorder's setting), which the library computes over every byte it writes.
    """
    stream = io.BytesIO()
    ours = McapWriter(stream, chunk_size=4096, compression="", library="test", enable_data_crcs=enable_data_crcs)

    def one_by_one(log_time, group):
        for channel, data in group:
            ours.add_message(channel, log_time, data)

    _script(ours, ours.add_message, one_by_one)
    expected = _mcap_library_file(4096, CompressionType.NONE, enable_data_crcs)
    assert len(stream.getvalue()) == len(expected)
    assert stream.getvalue() == expected


def test_zstd_files_read_back_with_the_mcap_library_reader(tmp_path):
    """Compressed chunks, indexes and summary read back with mcap's indexed reader and our scanner."""
    path = tmp_path / "zstd.mcap"
    with open(path, "wb") as f:
        writer = McapWriter(f, chunk_size=4096, library="test")
        written = _script(writer, writer.add_message, writer.add_messages)
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        read = [(c.id, m.log_time, m.data) for _, c, m in reader.iter_messages(log_time_order=False)]
        attachments = {a.name: a.data for a in reader.iter_attachments()}
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert read == written
    assert summary.statistics.message_count == len(written)
    assert summary.statistics.chunk_count == len(summary.chunk_indexes) > 10
    assert all(c.compression == "zstd" and c.compressed_size < c.uncompressed_size for c in summary.chunk_indexes)
    assert attachments["late.bin"] == bytes(range(256))
    assert metadata == {"run": {"robot": "record_test", "seed": "7"}, "outcome": {"status": "completed"}}
    contents = scan_mcap(path)  # checks every chunk and attachment CRC
    assert contents.complete and [(m.channel_id, m.log_time, m.data) for m in contents.messages] == written


def test_a_group_of_messages_stays_in_one_chunk(tmp_path):
    """add_messages closes the chunk after the group: a step's messages are never split by a chunk."""
    path = tmp_path / "groups.mcap"
    with open(path, "wb") as f:
        writer = McapWriter(f, chunk_size=1000, library="test")
        channel = writer.register_channel("/a", "json", 0)
        for k in range(200):
            writer.add_messages(k, [(channel, b"x" * 90)] * 3)
        writer.finish()
    with open(path, "rb") as f:
        chunks = [r for r in StreamReader(f, emit_chunks=True).records if isinstance(r, Chunk)]
    counts = [sum(isinstance(r, Message) for r in breakup_chunk(chunk)) for chunk in chunks]
    assert len(counts) > 10 and sum(counts) == 600 and all(count % 3 == 0 for count in counts)


def test_each_chunk_is_on_disk_as_soon_as_it_is_written(tmp_path):
    """A copy of the file taken mid-run (as a hard kill leaves it) holds every chunk written so far."""
    path, copy = tmp_path / "live.mcap", tmp_path / "copy.mcap"
    with open(path, "wb") as f:
        writer = McapWriter(f, chunk_size=2048, library="test")
        channel = writer.register_channel("/a", "json", 0)
        for k in range(100):
            writer.add_message(channel, k, b'{"k":%d}' % k + b" " * 100)
        shutil.copyfile(path, copy)  # the writer still holds the open chunk
        writer.finish()
    contents = scan_mcap(copy)
    assert not contents.complete and contents.chunks >= 4
    assert [m.log_time for m in contents.messages] == list(range(len(contents.messages)))
    assert 100 - len(contents.messages) <= 2048 // 131 + 1  # at most the open chunk is missing


@pytest.mark.parametrize("kwargs, message", [
    ({"compression": "lz4"}, r"compression must be one of \('zstd', ''\), got 'lz4'"),
    ({"chunk_size": 0}, "chunk_size must be > 0 bytes, got 0"),
])
def test_invalid_options_are_rejected_with_the_valid_choices(kwargs, message):
    """Invalid options are rejected with the valid choices."""
    with pytest.raises(ValueError, match=message):
        McapWriter(io.BytesIO(), **{"chunk_size": 1024, "library": "test", **kwargs})


@pytest.mark.parametrize(("first", "second"), [(0, 0), (0, 9), (9, 0), (1, 1), (37, 1000), (5, 70_000)])
def test_crc32_combine_gives_zlib_s_crc_of_the_concatenation(first, second):
    """crc32_combine(crc32(A), crc32(B), len(B)) == crc32(A + B), for empty and long parts alike."""
    rng = random.Random(first * 100_003 + second)
    a, b = rng.randbytes(first), rng.randbytes(second)
    assert crc32_combine(zlib.crc32(a), zlib.crc32(b), len(b)) == zlib.crc32(a + b)


def test_a_changed_byte_no_record_crc_covers_fails_the_data_section_crc(tmp_path):
    """With enable_data_crcs, damage that every record still parses through is caught: here, the header's library."""
    path = tmp_path / "crc.mcap"
    with open(path, "wb") as f:
        writer = McapWriter(f, chunk_size=4096, library="test", enable_data_crcs=True)
        _script(writer, writer.add_message, writer.add_messages)
    scan_mcap(path)  # intact: reads
    raw = bytearray(path.read_bytes())
    library = 8 + 9 + 4 + 4  # magic, header opcode and length, empty profile, the library's length
    assert raw[library:library + 4] == b"test"
    raw[library + 3] = ord("x")
    (tmp_path / "bad.mcap").write_bytes(bytes(raw))
    with pytest.raises(LogReadError, match="data section CRC mismatch"):
        scan_mcap(tmp_path / "bad.mcap")
