"""Builders of hostile and damaged logs for the tests (byte-level MCAP surgery, no armbench code)."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import mujoco
import zstandard

from armbench.record import Recorder

from .conftest import CONFIG, METADATA, MODEL_XML, run

OPCODES = {0x01: "header", 0x02: "footer", 0x03: "schema", 0x04: "channel", 0x05: "message", 0x06: "chunk",
           0x07: "message index", 0x08: "chunk index", 0x09: "attachment", 0x0A: "attachment index",
           0x0B: "statistics", 0x0C: "metadata", 0x0D: "metadata index", 0x0E: "summary offset",
           0x0F: "data end"}  # fmt: skip


def records(raw: bytes):
    """Yields (offset, opcode, body length) of the top-level records of an MCAP file."""
    pos = 8
    while pos + 9 <= len(raw):
        opcode, length = struct.unpack_from("<BQ", raw, pos)
        yield pos, opcode, length
        pos += 9 + length


def record(opcode: int, body: bytes) -> bytes:
    """Returns one MCAP record: opcode, uint64 length, body."""
    return struct.pack("<BQ", opcode, len(body)) + body


def string(text: str) -> bytes:
    """Returns an MCAP string field."""
    data = text.encode()
    return struct.pack("<I", len(data)) + data


def chunk(records_data: bytes, *, declared_size: int | None = None, compress: bool = True) -> bytes:
    """Returns a chunk record holding records_data, zstd-compressed, declaring declared_size (default: true)."""
    data = zstandard.ZstdCompressor().compress(records_data) if compress else records_data
    size = len(records_data) if declared_size is None else declared_size
    body = struct.pack("<QQQI", 0, 0, size, 0) + string("zstd" if compress else "")
    return record(0x06, body + struct.pack("<Q", len(data)) + data)


def prefix_before_chunks(raw: bytes) -> bytes:
    """Returns the bytes of a log before its first chunk: magic, header, metadata, attachments."""
    first = next(pos for pos, opcode, _ in records(raw) if opcode == 0x06)
    return raw[:first]


def write_log(path: Path, *, model_xml: str = MODEL_XML, config=None, metadata=None, attachments=None,
              steps: int = 20, chunk_size: int = 256 * 1024) -> Path:
    """Records a short run of the test arm whose log carries the given model XML, config and attachments."""
    model = mujoco.MjModel.from_xml_string(MODEL_XML)
    with Recorder(path, model, model_xml=model_xml, config=CONFIG if config is None else config,
                  metadata=METADATA if metadata is None else metadata, attachments=attachments or {},
                  chunk_size=chunk_size) as recorder:  # fmt: skip
        run(recorder, model, steps)
    return path


def patch_mjb_size(blob: bytes, name: str, value: int) -> bytes:
    """Returns an MJB image whose header declares value for the size called name (nbody, nuserdata, ...)."""
    index = mujoco.MjModel._size_fields.index(name)
    out = bytearray(blob)
    struct.pack_into("<q", out, 20 + 8 * index, value)
    return bytes(out)


def attachment_record(name: str, data: bytes) -> bytes:
    """Returns an attachment record with a correct CRC."""
    body = struct.pack("<QQ", 0, 0) + string(name) + string("application/octet-stream")
    body += struct.pack("<Q", len(data)) + data
    return record(0x09, body + struct.pack("<I", zlib.crc32(body)))
