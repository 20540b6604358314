"""read_log: an armbench MCAP file -> RunLog (arrays per topic, metadata, attachments).

Reading is safe for files from strangers: JSON and strings only, no pickle, no code.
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
from armbench.record.recorder import (
    ATTACHMENT_CONFIG,
    ATTACHMENT_MODEL,
    METADATA_OUTCOME,
    METADATA_RUN,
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


def read_log(path: str | Path) -> RunLog:
    """Returns the run logged in the MCAP file at path.

    A file without footer (a killed run) is read up to its last complete chunk, with a
    :class:`TruncatedLogWarning` that says how many messages were recovered.

    Raises:
        LogReadError: when the file is not MCAP, is corrupt, or lacks the ``armbench`` metadata,
            ``model.xml`` or ``config.json`` (the message names the file and what is wrong).
        OSError: when the file cannot be opened (FileNotFoundError, ...).
    """
    path = Path(path)
    contents = scan_mcap(path)
    _check_required(path, contents)
    by_topic = _decode_messages(path, contents)
    if not contents.complete:
        last = max((m.log_time for m in contents.messages), default=None)
        until = "no step" if last is None else f"up to t = {last / 1e9:.6g} s"
        warnings.warn(
            f"{path} does not end with an MCAP footer (the run was cut short); recovered "
            f"{len(contents.messages)} messages ({until}) from {contents.chunks} complete "
            "chunks; whatever came after the last complete chunk is lost",
            TruncatedLogWarning,
            stacklevel=2,
        )
    scene = by_topic.pop(schemas.TOPIC_SCENE, None)
    topics = {}
    for topic, (times, messages) in by_topic.items():
        if topic == schemas.TOPIC_TF:
            topics[topic] = _flatten_tf(path, times, messages)
        else:
            topics[topic] = _stack(path, topic, messages)
    return RunLog(
        path=path,
        topics=topics,
        metadata=contents.metadata,
        attachments={name: a.data for name, a in contents.attachments.items()},
        truncated=not contents.complete,
        scene=scene[1][-1] if scene else None,
    )


def _check_required(path: Path, contents: McapContents) -> None:
    missing = [f"metadata {METADATA_RUN!r}"] if METADATA_RUN not in contents.metadata else []
    missing += [f"attachment {a!r}" for a in _REQUIRED_ATTACHMENTS
                if a not in contents.attachments]
    if missing:
        cut = " (the file is cut short before them)" if not contents.complete else ""
        raise LogReadError(f"{path} is not a readable armbench log: it has no "
                           f"{', '.join(missing)}{cut}")


def _decode_messages(path: Path, contents: McapContents) -> dict[str, tuple[list, list]]:
    """Returns topic -> (log times in ns, decoded JSON messages), in file order."""
    out: dict[str, tuple[list, list]] = {}
    for message in contents.messages:
        channel = contents.channels.get(message.channel_id)
        if channel is None:
            raise LogReadError(f"{path} is corrupt: a message refers to channel "
                               f"{message.channel_id}, which is never defined")
        if channel.message_encoding != "json":
            raise LogReadError(f"{path}: topic {channel.topic!r} has message encoding "
                               f"{channel.message_encoding!r}; armbench logs are JSON only")
        try:
            decoded = json.loads(message.data)
        except ValueError as exc:
            raise LogReadError(f"{path} is corrupt: a {channel.topic!r} message at log time "
                               f"{message.log_time} ns is not JSON ({exc})") from exc
        times, messages = out.setdefault(channel.topic, ([], []))
        times.append(message.log_time)
        messages.append(decoded)
    return out


def _as_array(path: Path, topic: str, name: str, values: list) -> np.ndarray:
    try:
        return np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise LogReadError(f"{path}: field {name!r} of {topic!r} is not a number or a "
                           f"fixed-length vector in every message ({exc})") from exc


def _stack(path: Path, topic: str, messages: list[dict]) -> dict[str, np.ndarray]:
    keys = list(messages[0])
    for m in messages:
        if not isinstance(m, dict) or list(m) != keys:
            raise LogReadError(f"{path}: messages of {topic!r} do not all have the fields {keys}")
    return {k: _as_array(path, topic, k, [m[k] for m in messages]) for k in keys}


def _flatten_tf(path: Path, times: list[int], messages: list[dict]) -> dict[str, np.ndarray]:
    out = {"t": np.asarray(times, dtype=np.float64) / 1e9}
    columns: dict[str, list] = {}
    try:
        for m in messages:
            for tf in m["transforms"]:
                child, p, r = tf["child_frame_id"], tf["translation"], tf["rotation"]
                columns.setdefault(f"{child}.translation", []).append([p["x"], p["y"], p["z"]])
                columns.setdefault(f"{child}.rotation", []).append(
                    [r["x"], r["y"], r["z"], r["w"]])
    except (KeyError, TypeError) as exc:
        raise LogReadError(f"{path}: a /tf message is not a foxglove.FrameTransforms "
                           f"(missing or wrong field {exc})") from exc
    for name, values in columns.items():
        if len(values) != len(times):
            raise LogReadError(f"{path}: frame {name!r} is missing from some /tf messages")
        out[name] = _as_array(path, schemas.TOPIC_TF, name, values)
    return out
