"""Sequential, truncation-tolerant reading of an MCAP file's records.

The mcap library's readers either need the summary at the end of the file (which a killed run
never wrote) or fail with their own exceptions on the cut record. This module walks the records
from the start using their length prefixes, stops cleanly at the first record that the file does
not hold completely, and checks each complete record (chunk and attachment CRCs) so that corruption
is an error rather than a truncation.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Chunk, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk

from armbench.record.errors import LogReadError

MAGIC = b"\x89MCAP0\r\n"
_PREFIX = struct.Struct("<BQ")  # opcode, record length


@dataclass
class McapContents:
    """The records of an MCAP file that a log reader needs, in file order."""

    header: Header
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    attachments: dict[str, Attachment] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    chunks: int = 0
    complete: bool = False  # a footer and the closing magic were found


class _StrictStream(ReadDataStream):
    """A ReadDataStream for which a short read is an error (a record lying about its fields)."""

    def read(self, length: int) -> bytes:
        data = super().read(length)
        if len(data) != length:
            raise ValueError(f"a field needs {length} bytes but the record has {len(data)} left")
        return data


def _stream(body: memoryview) -> ReadDataStream:
    return _StrictStream(BytesIO(body))


def _check_attachment_crc(body: memoryview) -> None:
    (crc,) = struct.unpack_from("<I", body, len(body) - 4)
    actual = zlib.crc32(body[:-4])
    if crc != 0 and crc != actual:
        raise ValueError(f"attachment CRC mismatch: stored {crc:#010x}, computed {actual:#010x}")


def _add_inner(contents: McapContents, record) -> None:
    if isinstance(record, Message):
        contents.messages.append(record)
    elif isinstance(record, Schema):
        contents.schemas[record.id] = record
    elif isinstance(record, Channel):
        contents.channels[record.id] = record


def _handle(contents: McapContents, opcode: int, body: memoryview) -> None:
    if opcode == Opcode.CHUNK:
        chunk = Chunk.read(_stream(body))
        for record in breakup_chunk(chunk, validate_crc=True):
            _add_inner(contents, record)
        contents.chunks += 1
    elif opcode == Opcode.MESSAGE:
        contents.messages.append(Message.read(_stream(body), len(body)))
    elif opcode == Opcode.SCHEMA:
        _add_inner(contents, Schema.read(_stream(body)))
    elif opcode == Opcode.CHANNEL:
        _add_inner(contents, Channel.read(_stream(body)))
    elif opcode == Opcode.ATTACHMENT:
        _check_attachment_crc(body)
        attachment = Attachment.read(_stream(body))
        contents.attachments[attachment.name] = attachment
    elif opcode == Opcode.METADATA:
        metadata = Metadata.read(_stream(body))
        contents.metadata[metadata.name] = metadata.metadata
    # Indexes, statistics and summary offsets are not needed for a sequential read.


def _opcode_name(opcode: int) -> str:
    try:
        return Opcode(opcode).name.lower()
    except ValueError:
        return f"unknown (opcode {opcode:#04x})"


def scan_mcap(path: Path) -> McapContents:
    """Returns every complete record of the MCAP file at path, in file order.

    Raises:
        LogReadError: when the file is not MCAP (no magic, no header) or a complete record is
            corrupt (CRC mismatch, undecodable chunk, malformed fields).
    """
    raw = path.read_bytes()
    if not raw.startswith(MAGIC):
        what = "is empty" if not raw else "does not start with the MCAP magic bytes"
        raise LogReadError(f"{path} is not an MCAP file: it {what}")
    view = memoryview(raw)
    pos = len(MAGIC)
    contents: McapContents | None = None
    while pos + _PREFIX.size <= len(raw):
        opcode, length = _PREFIX.unpack_from(raw, pos)
        start, end = pos + _PREFIX.size, pos + _PREFIX.size + length
        if end > len(raw):
            break  # the record was cut: the file ends here
        body = view[start:end]
        if contents is None:
            if opcode != Opcode.HEADER:
                raise LogReadError(f"{path} is not a valid MCAP file: its first record is "
                                   f"{_opcode_name(opcode)}, not a header")
            contents = McapContents(header=_read_header(path, body))
        else:
            try:
                _handle(contents, opcode, body)
            except Exception as exc:  # any decoding failure of a complete record is corruption
                raise LogReadError(f"{path} is corrupt: the {_opcode_name(opcode)} record at "
                                   f"byte {pos} cannot be read ({type(exc).__name__}: {exc})"
                                   ) from exc
        pos = end
        if opcode == Opcode.FOOTER:
            contents.complete = raw[pos:pos + len(MAGIC)] == MAGIC
            break
    if contents is None:
        raise LogReadError(f"{path} is not a readable MCAP file: it ends inside its header")
    return contents


def _read_header(path: Path, body: memoryview) -> Header:
    try:
        return Header.read(_stream(body))
    except Exception as exc:
        raise LogReadError(f"{path} is corrupt: its MCAP header cannot be read "
                           f"({type(exc).__name__}: {exc})") from exc
