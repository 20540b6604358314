"""read_log: an armbench MCAP file -> RunLog (arrays per topic, metadata, attachments).

Reading is safe for files from strangers: JSON and strings only, no pickle, no code; the file is streamed
(see :mod:`armbench.record.scan` for what is checked) and every message is decoded as its chunk is read, so
memory follows the arrays returned, within :class:`~armbench.record.limits.Limits`.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from armbench.record import schemas
from armbench.record.errors import LogReadError, TruncatedLogWarning
from armbench.record.limits import Limits
from armbench.record.recorder import (
    ATTACHMENT_CONFIG,
    ATTACHMENT_MODEL,
    METADATA_OUTCOME,
    METADATA_RUN,
    STATUSES,
)
from armbench.record.scan import McapContents, scan_mcap

_REQUIRED_ATTACHMENTS = (ATTACHMENT_MODEL, ATTACHMENT_CONFIG)


@dataclass
class RunLog:
    """One run read back from its log.

    Attributes:
        path: the file read.
        topics: for each topic that has messages, field -> array stacked over the topic's
            messages in file order: scalars (N,), vectors (N, k); +-inf as written, NaN where
            the log holds null. ``/tf`` is flattened to
            ``t`` (s, from the log time in ns) and, per body, ``<body>.translation`` (N, 3) in m
            and ``<body>.rotation`` (N, 4) in Foxglove order (x, y, z, w). ``/scene`` is not here
            (see ``scene``).
        metadata: metadata record name -> its string map (``armbench``, ``armbench.outcome``).
        attachments: attachment name -> bytes (``model.xml``, ``config.json``).
        truncated: True when the file had no footer (the run was killed) and only its complete
            chunks were read.
        scene: the ``/scene`` message (``foxglove.SceneUpdate`` as a dict), or None.
    """

    path: Path
    topics: dict[str, dict[str, np.ndarray]]
    metadata: dict[str, dict[str, str]]
    attachments: dict[str, bytes]
    truncated: bool
    scene: dict[str, Any] | None = None

    @property
    def config(self) -> dict[str, Any]:
        """Returns the run configuration (``config.json``); a NaN in it reads back as None."""
        return json.loads(self.attachments[ATTACHMENT_CONFIG])

    @property
    def model_xml(self) -> str:
        """Returns the compiled model XML the run used."""
        return self.attachments[ATTACHMENT_MODEL].decode()

    @property
    def run_metadata(self) -> dict[str, str]:
        """Returns the ``armbench`` metadata as written (non-string values JSON-encoded)."""
        return self.metadata[METADATA_RUN]

    @property
    def outcome(self) -> dict[str, Any] | None:
        """Returns {status, error (str or None), steps (int), summary (dict)}, or None.

        None when the run was killed before close() wrote the ``armbench.outcome`` record.
        """
        raw = self.metadata.get(METADATA_OUTCOME)
        if raw is None:
            return None
        summary = {k.removeprefix("summary."): json.loads(v)
                   for k, v in raw.items() if k.startswith("summary.")}
        return {"status": raw["status"], "error": raw.get("error"), "steps": int(raw["steps"]),
                "summary": summary}


def read_log(path: str | Path, limits: Limits | None = None) -> RunLog:
    """Returns the run logged in the MCAP file at path.

    A file without footer (a killed run) is read up to its last complete chunk, with a
    :class:`TruncatedLogWarning` that says how many messages were recovered.

    Args:
        path: the log.
        limits: the resource limits (None: the defaults, overridden by ``ARMBENCH_LIMIT_*`` variables).

    Raises:
        LogReadError: when the file is not a regular file, is not MCAP, is corrupt, or lacks or garbles the
            ``armbench`` metadata, ``model.xml`` or ``config.json`` (the message names the file and what is
            wrong); LogLimitError (a subclass) when it exceeds a limit.
        OSError: when the file cannot be opened (FileNotFoundError, ...).
    """
    path = Path(path)
    topics = _Topics(path)
    contents = scan_mcap(path, limits, on_messages=topics.add)
    _check_required(path, contents)
    if not contents.complete:
        last = contents.last_log_time
        until = "no step" if last is None else f"up to t = {last / 1e9:.6g} s"
        warnings.warn(
            f"{path} does not end with an MCAP footer (the run was cut short); recovered "
            f"{contents.message_count} messages ({until}) from {contents.chunks} complete "
            "chunks; whatever came after the last complete chunk is lost",
            TruncatedLogWarning,
            stacklevel=2,
        )
    return RunLog(
        path=path,
        topics=topics.arrays(),
        metadata=contents.metadata,
        attachments={name: a.data for name, a in contents.attachments.items()},
        truncated=not contents.complete,
        scene=topics.scene,
    )


def _check_required(path: Path, contents: McapContents) -> None:
    """Raises LogReadError unless the records every reader of the log relies on are there and well formed."""
    missing = [f"metadata {METADATA_RUN!r}"] if METADATA_RUN not in contents.metadata else []
    missing += [f"attachment {a!r}" for a in _REQUIRED_ATTACHMENTS
                if a not in contents.attachments]
    if missing:
        cut = " (the file is cut short before them)" if not contents.complete else ""
        raise LogReadError(f"{path} is not a readable armbench log: it has no "
                           f"{', '.join(missing)}{cut}")
    try:
        contents.attachments[ATTACHMENT_MODEL].data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise LogReadError(f"{path}: the attachment {ATTACHMENT_MODEL!r} is not UTF-8 text ({exc})") from exc
    config = _json(path, contents.attachments[ATTACHMENT_CONFIG].data, f"the attachment {ATTACHMENT_CONFIG!r}")
    if not isinstance(config, dict):
        raise LogReadError(f"{path}: the attachment {ATTACHMENT_CONFIG!r} is not a JSON object")
    outcome = contents.metadata.get(METADATA_OUTCOME)
    if outcome is not None:
        _check_outcome(path, outcome)


def _check_outcome(path: Path, outcome: dict[str, str]) -> None:
    where = f"{path}: the metadata {METADATA_OUTCOME!r}"
    if outcome.get("status") not in STATUSES:
        raise LogReadError(f"{where} has status {outcome.get('status')!r}, not one of {STATUSES}")
    steps = outcome.get("steps", "")
    if not (steps.isascii() and steps.isdigit()):
        raise LogReadError(f"{where} has steps {steps!r}, not a count")
    for key, value in outcome.items():
        if key.startswith("summary."):
            _json(path, value.encode(), f"the outcome's {key!r}")


def _json(path: Path, data: bytes, what: str) -> Any:
    """Returns data decoded as JSON, or raises LogReadError naming what."""
    try:
        return json.loads(data)
    except (ValueError, RecursionError) as exc:  # RecursionError: nesting deeper than Python's stack
        raise LogReadError(f"{path}: {what} is not JSON ({str(exc)[:200]})") from exc


class _Topics:
    """Decodes messages chunk by chunk into arrays per topic and field (see RunLog.topics)."""

    def __init__(self, path: Path):
        self.path = path
        self.blocks: dict[str, list[dict[str, np.ndarray]]] = {}  # topic -> one dict of arrays per chunk
        self.keys: dict[str, list[str]] = {}
        self.scene: dict[str, Any] | None = None

    def add(self, channels: dict, messages: list) -> None:
        """Decodes one chunk's messages and appends them, as arrays, to their topics."""
        by_topic: dict[str, tuple[list, list]] = {}
        for message in messages:
            channel = channels[message.channel_id]  # scan_mcap checked that it is defined
            if channel.message_encoding != "json":
                raise LogReadError(f"{self.path}: topic {channel.topic!r} has message encoding "
                                   f"{channel.message_encoding!r}; armbench logs are JSON only")
            decoded = _json(self.path, message.data,
                            f"a {channel.topic!r} message at log time {message.log_time} ns")
            times, decoded_list = by_topic.setdefault(channel.topic, ([], []))
            times.append(message.log_time)
            decoded_list.append(decoded)
        for topic, (times, decoded_list) in by_topic.items():
            if topic == schemas.TOPIC_SCENE:
                self.scene = decoded_list[-1]
            elif topic == schemas.TOPIC_TF:
                self.append(topic, _flatten_tf(self.path, times, decoded_list))
            else:
                self.append(topic, _stack(self.path, topic, decoded_list, self.keys.get(topic)))

    def append(self, topic: str, block: dict[str, np.ndarray]) -> None:
        keys = self.keys.setdefault(topic, list(block))
        if list(block) != keys:
            raise LogReadError(f"{self.path}: messages of {topic!r} do not all have the fields {keys}")
        blocks = self.blocks.setdefault(topic, [])
        if blocks:
            for key, values in block.items():
                if values.shape[1:] != blocks[0][key].shape[1:]:
                    raise LogReadError(f"{self.path}: field {key!r} of {topic!r} changes shape from "
                                       f"{blocks[0][key].shape[1:]} to {values.shape[1:]}")
        blocks.append(block)

    def arrays(self) -> dict[str, dict[str, np.ndarray]]:
        """Returns every topic's fields, concatenated over the chunks."""
        out = {}
        for topic, blocks in self.blocks.items():
            out[topic] = {key: np.concatenate([b[key] for b in blocks]) for key in self.keys[topic]}
            blocks.clear()  # free each chunk's arrays as soon as they are copied
        return out


