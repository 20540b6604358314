"""Loading the model attached to a log without touching any other file, within resource limits.

A log from a stranger can hold any model. Two ways in, both confined to the log's own bytes:

- **The binary model** (``model.mjb``, what armbench replays): its header is read first; the sizes it
  declares (element counts, the model buffer, the simulation data it will ask for) are checked against
  :class:`~armbench.record.limits.Limits` before MuJoCo allocates anything, and the buffer must fit in
  the bytes the attachment holds. MuJoCo then loads it from memory (its virtual file system), never from
  a path.
- **The XML model** (``model.xml``, used only when no binary model is attached): every attribute that
  names a file (``file``, ``fileright``..., on include, mesh, texture, hfield, skin, model, flexcomp)
  must name another attachment of the same log, plainly (no directory, no ``..``); directory attributes
  (``meshdir``, ``texturedir``, ``assetdir``), DOCTYPEs, entities and XML namespaces are refused. The
  disk is never consulted, so an error says the same for a path that exists and for one that does not.
  Included attachments are checked the same way. MuJoCo then sees a re-serialisation of exactly the tree
  that was checked, and compiles it from memory in a child process whose address space and time are
  limited (``compile_memory_bytes``, ``compile_seconds``: a few kilobytes of XML can ask for gigabytes
  of textures, heightfields or generated meshes); the binary it returns goes through the checks above.
"""

from __future__ import annotations

import os
import re
import struct
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Mapping

import mujoco

from armbench.record.errors import LogLimitError, LogReadError, UnsafeModelError
from armbench.record.limits import Limits, env_name, resolve

ATTACHMENT_BINARY = "model.mjb"
ATTACHMENT_XML = "model.xml"
_MJB_ID = 54321
_MJB_HEADER = struct.Struct("<5i")  # id, sizeof(mjtNum), number of sizes, MuJoCo version, number of arrays
_MJB_ALIGN = 64  # MuJoCo aligns each array of the model buffer to 64 bytes
# Sizes that are not element counts: checked by max_model_bytes / max_data_bytes instead.
_BYTE_SIZES = {"nbuffer", "narena"}
_DATA_NUMBERS = ("nuserdata", "nhistory", "npluginstate", "nsensordata")  # mjtNum arrays of mjData
_DIR_ATTRIBUTES = {"meshdir", "texturedir", "assetdir"}
_XML_REFERENCES = {"include", "model"}  # elements whose file is MJCF (checked recursively)
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*\Z")
_MAX_INCLUDE_DEPTH = 8


def load_model(attachments: Mapping[str, bytes], *, source: str = "the log",
               limits: Limits | None = None) -> mujoco.MjModel:
    """Returns the log's model: the binary attachment if there is one, else the XML one compiled in isolation.

    Args:
        attachments: the log's attachments, name -> bytes.
        source: the log, for messages (its path).
        limits: the resource limits (None: the defaults and ``ARMBENCH_LIMIT_*``).

    Raises:
        UnsafeModelError: when the XML refers to a file that is not an attachment, or uses a construct
            that could reach one.
        LogLimitError: when the model exceeds a limit (the message names it and how to raise it).
        LogReadError: when there is no model, or it does not load.
    """
    limits = resolve(limits)
    if ATTACHMENT_BINARY in attachments:
        return model_from_mjb(attachments[ATTACHMENT_BINARY], f"{source}: the attachment {ATTACHMENT_BINARY!r}",
                              limits)
    if ATTACHMENT_XML in attachments:
        return model_from_xml(attachments, ATTACHMENT_XML, source, limits)
    raise LogReadError(f"{source}: no model attached (neither {ATTACHMENT_BINARY!r} nor {ATTACHMENT_XML!r})")


def mjb_sizes(blob: bytes, what: str) -> dict[str, int]:
    """Returns the sizes (nq, nbody, nbuffer, ...) that an MJB image declares, read from its header only.

    Raises:
        LogReadError: when blob is not an MJB image of this MuJoCo version.
    """
    fields = mujoco.MjModel._size_fields
    if len(blob) < _MJB_HEADER.size:
        raise LogReadError(f"{what} is not a MuJoCo binary model: it has only {len(blob)} bytes")
    ident, real, count, version, _ = _MJB_HEADER.unpack_from(blob)
    if ident != _MJB_ID:
        raise LogReadError(f"{what} is not a MuJoCo binary model (no MJB header)")
    if version != mujoco.mj_version() or real != 8 or count != len(fields):
        raise LogReadError(f"{what} was saved by MuJoCo version code {version} ({count} sizes, {real}-byte "
                           f"numbers) and does not load with mujoco {mujoco.__version__} "
                           f"({mujoco.mj_version()}); replay it with the MuJoCo version in the log's metadata")
    if len(blob) < _MJB_HEADER.size + 8 * count:
        raise LogReadError(f"{what} is cut short inside its header")
    return dict(zip(fields, struct.unpack_from(f"<{count}q", blob, _MJB_HEADER.size), strict=True))


