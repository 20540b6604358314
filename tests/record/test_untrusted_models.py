"""A log's model comes from the log alone: no file reference leaves it, no size is allocated unchecked."""

from __future__ import annotations

import struct

import mujoco
import numpy as np
import pytest

from armbench.record import LogLimitError, LogReadError, UnsafeModelError, read_log
from armbench.record.limits import Limits
from armbench.record.model import load_model, model_from_mjb

from .conftest import MODEL_XML
from .hostile import patch_mjb_size, write_log

INCLUDED = '<mujoco><worldbody><body name="from_{}"><geom size="0.1"/></body></worldbody></mujoco>'
# A tetrahedron as binary STL: 80-byte header, count, then per face a normal and three vertices.
_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
_FACES = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
STL = b"\0" * 80 + struct.pack("<I", 4) + b"".join(
    struct.pack("<12fH", 0, 0, 0, *_V[a], *_V[b], *_V[c], 0) for a, b, c in _FACES)


def _references(target: str) -> dict[str, str]:
    """Returns, per kind of file reference, an MJCF that refers to target."""
    return {
        "include": f'<mujoco><include file="{target}"/></mujoco>',
        "mesh": f'<mujoco><asset><mesh name="m" file="{target}"/></asset></mujoco>',
        "texture": f'<mujoco><asset><texture name="t" type="2d" file="{target}"/></asset></mujoco>',
        "cube face": f'<mujoco><asset><texture name="t" type="cube" fileright="{target}"/></asset></mujoco>',
        "hfield": f'<mujoco><asset><hfield name="h" file="{target}" size="1 1 1 1"/></asset></mujoco>',
        "skin": f'<mujoco><deformable><skin file="{target}"/></deformable></mujoco>',
        "model": f'<mujoco><asset><model name="m" file="{target}"/></asset></mujoco>',
    }


@pytest.fixture
def disk_files(tmp_path, monkeypatch):
    """A valid MJCF and a secret file on disk, in the working directory, and a name that exists nowhere."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "disk.xml").write_text(INCLUDED.format("disk"))
    (tmp_path / "secret.txt").write_text("secret")
    return tmp_path


@pytest.mark.parametrize("kind", list(_references("x")))
@pytest.mark.parametrize("target", ["/etc/passwd", "{tmp}/disk.xml", "disk.xml", "../disk.xml", "./secret.txt",
                                    "{tmp}/absent.xml", "absent.xml", "sub/../disk.xml"])
def test_a_file_reference_outside_the_log_is_refused_without_looking_at_the_disk(disk_files, kind, target):
    """Includes and asset files by absolute or relative path are refused, whether the file exists or not.

    The refusal reads the same in both cases: only the reference's own text differs.
    """
    target = target.format(tmp=disk_files)
    xml = _references(target)[kind]
    with pytest.raises(UnsafeModelError, match="not an attachment of the log") as info:
        load_model({"model.xml": xml.encode()}, source="evil.mcap")
    message = str(info.value)
    assert repr(target) in message
    neutral = _references("nowhere-at-all.bin")[kind]
    with pytest.raises(UnsafeModelError) as other:
        load_model({"model.xml": neutral.encode()}, source="evil.mcap")
    assert message.replace(repr(target), "REF") == str(other.value).replace("'nowhere-at-all.bin'", "REF")


def test_replay_of_a_log_whose_xml_includes_a_disk_file_refuses_it(disk_files, capsys):
    """`armbench replay` (the plain summary) of such a log: one line naming the reference, exit status 2."""
    from armbench.cli import main

    evil = MODEL_XML.replace("<worldbody>", f'<include file="{disk_files}/disk.xml"/><worldbody>', 1)
    path = write_log(disk_files / "evil.mcap", model_xml=evil)
    assert main(["replay", str(path)]) == 2
    err = capsys.readouterr().err
    assert "not an attachment of the log" in err and "disk.xml" in err and "Traceback" not in err


def test_files_attached_to_the_log_are_used_and_disk_files_of_the_same_names_are_not(disk_files):
    """An include and a mesh that are attachments load from the log, though files of those names lie on disk."""
    (disk_files / "part.xml").write_text(INCLUDED.format("disk"))
    (disk_files / "tetra.stl").write_bytes(b"not an stl")
    xml = ('<mujoco><asset><mesh name="tetra" file="tetra.stl"/></asset><include file="part.xml"/>'
           '<worldbody><geom type="mesh" mesh="tetra"/></worldbody></mujoco>')
    model = load_model({"model.xml": xml.encode(), "part.xml": INCLUDED.format("log").encode(), "tetra.stl": STL})
    assert model.body("from_log").id > 0 and model.nmesh == 1 and model.nmeshvert == 4
    with pytest.raises(KeyError):
        model.body("from_disk")


def test_an_attached_include_is_checked_like_the_model(disk_files):
    """An attached file that itself includes a disk file is refused; so are include cycles."""
    inner = f'<mujoco><include file="{disk_files}/disk.xml"/></mujoco>'
    outer = '<mujoco><include file="inner.xml"/></mujoco>'
    with pytest.raises(UnsafeModelError, match=r"'model.xml -> inner.xml' refers to the file .*disk\.xml"):
        load_model({"model.xml": outer.encode(), "inner.xml": inner.encode()})
    loop = '<mujoco><include file="model.xml"/></mujoco>'
    with pytest.raises(UnsafeModelError, match="includes itself"):
        load_model({"model.xml": loop.encode()})


@pytest.mark.parametrize("xml, match", [
    ('<mujoco><compiler meshdir="/etc"/></mujoco>', "without directories"),
    ('<mujoco><compiler assetdir=".."/></mujoco>', "without directories"),
    ('<mujoco><compiler texturedir="/"/></mujoco>', "without directories"),
    ('<!DOCTYPE m [<!ENTITY e SYSTEM "/etc/passwd">]><mujoco model="&e;"/>', "DOCTYPE or an entity"),
    ('<mujoco xmlns:x="urn:x"><include x:file="/etc/passwd"/></mujoco>', "namespaced"),
    ('<mujoco><include file="C:\\secret.xml"/></mujoco>', "not an attachment"),
    ('<mujoco><include file="file:///etc/passwd"/></mujoco>', "not an attachment"),
])  # fmt: skip
def test_constructs_that_could_reach_the_disk_are_refused(xml, match):
    """Directory attributes, entities, namespaces and URLs never get to MuJoCo."""
    with pytest.raises(UnsafeModelError, match=match):
        load_model({"model.xml": xml.encode()})


@pytest.mark.parametrize("xml", [
    '<mujoco><size nuserdata="2000000000"/></mujoco>',
    '<mujoco><size memory="64G"/></mujoco>',
    '<mujoco><asset><texture name="t" builtin="checker" width="60000" height="60000"/></asset></mujoco>',
])  # fmt: skip
def test_an_xml_that_asks_for_gigabytes_is_refused_by_the_compile_limit(xml):
    """A few bytes of XML asking for gigabytes stop at the compiling process's memory limit, named in the error."""
    with pytest.raises(LogLimitError, match="compile_memory_bytes.*ARMBENCH_LIMIT_COMPILE_MEMORY_BYTES"):
        load_model({"model.xml": xml.encode()}, limits=Limits(compile_memory_bytes=1 << 30))


