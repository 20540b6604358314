"""The results file of a suite or sweep: one CSV row per episode, safe to resume, impossible to mix.

Guarantees:

- **Tied to the code that made it.** Every row carries the armbench and MuJoCo versions, a hash of armbench's
  own source and model files (``code_hash``), the hash of the compiled plant and the resolved gains. A row is
  reused on a re-run only when its ``result_key`` (configuration + versions + code hash) is the one the
  episode would get now; a file holding rows of another version or code is moved aside (to
  ``<name>.<UTC time>.stale.csv``, said on stderr), never mixed with new rows.
- **Whole rows.** Each row is written with one ``write`` of the complete line on a file opened for appending,
  then flushed to disk; a row torn by a kill (a last line without its newline) is cut off on the next open, so
  that episode simply runs again.
- **One writer.** An exclusive lock (``<name>.csv.lock``, ``flock``) keeps a second ``armbench bench`` off the
  same file; it is refused with a message at once.
- **Only its own files.** A file whose header is not armbench's is never rewritten or moved: opening it is an
  error naming it. Names are plain file names, never paths.
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import io
import json
import math
import os
import re
import sys
import time
from collections.abc import Iterable, Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import mujoco

import armbench
from armbench.benchmarks.metrics import METRICS
from armbench.envs.plant import model_to_bytes

ID_COLUMNS = ["robot", "controller", "label", "task", "scenario", "seed"]
PROVENANCE_COLUMNS = ["armbench_version", "mujoco_version", "code_hash", "plant_hash", "gains"]
OUTCOME_COLUMNS = ["diverged", "reason", "steps", "error"]
COLUMNS = ID_COLUMNS + list(METRICS) + ["joint_units"] + OUTCOME_COLUMNS + PROVENANCE_COLUMNS + ["result_key"]

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}")
_PACKAGE = Path(armbench.__file__).resolve().parent


class ResultsFileError(ValueError):
    """A results file that cannot be used: not armbench's, locked by another run, or an invalid name."""


def check_name(name: str) -> str:
    """Returns ``name`` if it is a plain file name for results (letters, digits, ``_ . -``, no path).

    Raises:
        ResultsFileError: for a name with a path separator, ``..``, a leading dot or other characters.
    """
    if not isinstance(name, str) or not _NAME.fullmatch(name) or ".." in name:
        raise ResultsFileError(
            f"results name {name!r} must be a plain file name of letters, digits, '_', '.', '-' (at most 100, "
            "not starting with '.', no path)"
        )
    return name