def check_sizes(sizes: Mapping[str, int], available: int | None, what: str, limits: Limits) -> None:
    """Raises LogLimitError when a model's declared sizes exceed the limits.

    Args:
        sizes: name -> value, as mjb_sizes returns.
        available: the most buffer bytes the MJB image can hold (None: not from an image).
        what: the model, for messages.
        limits: the limits.
    """
    for name, value in sizes.items():
        if value < -1:  # -1 means "default" for njmax and nconmax
            raise LogReadError(f"{what} is corrupt: {name} = {value}")
    limits.check("max_model_bytes", sizes["nbuffer"], f"{what} (its buffer, nbuffer)")
    data = sizes["narena"] + 8 * sum(max(sizes.get(n, 0), 0) for n in _DATA_NUMBERS)
    limits.check("max_data_bytes", data, f"{what} (its simulation data: narena + 8 * ({' + '.join(_DATA_NUMBERS)}))")
    for name, value in sizes.items():
        if name not in _BYTE_SIZES and name not in _DATA_NUMBERS:
            limits.check("max_model_elements", value, f"{what} ({name})")
    if available is not None and sizes["nbuffer"] > available:
        raise LogReadError(f"{what} is corrupt: it declares a buffer of {sizes['nbuffer']:,} bytes but holds "
                           f"far fewer")


def model_from_mjb(blob: bytes, what: str, limits: Limits | None = None) -> mujoco.MjModel:
    """Returns the model of an MJB image, after checking its declared sizes against the limits.

    Raises:
        LogLimitError: when a size exceeds a limit.
        LogReadError: when the image is not an MJB of this MuJoCo version, or does not load.
    """
    limits = resolve(limits)
    sizes = mjb_sizes(blob, what)
    arrays = _MJB_HEADER.unpack_from(blob)[4]
    # The image holds every array of the buffer; the buffer adds at most the alignment of each array.
    check_sizes(sizes, len(blob) + _MJB_ALIGN * max(arrays, 0), what, limits)
    key = "armbench-log-model.mjb"  # a name in the in-memory file system only
    try:
        return mujoco.MjModel.from_binary_path(key, {key: bytes(blob)})
    except Exception as exc:  # mujoco raises ValueError and its own errors for a damaged image
        raise LogReadError(f"{what} does not load with mujoco {mujoco.__version__} ({exc})") from exc


def check_xml(attachments: Mapping[str, bytes], name: str, source: str) -> dict[str, bytes]:
    """Returns the files MuJoCo may read to compile the XML attachment called name, checked (see the module).

    Returns:
        name -> bytes of every attachment the model uses, the XML ones re-serialised from the checked tree;
        the model itself under name.

    Raises:
        UnsafeModelError: for a file reference that is not a plain attachment name of the same log, a
            directory attribute, a DOCTYPE, an entity, a namespace, or includes nested too deep or in a cycle.
        LogReadError: when an XML attachment is not UTF-8 or not well-formed XML.
    """
    files: dict[str, bytes] = {}
    _check_xml_file(attachments, name, source, files, chain=())
    return files


def _check_xml_file(attachments: Mapping[str, bytes], name: str, source: str, files: dict[str, bytes],
                    chain: tuple[str, ...]) -> None:
    where = f"{source}: the model {' -> '.join((*chain, name))!r}"
    if name in chain:
        raise UnsafeModelError(f"{where} includes itself")
    if len(chain) >= _MAX_INCLUDE_DEPTH:
        raise UnsafeModelError(f"{where} nests includes deeper than {_MAX_INCLUDE_DEPTH}")
    try:
        text = attachments[name].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise LogReadError(f"{where} is not UTF-8 text ({exc})") from exc
    if re.search(r"<!\s*(DOCTYPE|ENTITY)", text, re.IGNORECASE):
        raise UnsafeModelError(f"{where} has a DOCTYPE or an entity declaration, which MJCF never needs")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise LogReadError(f"{where} is not well-formed XML ({exc})") from exc
    for element in root.iter():
        if not isinstance(element.tag, str) or "{" in element.tag:
            raise UnsafeModelError(f"{where} has a namespaced element {element.tag!r}")
        for attribute, value in element.attrib.items():
            if "{" in attribute:
                raise UnsafeModelError(f"{where} has a namespaced attribute {attribute!r}")
            if attribute in _DIR_ATTRIBUTES and value.strip():
                raise UnsafeModelError(f"{where} sets <{element.tag} {attribute}={value!r}>; a log's model names "
                                       "its files as attachments, without directories")
            if attribute.startswith("file"):
                _check_reference(attachments, element.tag, attribute, value, where)
                if element.tag in _XML_REFERENCES:
                    _check_xml_file(attachments, value, source, files, (*chain, name))
                elif value not in files:
                    files[value] = attachments[value]
    files[name] = ET.tostring(root, encoding="unicode").encode()


