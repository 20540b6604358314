"""Sequential, truncation-tolerant, bounded reading of an MCAP file's records.

The file is read record by record from the start (a killed run has no summary at its end), and never
loaded whole. Before a byte is read the file must be a regular file (a FIFO or a device would block or
never end) and start with the MCAP magic. Every record is then checked before it is believed:

- its opcode is one armbench logs hold, in a place where the MCAP layout allows it; its length fits in
  the file and in the limits; its body parses strictly (no field past the end, no byte left over);
- chunks decompress to exactly their declared size (never more: a compression bomb stops there), with
  their CRC; their records are schemas, channels and messages only; the message indexes that follow a
  chunk list exactly its messages;
- attachments match their CRC; names of attachments and metadata are unique;
- in a complete file, the summary (statistics, chunk, attachment and metadata indexes, CRC) agrees with
  what was read.

A record the file does not hold completely ends the read (the run was cut short) unless the file ends
with a footer, in which case it is corruption. Anything else that fails is corruption, reported as
LogReadError naming the file, the record and its byte offset.
"""

from __future__ import annotations

import io
import os
import stat
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import zstandard
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Header, Message, Schema

from armbench.record import mcap_records as rec
from armbench.record.errors import LogReadError
from armbench.record.limits import Limits, resolve

MAGIC = b"\x89MCAP0\r\n"
_PREFIX = struct.Struct("<BQ")  # opcode, record length
_FOOTER_LENGTH = 20
_DATA = {Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE, Opcode.CHUNK, Opcode.MESSAGE_INDEX, Opcode.ATTACHMENT,
         Opcode.METADATA, Opcode.DATA_END}  # fmt: skip
_SUMMARY = {Opcode.SCHEMA, Opcode.CHANNEL, Opcode.STATISTICS, Opcode.CHUNK_INDEX, Opcode.ATTACHMENT_INDEX,
            Opcode.METADATA_INDEX, Opcode.SUMMARY_OFFSET, Opcode.FOOTER}  # fmt: skip
_CHUNK_COMPRESSIONS = ("zstd", "")
_PIECE = 1 << 20  # bytes decompressed at a time


@dataclass
class McapContents:
    """The records of an MCAP file that a log reader needs, in file order.

    ``messages`` holds the messages only when scan_mcap was not given ``on_messages``.
    """

    header: Header
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    attachments: dict[str, Attachment] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    chunks: int = 0
    message_count: int = 0
    last_log_time: int | None = None
    complete: bool = False  # a footer and the closing magic were found