@lru_cache(maxsize=1)
def code_hash() -> str:
    """Returns a short hash of armbench's own source, models and suites: what determines a row's numbers."""
    digest = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*")):
        if path.suffix in (".py", ".xml", ".toml") and "__pycache__" not in path.parts:
            digest.update(str(path.relative_to(_PACKAGE)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def provenance() -> dict[str, str]:
    """Returns the version columns every row of this process carries."""
    return {"armbench_version": armbench.__version__, "mujoco_version": mujoco.__version__, "code_hash": code_hash()}


def result_key(config: Mapping[str, Any]) -> str:
    """Returns the key of an episode's result: its configuration and the versions and code that run it."""
    canonical = json.dumps({"config": dict(config), **provenance()}, sort_keys=True)
    return hashlib.sha256(canonical.encode()).hexdigest()[:16]


def model_hash(model: mujoco.MjModel) -> str:
    """Returns a short hash of a compiled model's binary image."""
    return hashlib.sha256(model_to_bytes(model)).hexdigest()[:16]


def cell_text(value: Any) -> str:
    """Returns a value as CSV text: lists as JSON, non-finite floats as ``nan``/``inf``, None as empty."""
    if value is None:
        return ""
    if isinstance(value, (list, tuple)):
        return json.dumps([float(f"{v:.6g}") if isinstance(v, float) and math.isfinite(v) else v for v in value])
    if isinstance(value, float):
        return repr(value)
    return str(value)


class ResultsFile:
    """An open, locked results CSV; use as a context manager.

    Args:
        path: the CSV (its folder is created).
        columns: the header rows must have.

    Raises:
        ResultsFileError: when another run holds the lock, or the file exists with a header that is not
            armbench's (it is left untouched).
    """

    def __init__(self, path: Path, columns: list[str] = COLUMNS) -> None:
        """Locks the file, checks or moves aside what is there, repairs a torn last row."""
        self.path, self.columns = Path(path), list(columns)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.path.with_name(self.path.name + ".lock"), "a")  # closed by close()
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise ResultsFileError(
                f"another armbench run is writing {self.path}; wait for it to finish or use another --output"
            ) from None
        try:
            self.rows = self._existing_rows()
            if not self.path.exists() or self.path.stat().st_size == 0:
                self._write_line(self.columns)
        except BaseException:
            self.close()
            raise

    def __enter__(self) -> ResultsFile:
        """Returns the open file."""
        return self

    def __exit__(self, *exc_info: object) -> None:
        """Releases the lock."""
        self.close()

    def close(self) -> None:
        """Releases the lock (the rows are on disk already)."""
        if not self._lock.closed:
            fcntl.flock(self._lock, fcntl.LOCK_UN)
            self._lock.close()

    def _existing_rows(self) -> list[dict[str, str]]:
        """Returns the usable rows of the file as it is, after repairing or moving it aside if needed."""
        if not self.path.exists() or self.path.stat().st_size == 0:
            return []
        if not self.path.is_file():
            raise ResultsFileError(f"{self.path} exists and is not a regular file")
        raw = self.path.read_bytes()
        if not raw.endswith(b"\n") and b"\n" in raw:  # a row torn by a kill: cut it off, its episode runs again
            raw = raw[: raw.rfind(b"\n") + 1]
            torn = True
        else:
            torn = False
        text = raw.decode(errors="replace")
        header = next(csv.reader(io.StringIO(text)), [])
        if header != self.columns:
            if "config_id" in header or "result_key" in header:  # an earlier armbench's file
                self._move_aside("it was written by another version of armbench (other columns)")
                return []
            raise ResultsFileError(
                f"{self.path} was not written by armbench (its header is {header[:6]}...); it is left as it is: "
                "choose another --output or move it"
            )
        if torn:
            with self.path.open("r+b") as handle:
                handle.truncate(len(raw))
        rows = [row for row in csv.DictReader(io.StringIO(text)) if None not in row and len(row) == len(self.columns)]
        current = provenance()
        stale = [row for row in rows if any(row.get(key) != value for key, value in current.items())]
        if stale:
            old = {key: stale[0].get(key) for key in current}
            self._move_aside(f"its rows come from {old}, this run is {current}")
            return []
        return [row for row in rows if not row.get("error")]

    def _move_aside(self, why: str) -> None:
        """Renames the file to ``<stem>.<UTC time>.stale.csv`` and says so on stderr."""
        stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
        target = self.path.with_name(f"{self.path.stem}.{stamp}.stale{self.path.suffix}")
        os.replace(self.path, target)
        print(f"armbench: {self.path} moved to {target}: {why}", file=sys.stderr)

    def done_keys(self) -> set[str]:
        """Returns the result keys of the rows already in the file."""
        return {row["result_key"] for row in self.rows}

    def append(self, row: Mapping[str, Any]) -> None:
        """Writes one row (missing columns empty) as one whole line, and flushes it to disk."""
        self._write_line([cell_text(row.get(column)) for column in self.columns])
        self.rows.append({column: cell_text(row.get(column)) for column in self.columns})

    def _write_line(self, cells: Iterable[str]) -> None:
        """Appends one CSV line with a single write, then fsyncs."""
        buffer = io.StringIO()
        csv.writer(buffer, lineterminator="\n").writerow(cells)
        descriptor = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(descriptor, buffer.getvalue().encode())
            os.fsync(descriptor)
        finally:
            os.close(descriptor)


def read_rows(path: Path) -> list[dict[str, str]]:
    """Returns the complete rows of a results CSV (empty if it does not exist), without locking it."""
    if not Path(path).exists():
        return []
    text = Path(path).read_text(errors="replace")
    text = text[: text.rfind("\n") + 1]
    return [row for row in csv.DictReader(io.StringIO(text)) if None not in row]
