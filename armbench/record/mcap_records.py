"""Strict parsers of the MCAP records (spec: mcap.dev/spec), one body at a time.

Each parser reads a record's body field by field and fails when a field runs past the body or when bytes
are left over: a record whose opcode was damaged is then an error, not another record read by accident.
The mcap library's readers skip unknown records and accept trailing bytes; these parsers do neither.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from mcap.records import Attachment, Channel, Header, Message, Schema

_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")


class RecordError(ValueError):
    """A record's body does not hold the fields its opcode says."""


class Cursor:
    """Reads little-endian MCAP fields from one record body; every read is bounds-checked."""

    def __init__(self, body: memoryview | bytes):
        """Starts at the first byte of body."""
        self.body = memoryview(body)
        self.pos = 0

    def take(self, n: int) -> memoryview:
        """Returns the next n bytes."""
        if n > len(self.body) - self.pos:
            raise RecordError(f"a field needs {n} bytes but the record has {len(self.body) - self.pos} left")
        start, self.pos = self.pos, self.pos + n
        return self.body[start:self.pos]

    def u8(self) -> int:
        """Returns the next byte."""
        return self.take(1)[0]

    def u16(self) -> int:
        """Returns the next uint16."""
        return _U16.unpack(self.take(2))[0]

    def u32(self) -> int:
        """Returns the next uint32."""
        return _U32.unpack(self.take(4))[0]

    def u64(self) -> int:
        """Returns the next uint64."""
        return _U64.unpack(self.take(8))[0]

    def string(self) -> str:
        """Returns the next length-prefixed UTF-8 string."""
        raw = self.take(self.u32())
        try:
            return str(raw, "utf-8")
        except UnicodeDecodeError as exc:
            raise RecordError(f"a string field is not UTF-8 ({exc})") from exc

    def prefixed_bytes(self, width: int) -> bytes:
        """Returns the next byte array prefixed by its length (width 4 or 8 bytes)."""
        return bytes(self.take(self.u32() if width == 4 else self.u64()))

    def string_map(self) -> dict[str, str]:
        """Returns the next map<string, string> (uint32 byte length, then key-value pairs)."""
        inner = Cursor(self.take(self.u32()))
        out: dict[str, str] = {}
        while not inner.done():
            key = inner.string()
            if key in out:
                raise RecordError(f"the key {key!r} appears twice in a map")
            out[key] = inner.string()
        return out

    def pairs(self, key_width: int) -> list[tuple[int, int]]:
        """Returns the next array/map of (uint16 or uint64, uint64) pairs, prefixed by its uint32 byte length."""
        inner = Cursor(self.take(self.u32()))
        read_key = inner.u16 if key_width == 2 else inner.u64
        out = []
        while not inner.done():
            out.append((read_key(), inner.u64()))
        return out

    def done(self) -> bool:
        """Returns True when every byte of the body was read."""
        return self.pos == len(self.body)

    def end(self) -> None:
        """Raises RecordError when bytes of the body were not read."""
        if not self.done():
            raise RecordError(f"{len(self.body) - self.pos} bytes are left after the record's last field")


@dataclass
class Chunk:
    """A chunk record; ``records`` is still compressed."""

    start_time: int
    end_time: int
    uncompressed_size: int
    uncompressed_crc: int
    compression: str
    records: memoryview


def read_header(c: Cursor) -> Header:
    """Returns a Header record."""
    return Header(profile=c.string(), library=c.string())


def read_schema(c: Cursor) -> Schema:
    """Returns a Schema record."""
    return Schema(id=c.u16(), name=c.string(), encoding=c.string(), data=c.prefixed_bytes(4))


def read_channel(c: Cursor) -> Channel:
    """Returns a Channel record."""
    return Channel(id=c.u16(), schema_id=c.u16(), topic=c.string(), message_encoding=c.string(),
                   metadata=c.string_map())  # fmt: skip


def read_message(c: Cursor) -> Message:
    """Returns a Message record (its data is the rest of the body)."""
    channel_id, sequence, log_time, publish_time = c.u16(), c.u32(), c.u64(), c.u64()
    data = bytes(c.take(len(c.body) - c.pos))
    return Message(channel_id=channel_id, sequence=sequence, log_time=log_time, publish_time=publish_time,
                   data=data)  # fmt: skip


def read_chunk(c: Cursor) -> Chunk:
    """Returns a Chunk record without decompressing it."""
    start, end, size, crc = c.u64(), c.u64(), c.u64(), c.u32()
    compression = c.string()
    return Chunk(start, end, size, crc, compression, c.take(c.u64()))


def read_attachment(c: Cursor) -> tuple[Attachment, int]:
    """Returns an Attachment record and its stored CRC."""
    log_time, create_time, name, media_type = c.u64(), c.u64(), c.string(), c.string()
    data = c.prefixed_bytes(8)
    return Attachment(log_time=log_time, create_time=create_time, name=name, media_type=media_type,
                      data=data), c.u32()  # fmt: skip


def read_metadata(c: Cursor) -> tuple[str, dict[str, str]]:
    """Returns a Metadata record as (name, map)."""
    return c.string(), c.string_map()


def read_message_index(c: Cursor) -> tuple[int, list[tuple[int, int]]]:
    """Returns a MessageIndex record as (channel id, [(log time, offset in the chunk)])."""
    return c.u16(), c.pairs(8)


@dataclass
class ChunkIndex:
    """The fields of a ChunkIndex record that armbench checks."""

    chunk_start_offset: int
    chunk_length: int
    compressed_size: int
    uncompressed_size: int


def read_chunk_index(c: Cursor) -> ChunkIndex:
    """Returns a ChunkIndex record."""
    c.u64(), c.u64()  # message start and end time
    offset, length = c.u64(), c.u64()
    c.pairs(2), c.u64(), c.string()  # message index offsets, their length, compression
    return ChunkIndex(offset, length, c.u64(), c.u64())


def read_offset_index(c: Cursor, named: bool) -> int:
    """Returns the record offset that an AttachmentIndex (named=True, full fields) or MetadataIndex points to."""
    offset = c.u64()
    c.u64()  # length
    if named:
        c.u64(), c.u64(), c.u64(), c.string(), c.string()  # log time, create time, data size, name, media type
    else:
        c.string()  # name
    return offset


@dataclass
class Statistics:
    """The counts of a Statistics record."""

    message_count: int
    schema_count: int
    channel_count: int
    attachment_count: int
    metadata_count: int
    chunk_count: int


def read_statistics(c: Cursor) -> Statistics:
    """Returns a Statistics record's counts."""
    stats = Statistics(c.u64(), c.u16(), c.u32(), c.u32(), c.u32(), c.u32())
    c.u64(), c.u64(), c.pairs(2)  # message start and end time, per-channel counts
    return stats


def read_summary_offset(c: Cursor) -> tuple[int, int, int]:
    """Returns a SummaryOffset record as (group opcode, group start, group length)."""
    return c.u8(), c.u64(), c.u64()