def open_regular_file(path: Path) -> BinaryIO:
    """Returns path opened for binary reading, refusing anything but a regular file without blocking.

    Raises:
        LogReadError: for a directory, FIFO, socket or device.
        OSError: when the file cannot be opened (FileNotFoundError, PermissionError).
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)  # O_NONBLOCK: opening a FIFO does not wait for a writer
    except IsADirectoryError as exc:
        raise LogReadError(f"{path} is a directory, not a log file") from exc
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = ("a directory" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode)
                    else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a socket or special file")
            raise LogReadError(f"{path} is {kind}, not a regular file; armbench reads logs from regular files only")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb", buffering=1 << 16)
    except BaseException:
        os.close(fd)
        raise


def scan_mcap(path: Path, limits: Limits | None = None,
              on_messages: Callable[[dict[int, Channel], list[Message]], None] | None = None) -> McapContents:
    """Returns every complete record of the MCAP file at path, in file order, checked.

    Args:
        path: the file.
        limits: the resource limits (None: the defaults and ``ARMBENCH_LIMIT_*``).
        on_messages: called with the channels defined so far and the messages of each chunk (or each
            top-level message) as they are read, in file order; None keeps them all in
            ``McapContents.messages``.

    Raises:
        LogReadError: when the file is not a regular file or not MCAP, or a record is damaged (see the module
            docstring); LogLimitError (a subclass) when it exceeds a limit.
        OSError: when the file cannot be opened.
    """
    path = Path(path)
    with open_regular_file(path) as file:
        return _Scanner(path, file, os.fstat(file.fileno()).st_size, resolve(limits), on_messages).run()


class _Scanner:
    """One pass over one file; see scan_mcap."""

    def __init__(self, path: Path, file: BinaryIO, size: int, limits: Limits, on_messages):
        self.path, self.file, self.size, self.limits = path, file, size, limits
        self.on_messages = on_messages
        self.contents: McapContents | None = None
        self.pos = 0
        self.crc = 0  # of the bytes read so far in the current section
        self.crc_at_record = 0  # self.crc before the current record
        self.in_summary = False
        self.summary_start = 0
        self.decompressed = 0
        self.attachment_bytes = 0
        self.chunk_offsets: dict[int, int] = {}  # offset -> record length
        self.attachment_offsets: set[int] = set()
        self.metadata_offsets: set[int] = set()
        self.pending_index: dict[int, dict[int, int]] | None = None  # the last chunk's messages: offset -> ...
        self.statistics: rec.Statistics | None = None
        self.indexed_chunks: dict[int, int] = {}
        self.indexed_attachments: set[int] = set()
        self.indexed_metadata: set[int] = set()

    def fail(self, what: str) -> LogReadError:
        """Returns the corruption error for what."""
        return LogReadError(f"{self.path} is corrupt: {what}")

    def read(self, n: int) -> bytes:
        data = self.file.read(n)
        self.crc = zlib.crc32(data, self.crc)
        self.pos += len(data)
        return data

    def run(self) -> McapContents:
        magic = self.read(len(MAGIC))
        if magic != MAGIC:
            what = "is empty" if not magic else "does not start with the MCAP magic bytes"
            raise LogReadError(f"{self.path} is not an MCAP file: it {what}")
        while True:
            start, self.crc_at_record = self.pos, self.crc
            prefix = self.read(_PREFIX.size)
            if len(prefix) < _PREFIX.size:
                break  # the file ends between records or inside a record's prefix: cut short
            opcode, length = _PREFIX.unpack(prefix)
            self.check_place(opcode, start)
            if length > self.size - self.pos:
                if self.ends_with_footer():
                    raise self.fail(f"the {_name(opcode)} record at byte {start} claims {length:,} bytes, past the "
                                    f"end of the file, yet the file ends with a footer")
                break  # the record was cut: the run was killed while writing it
            self.limits.check("max_record_bytes", length, f"the {_name(opcode)} record at byte {start} of {self.path}")
            crc_before = self.crc
            body = self.read(length)
            if opcode == Opcode.FOOTER:
                self.footer(body, start, crc_before)
                break
            try:
                self.handle(opcode, body, start)
            except rec.RecordError as exc:
                raise self.fail(f"the {_name(opcode)} record at byte {start} cannot be read ({exc})") from exc
        if self.contents is None:
            raise LogReadError(f"{self.path} is not a readable MCAP file: it ends inside its header")
        if self.pending_index is not None and self.contents.complete:
            raise self.fail("the last chunk has no message index")
        return self.contents

    def ends_with_footer(self) -> bool:
        """Returns True when the file's last bytes are a footer record and the closing magic."""
        tail = _PREFIX.size + _FOOTER_LENGTH + len(MAGIC)
        if self.size < tail:
            return False
        here = self.file.tell()
        self.file.seek(self.size - tail)
        data = self.file.read(tail)
        self.file.seek(here)
        return data.endswith(MAGIC) and _PREFIX.unpack_from(data) == (Opcode.FOOTER, _FOOTER_LENGTH)

    def check_place(self, opcode: int, start: int) -> None:
        """Raises unless an armbench log may hold this opcode here (before its body is read)."""
        if self.contents is None:
            if opcode != Opcode.HEADER:
                raise LogReadError(f"{self.path} is not a valid MCAP file: its first record is {_name(opcode)}, "
                                   "not a header")
            return
        allowed = _SUMMARY if self.in_summary else _DATA
        if opcode not in allowed:
            where = "summary section" if self.in_summary else "data section"
            raise self.fail(f"the record at byte {start} has opcode {opcode:#04x} ({_name(opcode)}), which an "
                            f"armbench log never holds in its {where}")
        if opcode == Opcode.MESSAGE_INDEX and self.pending_index is None:
            raise self.fail(f"the message index at byte {start} does not follow a chunk")
        if opcode != Opcode.MESSAGE_INDEX and self.pending_index is not None:
            self.finish_index(start)

    def handle(self, opcode: int, body: bytes, start: int) -> None:
        c = rec.Cursor(body)
        contents = self.contents
        if contents is None:
            self.contents = McapContents(header=rec.read_header(c))
        elif opcode == Opcode.CHUNK:
            self.chunk(rec.read_chunk(c), start, len(body))
        elif opcode == Opcode.MESSAGE_INDEX:
            self.message_index(*rec.read_message_index(c), start)
        elif opcode == Opcode.MESSAGE:
            message = rec.read_message(c)
            self.add_inner(Opcode.MESSAGE, message, start)
            self.deliver([message])
        elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
            record = rec.read_schema(c) if opcode == Opcode.SCHEMA else rec.read_channel(c)
            self.add_inner(opcode, record, start, repeated=self.in_summary)
        elif opcode == Opcode.ATTACHMENT:
            self.attachment(body, c, start)
        elif opcode == Opcode.METADATA:
            name, values = rec.read_metadata(c)
            if name in contents.metadata:
                raise self.fail(f"the metadata record {name!r} appears twice (the second at byte {start})")
            contents.metadata[name] = values
            self.metadata_offsets.add(start)
        elif opcode == Opcode.DATA_END:
            crc, computed = c.u32(), self.crc_at_record  # the CRC covers the bytes before this record
            if crc not in (0, computed):
                raise self.fail(f"data section CRC mismatch: stored {crc:#010x}, computed {computed:#010x}")
            self.in_summary, self.summary_start, self.crc = True, self.pos, 0
        else:
            self.summary_record(opcode, c)
        c.end()

    def chunk(self, chunk: rec.Chunk, start: int, length: int) -> None:
        contents = self.contents
        if chunk.compression not in _CHUNK_COMPRESSIONS:
            raise rec.RecordError(f"compression {chunk.compression!r}; armbench logs use zstd")
        self.limits.check("max_record_bytes", chunk.uncompressed_size,
                          f"the chunk at byte {start} of {self.path} (decompressed)")
        self.decompressed += chunk.uncompressed_size
        self.limits.check("max_decompressed_bytes", self.decompressed,
                          f"{self.path} (its chunks decompressed, up to the one at byte {start})")
        data = _decompress(chunk)
        if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
            raise rec.RecordError(f"chunk CRC mismatch: stored {chunk.uncompressed_crc:#010x}, computed "
                                  f"{zlib.crc32(data):#010x}")
        messages: list[Message] = []
        index: dict[int, tuple[int, int]] = {}
        inner = rec.Cursor(data)
        while not inner.done():
            at = inner.pos
            opcode, n = inner.u8(), inner.u64()
            if opcode not in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
                raise rec.RecordError(f"its record at offset {at} has opcode {opcode:#04x} ({_name(opcode)}), which "
                                      "a chunk never holds")
            body = rec.Cursor(inner.take(n))
            if opcode == Opcode.MESSAGE:
                message = rec.read_message(body)
                messages.append(message)
                index[at] = (message.channel_id, message.log_time)
                self.add_inner(opcode, message, start)
            else:
                self.add_inner(opcode, rec.read_schema(body) if opcode == Opcode.SCHEMA else rec.read_channel(body),
                               start)
            body.end()
        if messages:
            times = [m.log_time for m in messages]
            if (min(times), max(times)) != (chunk.start_time, chunk.end_time):
                raise rec.RecordError(f"its messages span log times {min(times)}..{max(times)} ns, not the "
                                      f"{chunk.start_time}..{chunk.end_time} ns it declares")
        contents.chunks += 1
        self.chunk_offsets[start] = length
        self.pending_index = index
        self.deliver(messages)

    def message_index(self, channel_id: int, entries: list[tuple[int, int]], start: int) -> None:
        for log_time, offset in entries:
            if self.pending_index.pop(offset, None) != (channel_id, log_time):
                raise rec.RecordError(f"it lists a channel {channel_id} message at offset {offset} of the chunk "
                                      "before it, which the chunk does not hold")

    def finish_index(self, start: int) -> None:
        if self.pending_index:
            raise self.fail(f"{len(self.pending_index)} messages of the chunk before byte {start} are missing "
                            "from its message indexes")
        self.pending_index = None

    def add_inner(self, opcode: int, record, start: int, repeated: bool = False) -> None:
        contents = self.contents
        if opcode == Opcode.MESSAGE:
            if record.channel_id not in contents.channels:
                raise rec.RecordError(f"a message refers to channel {record.channel_id}, which is not defined "
                                      "before it")
            contents.message_count += 1
            self.limits.check("max_messages", contents.message_count, f"{self.path} (up to byte {start})")
            if contents.last_log_time is None or record.log_time > contents.last_log_time:
                contents.last_log_time = record.log_time
            return
        table = contents.schemas if opcode == Opcode.SCHEMA else contents.channels
        known = table.get(record.id)
        if known is not None and known != record:
            raise rec.RecordError(f"it redefines {_name(opcode)} {record.id} differently")
        if repeated and known is None:
            raise rec.RecordError(f"the summary holds {_name(opcode)} {record.id}, which the data section does not")
        if opcode == Opcode.CHANNEL and record.schema_id != 0 and record.schema_id not in contents.schemas:
            raise rec.RecordError(f"channel {record.id} refers to schema {record.schema_id}, which is not defined")
        table[record.id] = record

    def deliver(self, messages: list[Message]) -> None:
        if self.on_messages is None:
            self.contents.messages.extend(messages)
        elif messages:
            self.on_messages(self.contents.channels, messages)

    def attachment(self, body: bytes, c: rec.Cursor, start: int) -> None:
        attachment, crc = rec.read_attachment(c)
        computed = zlib.crc32(memoryview(body)[:-4])
        if crc not in (0, computed):
            raise rec.RecordError(f"attachment CRC mismatch: stored {crc:#010x}, computed {computed:#010x}")
        if attachment.name in self.contents.attachments:
            raise self.fail(f"the attachment {attachment.name!r} appears twice (the second at byte {start})")
        self.attachment_bytes += len(attachment.data)
        self.limits.check("max_attachment_bytes", self.attachment_bytes, f"the attachments of {self.path}")
        self.contents.attachments[attachment.name] = attachment
        self.attachment_offsets.add(start)

    def summary_record(self, opcode: int, c: rec.Cursor) -> None:
        if opcode == Opcode.STATISTICS:
            if self.statistics is not None:
                raise rec.RecordError("a second statistics record")
            self.statistics = rec.read_statistics(c)
        elif opcode == Opcode.CHUNK_INDEX:
            index = rec.read_chunk_index(c)
            self.indexed_chunks[index.chunk_start_offset] = index.chunk_length
        elif opcode == Opcode.ATTACHMENT_INDEX:
            self.indexed_attachments.add(rec.read_offset_index(c, named=True))
        elif opcode == Opcode.METADATA_INDEX:
            self.indexed_metadata.add(rec.read_offset_index(c, named=False))
        elif opcode == Opcode.SUMMARY_OFFSET:
            rec.read_summary_offset(c)

    def footer(self, body: bytes, start: int, crc_before: int) -> None:
        c = rec.Cursor(body)
        try:
            summary_start, _, crc = c.u64(), c.u64(), c.u32()  # the second: summary offset start
            c.end()
        except rec.RecordError as exc:
            raise self.fail(f"the footer at byte {start} cannot be read ({exc})") from exc
        if self.contents is None:
            raise LogReadError(f"{self.path} is not a valid MCAP file: its first record is a footer")
        closing = self.read(len(MAGIC) + 1)
        if closing[:len(MAGIC)] != MAGIC:
            return  # cut inside the closing magic: every record was read, but the file is incomplete
        if len(closing) > len(MAGIC):
            raise self.fail(f"bytes follow the closing magic at byte {start + _PREFIX.size + len(body) + len(MAGIC)}")
        if not self.in_summary:
            raise self.fail(f"the footer at byte {start} does not follow a data end record")
        computed = zlib.crc32(bytes(body[:16]), crc_before)  # from the summary start to summary_offset_start
        if crc not in (0, computed):
            raise self.fail(f"summary CRC mismatch: stored {crc:#010x}, computed {computed:#010x}")
        if summary_start not in (0, self.summary_start) or (summary_start == 0 and self.summary_start != start):
            raise self.fail(f"the footer says the summary starts at byte {summary_start}, not {self.summary_start}")
        self.check_summary()
        self.contents.complete = True

    def check_summary(self) -> None:
        """Raises unless the summary's counts and indexes match the records read."""
        contents, stats = self.contents, self.statistics
        if stats is not None:
            found = rec.Statistics(contents.message_count, len(contents.schemas), len(contents.channels),
                                   len(contents.attachments), len(contents.metadata), contents.chunks)
            if found != stats:
                raise self.fail(f"its statistics record says {stats}, but the file holds {found}")
        for what, indexed, read in (("chunk", set(self.indexed_chunks), set(self.chunk_offsets)),
                                    ("attachment", self.indexed_attachments, self.attachment_offsets),
                                    ("metadata", self.indexed_metadata, self.metadata_offsets)):
            if indexed and indexed != read:
                raise self.fail(f"its {what} index lists records at bytes {sorted(indexed ^ read)[:5]} that the "
                                f"file does not hold there (or misses them)")
        bad = [o for o, n in self.indexed_chunks.items() if self.chunk_offsets.get(o) not in (None, n - _PREFIX.size)]
        if bad:
            raise self.fail(f"its chunk index gives wrong lengths for the chunks at bytes {bad[:5]}")