def _as_array(path: Path, topic: str, name: str, values: list) -> np.ndarray:
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise LogReadError(f"{path}: field {name!r} of {topic!r} is not a number or a "
                           f"fixed-length vector in every message ({str(exc)[:200]})") from exc


def _stack(path: Path, topic: str, messages: list, keys: list[str] | None) -> dict[str, np.ndarray]:
    if keys is None:
        keys = list(messages[0]) if isinstance(messages[0], dict) else []
    for m in messages:
        if not isinstance(m, dict) or list(m) != keys:
            raise LogReadError(f"{path}: messages of {topic!r} do not all have the fields {keys}")
    return {k: _as_array(path, topic, k, [m[k] for m in messages]) for k in keys}


def _flatten_tf(path: Path, times: list[int], messages: list) -> dict[str, np.ndarray]:
    out = {"t": np.asarray(times, dtype=np.float64) / 1e9}
    columns: dict[str, list] = {}
    try:
        for m in messages:
            for tf in m["transforms"]:
                child, p, r = tf["child_frame_id"], tf["translation"], tf["rotation"]
                columns.setdefault(f"{child}.translation", []).append([p["x"], p["y"], p["z"]])
                columns.setdefault(f"{child}.rotation", []).append(
                    [r["x"], r["y"], r["z"], r["w"]])
    except (KeyError, TypeError, IndexError) as exc:
        raise LogReadError(f"{path}: a /tf message is not a foxglove.FrameTransforms "
                           f"(missing or wrong field {exc})") from exc
    for name, values in columns.items():
        if len(values) != len(times):
            raise LogReadError(f"{path}: frame {name!r} is missing from some /tf messages")
        out[name] = _as_array(path, schemas.TOPIC_TF, name, values)
    return out
