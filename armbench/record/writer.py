"""McapWriter: the mcap library's chunked file layout, without its per-message Python cost.

The mcap library's ``Writer.add_message`` builds a record object and writes it field by field through a
``BytesIO`` (about 7 µs per message on the development machine, and a control step logs four). This
writer produces the same bytes as ``mcap.writer.Writer`` with its default options (every index,
statistics, summary offsets, chunk and summary CRCs, no data-section CRC unless ``enable_data_crcs``
asks for it, as the library's option of that name), as a test checks byte for byte, but appends a
message to the open chunk with one ``struct.pack`` and its message index entry with another; a channel's
entries are already the body of its message index record when the chunk is written. Messages, chunks,
message indexes and attachments are packed here (the library copies an attachment's data three times);
the other records are written by the mcap library's record classes.

Differences from ``mcap.writer.Writer``: the header is written by the constructor; zstd chunks are
compressed at level 1 by one reused compressor (the library calls ``zstandard.compress`` at level 3;
level 1 is twice as fast on these JSON chunks and compresses them better); every message has
``publish_time == log_time`` and sequence 0; :meth:`McapWriter.add_messages` keeps a group of messages
in one chunk; and the stream is flushed after each chunk, attachment and metadata record, so what is
written is on its way to disk at once (the position is counted, so the stream need not be seekable).
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Iterable
from typing import BinaryIO

import numpy as np
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    AttachmentIndex,
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import MCAP0_MAGIC

COMPRESSIONS = ("zstd", "")  # MCAP's names; "" = uncompressed
ZSTD_LEVEL = 1
# Message record: opcode, record length, channel id, sequence, log time, publish time (then the data).
_MESSAGE = struct.Struct("<BQHIQQ")
_MESSAGE_OPCODE = int(Opcode.MESSAGE)
_MESSAGE_FIELDS = 2 + 4 + 8 + 8
# Message index record: opcode, record length, channel id, byte length of the (log time, offset) pairs.
_MESSAGE_INDEX = struct.Struct("<BQHI")
_INDEX_ENTRY = struct.Struct("<QQ")
# Chunk record up to its data: opcode, record length, start and end time, uncompressed size and CRC,
# then the compression name (length-prefixed) and the data length.
_CHUNK = struct.Struct("<BQQQQI")


_CRC_POLYNOMIAL = 0xEDB88320  # CRC-32 (zlib's, MCAP's), reflected


def _multiply_mod_p(a: int, b: int) -> int:
    """Returns a(x) b(x) modulo the CRC-32 polynomial (zlib's multmodp; reflected bit order)."""
    m, product = 1 << 31, 0
    while a:
        if a & m:
            product ^= b
            a ^= m
        m >>= 1
        b = (b >> 1) ^ _CRC_POLYNOMIAL if b & 1 else b >> 1
    return product


_X_POW_2N = [1 << 30]  # x^(2^n) modulo the polynomial, n = 0..31
for _ in range(31):
    _X_POW_2N.append(_multiply_mod_p(_X_POW_2N[-1], _X_POW_2N[-1]))


def crc32_combine(crc1: int, crc2: int, length2: int) -> int:
    """Returns the CRC-32 of A + B from crc1 = crc32(A), crc2 = crc32(B) and len(B) (zlib's crc32_combine).

    Python's zlib lacks it; it spares a second pass over a large attachment for the data-section CRC
    (tens of µs, against about 2 ms per 5 MB for ``zlib.crc32`` on the development machine).
    """
    p, k = 1 << 31, 3  # x^0; 2^3 = 8 bits per byte
    while length2:
        if length2 & 1:
            p = _multiply_mod_p(_X_POW_2N[k & 31], p)
        length2 >>= 1
        k += 1
    return _multiply_mod_p(p, crc1) ^ crc2


def _string(text: str) -> bytes:
    """Returns an MCAP string: its UTF-8 length (uint32) and bytes."""
    data = text.encode()
    return struct.pack("<I", len(data)) + data


class McapWriter:
    """Writes an MCAP file: header at once, messages in chunks, summary and footer at ``finish``.

    Args:
        stream: a binary stream positioned at the start of the file.
        chunk_size: a chunk is written as soon as its uncompressed records exceed this many bytes.
        compression: ``"zstd"`` or ``""`` (none).
        library: the writing library, stored in the header.
        profile: the MCAP profile, stored in the header.
        enable_data_crcs: store the CRC-32 of the data section in the data end record (as the mcap
            library's option of that name; it costs one ``zlib.crc32`` pass over the compressed chunks).

    Raises:
        ValueError: for an unknown compression or a non-positive chunk_size.
    """

    def __init__(self, stream: BinaryIO, *, chunk_size: int, compression: str = "zstd", library: str,
                 profile: str = "", enable_data_crcs: bool = False):  # fmt: skip
        """Checks the options and writes the magic and the header."""
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
        if chunk_size <= 0:
            raise ValueError(f"chunk_size must be > 0 bytes, got {chunk_size!r}")
        self._stream = stream
        self._chunk_size = chunk_size
        self._compression = compression
        self._compressor = zstandard.ZstdCompressor(level=ZSTD_LEVEL) if compression else None
        self._position = 0
        # CRC-32 of the data section so far (magic to data end), or None when not kept
        self._data_crc: int | None = 0 if enable_data_crcs else None
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._attachment_indexes: list[AttachmentIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._message_counts: dict[int, int] = {}  # channel id -> messages, in order of first message
        self._start_time = self._end_time = None
        self._open_chunk()
        self._write(MCAP0_MAGIC)
        self._write_records(Header(profile, library))

    def _open_chunk(self) -> None:
        self._chunk = bytearray()
        # channel id -> its message index entries (log time, offset in the chunk) as written, in the
        # order of each channel's first message (mcap's order)
        self._index: dict[int, bytearray] = {}

    def _write(self, data: bytes, crc: int | None = None) -> None:
        """Writes data (whose CRC-32 is crc, if known) and counts it into the data-section CRC."""
        self._stream.write(data)
        self._position += len(data)
        if self._data_crc is not None:
            if crc is None:
                self._data_crc = zlib.crc32(data, self._data_crc)
            else:
                self._data_crc = crc32_combine(self._data_crc, crc, len(data))

    def _write_records(self, *records) -> int:
        """Writes records (mcap.records objects) to the stream; returns their length in bytes."""
        builder = RecordBuilder()
        for record in records:
            record.write(builder)
        data = builder.end()
        self._write(data)
        return len(data)

    def add_attachment(self, create_time: int, log_time: int, name: str, media_type: str, data: bytes) -> None:
        """Writes an attachment (outside any chunk) and flushes the stream."""
        # Packed here rather than by mcap.records.Attachment, which copies the data three times.
        offset = self._position
        fields = (struct.pack("<QQ", log_time, create_time) + _string(name) + _string(media_type)
                  + struct.pack("<Q", len(data)))  # fmt: skip
        length = 9 + len(fields) + len(data) + 4
        self._write(struct.pack("<BQ", Opcode.ATTACHMENT, length - 9) + fields)
        data_crc = zlib.crc32(data)  # the data's only pass: both CRCs that cover it are combined from this one
        self._write(data, data_crc)
        self._write(struct.pack("<I", crc32_combine(zlib.crc32(fields), data_crc, len(data))))
        self._attachment_indexes.append(AttachmentIndex(
            offset=offset, length=length, log_time=log_time, create_time=create_time, data_size=len(data), name=name,
            media_type=media_type,
        ))  # fmt: skip
        self._stream.flush()

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Writes a metadata record (outside any chunk) and flushes the stream."""
        offset = self._position
        length = self._write_records(Metadata(name=name, metadata=data))
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=length, name=name))
        self._stream.flush()

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Adds a schema record to the open chunk; returns its id (1, 2, ...)."""
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._add_to_chunk(schema)
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int) -> int:
        """Adds a channel record to the open chunk; returns its id (1, 2, ...)."""
        channel = Channel(id=len(self._channels) + 1, topic=topic, message_encoding=message_encoding,
                          schema_id=schema_id, metadata={})  # fmt: skip
        self._channels.append(channel)
        self._add_to_chunk(channel)
        return channel.id

    def _add_to_chunk(self, record) -> None:
        builder = RecordBuilder()
        record.write(builder)
        self._chunk += builder.end()
        if len(self._chunk) > self._chunk_size and self._index:  # a chunk without messages waits, as mcap's
            self._write_chunk()

    def add_message(self, channel_id: int, log_time: int, data: bytes) -> None:
        """Appends a message (log time = publish time, ns) to the open chunk; writes the chunk when full."""
        self.add_messages(log_time, ((channel_id, data),))

    def add_messages(self, log_time: int, messages: Iterable[tuple[int, bytes]]) -> None:
        """Appends messages (channel id, data) of one log time (ns) to the open chunk, then writes it if full.

        The messages of one call stay in one chunk.
        """
        chunk, index, pack = self._chunk, self._index, _MESSAGE.pack
        for channel_id, data in messages:
            entries = index.get(channel_id)
            if entries is None:
                entries = index[channel_id] = bytearray()
            entries += _INDEX_ENTRY.pack(log_time, len(chunk))
            chunk += pack(_MESSAGE_OPCODE, _MESSAGE_FIELDS + len(data), channel_id, 0, log_time, log_time)
            chunk += data
        if len(chunk) > self._chunk_size:
            self._write_chunk()

    def _write_chunk(self) -> None:
        """Writes the open chunk and its message indexes, flushes the stream, and opens a new chunk."""
        records = self._chunk  # compressed, checksummed and written as it is: no copy
        times = [np.frombuffer(entries, dtype="<u8")[::2] for entries in self._index.values()]
        start, end = min(int(t.min()) for t in times), max(int(t.max()) for t in times)
        data = self._compressor.compress(records) if self._compressor else records
        compression = _string(self._compression)
        offset = self._position
        length = _CHUNK.size + len(compression) + 8 + len(data)
        self._write(_CHUNK.pack(Opcode.CHUNK, length - 9, start, end, len(records), zlib.crc32(records))
                    + compression + struct.pack("<Q", len(data)))  # fmt: skip
        self._write(data)
        indexes_start = self._position
        offsets = {}
        for channel_id, entries in self._index.items():
            offsets[channel_id] = self._position
            self._write(_MESSAGE_INDEX.pack(Opcode.MESSAGE_INDEX, 2 + 4 + len(entries), channel_id, len(entries))
                        + entries)  # fmt: skip
            count = len(entries) // _INDEX_ENTRY.size
            self._message_counts[channel_id] = self._message_counts.get(channel_id, 0) + count
        self._chunk_indexes.append(ChunkIndex(
            chunk_length=length, chunk_start_offset=offset, compression=self._compression, compressed_size=len(data),
            message_end_time=end, message_index_length=self._position - indexes_start, message_index_offsets=offsets,
            message_start_time=start, uncompressed_size=len(records),
        ))  # fmt: skip
        self._start_time = start if self._start_time is None else min(start, self._start_time)
        self._end_time = end if self._end_time is None else max(end, self._end_time)
        self._stream.flush()
        self._open_chunk()

    def finish(self) -> None:
        """Writes the open chunk, the data end, the summary section and the footer; flushes the stream.

        The stream is not closed.
        """
        if self._index:
            self._write_chunk()
        self._write_records(DataEnd(self._data_crc or 0))  # 0: not kept (the mcap library's default)
        self._data_crc = None  # the summary is not part of the data section
        summary_start = self._position
        groups = [
            (Opcode.SCHEMA, self._schemas),
            (Opcode.CHANNEL, self._channels),
            (Opcode.STATISTICS, [self._statistics()]),
            (Opcode.CHUNK_INDEX, self._chunk_indexes),
            (Opcode.ATTACHMENT_INDEX, self._attachment_indexes),
            (Opcode.METADATA_INDEX, self._metadata_indexes),
        ]
        summary = RecordBuilder()
        offsets = []
        for opcode, records in groups:
            group_start = summary.count
            for record in records:
                record.write(summary)
            offsets.append(SummaryOffset(opcode, summary_start + group_start, summary.count - group_start))
        offsets_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        data = summary.end()
        footer_fields = struct.pack("<BQQQ", Opcode.FOOTER, 8 + 8 + 4, summary_start if data else 0, offsets_start)
        self._write(data)
        self._write_records(Footer(summary_start if data else 0, offsets_start,
                                   zlib.crc32(footer_fields, zlib.crc32(data))))  # fmt: skip
        self._write(MCAP0_MAGIC)
        self._stream.flush()

    def _statistics(self) -> Statistics:
        return Statistics(
            attachment_count=len(self._attachment_indexes), channel_count=len(self._channels),
            channel_message_counts=self._message_counts, chunk_count=len(self._chunk_indexes),
            message_count=sum(self._message_counts.values()), message_end_time=self._end_time or 0,
            message_start_time=self._start_time or 0, metadata_count=len(self._metadata_indexes),
            schema_count=len(self._schemas),
        )  # fmt: skip