def _decompress(chunk: rec.Chunk) -> bytes:
    """Returns the chunk's records decompressed, never more than its declared size."""
    if chunk.compression == "":
        data = bytes(chunk.records)
    else:
        # In pieces, so memory follows what the data really holds, and never past one byte more than declared
        # (which reveals a chunk larger than it says).
        out = bytearray()
        try:
            reader = zstandard.ZstdDecompressor().stream_reader(io.BytesIO(chunk.records), read_across_frames=True)
            while len(out) <= chunk.uncompressed_size:
                piece = reader.read(min(_PIECE, chunk.uncompressed_size + 1 - len(out)))
                if not piece:
                    break
                out += piece
        except (zstandard.ZstdError, ValueError) as exc:
            raise rec.RecordError(f"its zstd data cannot be decompressed ({exc})") from exc
        data = bytes(out)
    if len(data) != chunk.uncompressed_size:
        more = "more than" if len(data) > chunk.uncompressed_size else f"{len(data)} bytes, not"
        raise rec.RecordError(f"it decompresses to {more} the {chunk.uncompressed_size} bytes it declares")
    return data


def _name(opcode: int) -> str:
    try:
        return Opcode(opcode).name.lower().replace("_", " ")
    except ValueError:
        return f"unknown opcode {opcode:#04x}"