def test_xml_that_is_not_mjcf_is_a_log_read_error():
    """Malformed XML, non-UTF-8 bytes and MJCF that does not compile are LogReadError with the reason."""
    for blob, match in [(b"<mujoco><worldbody>", "not well-formed"), (b"\xff\xfe<mujoco/>", "not UTF-8"),
                        (b'<mujoco><worldbody><geom type="nonsense"/></worldbody></mujoco>', "does not compile")]:
        with pytest.raises(LogReadError, match=match):
            load_model({"model.xml": blob})


@pytest.fixture(scope="module")
def mjb() -> bytes:
    """The test arm's exact binary image."""
    model = mujoco.MjModel.from_xml_string(MODEL_XML)
    buffer = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


@pytest.mark.parametrize("name, value, limit", [
    ("nuserdata", 10**9, "max_data_bytes"),
    ("narena", 10**11, "max_data_bytes"),
    ("nbody", 10**8, "max_model_elements"),
    ("nuser_body", 10**8, "max_model_elements"),
    ("ntexdata", 10**9, "max_model_elements"),
    ("nbuffer", 10**12, "max_model_bytes"),
])  # fmt: skip
def test_a_binary_model_declaring_huge_sizes_is_refused_before_loading(mjb, name, value, limit):
    """Sizes are read from the MJB header and checked before MuJoCo allocates; the error names size and limit.

    MuJoCo allocated first: 1.6 GB for nuser_body = 1e8 in a 3 kB image.
    """
    with pytest.raises(LogLimitError, match=rf"{name}.*{limit} = .*ARMBENCH_LIMIT_{limit.upper()}"):
        model_from_mjb(patch_mjb_size(mjb, name, value), "the attachment")


def test_a_binary_model_whose_buffer_exceeds_its_bytes_is_corrupt(mjb):
    """A buffer size the image cannot hold, a negative count or a foreign header is a LogReadError."""
    with pytest.raises(LogReadError, match="declares a buffer"):
        model_from_mjb(patch_mjb_size(mjb, "nbuffer", 10**7), "x")
    with pytest.raises(LogReadError, match="corrupt: nq = -5"):
        model_from_mjb(patch_mjb_size(mjb, "nq", -5), "x")
    with pytest.raises(LogReadError, match="not a MuJoCo binary model"):
        model_from_mjb(b"\0" * 100, "x")
    with pytest.raises(LogReadError, match="does not load with mujoco"):
        model_from_mjb(mjb[:16] + struct.pack("<i", 1000) + mjb[20:], "x")


def test_a_limit_is_raised_by_keyword_or_environment(mjb, monkeypatch):
    """The same image loads once its limit is raised, per call or by ARMBENCH_LIMIT_*."""
    big = patch_mjb_size(mjb, "nuserdata", 10**6)
    with pytest.raises(LogLimitError):
        model_from_mjb(big, "x", Limits(max_data_bytes=10**6))
    assert model_from_mjb(big, "x", Limits(max_data_bytes=10**8)).nuserdata == 10**6
    monkeypatch.setenv("ARMBENCH_LIMIT_MAX_DATA_BYTES", "1000")
    with pytest.raises(LogLimitError, match="max_data_bytes = 1,000"):
        model_from_mjb(big, "x")
    monkeypatch.setenv("ARMBENCH_LIMIT_MAX_DATA_BYTES", "-3")
    with pytest.raises(ValueError, match="ARMBENCH_LIMIT_MAX_DATA_BYTES must be a positive integer"):
        model_from_mjb(big, "x")


def test_a_log_with_a_huge_binary_model_fails_in_replay_with_the_limit(tmp_path, mjb, capsys):
    """The 507 kB log with nuserdata = 1e9 (7.9 GB, 28 s for a summary): now one line and exit status 2."""
    from armbench.cli import main

    path = write_log(tmp_path / "huge.mcap", attachments={
        "model.mjb": ("application/x-mujoco-mjb", patch_mjb_size(mjb, "nuserdata", 10**9))})
    assert read_log(path).attachments["model.mjb"]
    assert main(["replay", str(path)]) == 2
    assert "max_data_bytes" in capsys.readouterr().err