def _check_reference(attachments: Mapping[str, bytes], tag: str, attribute: str, value: str, where: str) -> None:
    """Raises UnsafeModelError unless value names an attachment plainly. The disk is never looked at."""
    if not _PLAIN_NAME.match(value) or value not in attachments:
        raise UnsafeModelError(
            f"{where} refers to the file {value!r} (<{tag} {attribute}=...>), which is not an attachment of the "
            "log; a log's model may only use files attached to the same log, by their plain names, and "
            "armbench never opens any other file for it"
        )


def model_from_xml(attachments: Mapping[str, bytes], name: str, source: str,
                   limits: Limits | None = None) -> mujoco.MjModel:
    """Returns the XML attachment called name compiled with no file access, in a child process with limits.

    Raises:
        UnsafeModelError, LogLimitError, LogReadError: see load_model.
    """
    limits = resolve(limits)
    files = check_xml(attachments, name, source)
    what = f"{source}: the attached model {name!r}"
    blob = _compile_isolated(files, name, what, limits)
    return model_from_mjb(blob, f"{what} (compiled)", limits)


# The child: limit its address space first, compile from memory only, check the sizes, print the MJB.
_CHILD = r"""
import resource, struct, sys
memory, max_model = int(sys.argv[1]), int(sys.argv[2])
try:
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
except (ValueError, OSError):
    pass
raw = sys.stdin.buffer.read()
files, pos = {}, 0
while pos < len(raw):
    n, = struct.unpack_from("<I", raw, pos); name = raw[pos + 4:pos + 4 + n].decode(); pos += 4 + n
    n, = struct.unpack_from("<Q", raw, pos); files[name] = raw[pos + 8:pos + 8 + n]; pos += 8 + n
import mujoco, numpy
main = sys.argv[3]
try:
    model = mujoco.MjModel.from_xml_string(files.pop(main).decode(), files)
except MemoryError:
    sys.stderr.write("ARMBENCH-MEMORY\n"); sys.exit(3)
except Exception as exc:
    text = str(exc)
    sys.stderr.write(("ARMBENCH-MEMORY\n" if "alloc" in text.lower() else "") + text); sys.exit(2)
size = mujoco.mj_sizeModel(model)
if size > max_model:
    sys.stderr.write(f"ARMBENCH-MODEL {size}"); sys.exit(4)
buffer = numpy.zeros(size, dtype=numpy.uint8)
mujoco.mj_saveModel(model, None, buffer)
sys.stdout.buffer.write(buffer.tobytes())
"""


def _compile_isolated(files: Mapping[str, bytes], name: str, what: str, limits: Limits) -> bytes:
    payload = b"".join(struct.pack("<I", len(k.encode())) + k.encode() + struct.pack("<Q", len(v)) + v
                       for k, v in files.items())  # fmt: skip
    args = [sys.executable, "-c", _CHILD, str(limits.compile_memory_bytes), str(limits.max_model_bytes), name]
    with tempfile.TemporaryDirectory(prefix="armbench-compile-") as empty:  # relative paths resolve nowhere
        try:
            result = subprocess.run(args, input=payload, capture_output=True, cwd=empty,
                                    timeout=limits.compile_seconds, env={**os.environ, "MUJOCO_GL": "disable"})
        except subprocess.TimeoutExpired as exc:
            raise LogLimitError(
                f"{what} did not compile within compile_seconds = {limits.compile_seconds} s; if you trust this "
                f"log, raise it with Limits(compile_seconds=...) or {env_name('compile_seconds')}") from exc
    error = result.stderr.decode(errors="replace").strip()
    if result.returncode == 0:
        return result.stdout
    if "ARMBENCH-MEMORY" in error or result.returncode < 0:
        raise LogLimitError(
            f"{what} needs more memory to compile than compile_memory_bytes = {limits.compile_memory_bytes:,}; "
            f"if you trust this log, raise it with Limits(compile_memory_bytes=...) or "
            f"{env_name('compile_memory_bytes')}")
    if error.startswith("ARMBENCH-MODEL"):
        limits.check("max_model_bytes", int(error.split()[1]), f"{what} (compiled)")
    last = error.splitlines()[-1] if error else f"exit status {result.returncode}"
    raise LogReadError(f"{what} does not compile ({last[:500]})")

