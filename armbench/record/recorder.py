"""Recorder: writes one run to one MCAP file (JSON messages, zstd chunks, sim-time stamps).

Topics (schemas in :mod:`armbench.record.schemas`):

=======================  ==============================  =====================================
topic                    schema                          written
=======================  ==============================  =====================================
/armbench/state          armbench.JointState             every step: t, q, qd, tau, qpos, qvel
/armbench/reference      armbench.Reference              every step: t, q_ref, qd_ref, qdd_ref
/armbench/controller     armbench.ControllerSignals      every step: t and the signals() dict
/armbench/plant          armbench.PlantInfo              every step: t and the plant info dict
/tf                      foxglove.FrameTransforms        every ``tf_period`` s, first, last step
/scene                   foxglove.SceneUpdate            once, at the first step
=======================  ==============================  =====================================

File layout, in write order: header; metadata ``armbench`` (the run's settings); attachments
``model.xml`` and ``config.json``; then chunks holding the schemas, channels and messages; the
metadata ``armbench.outcome`` at close; MCAP's summary and footer. Everything a reader needs before
the first message is flushed to disk in ``__init__``.

Log time and publish time of every message are the simulation time ``mjData.time`` in ns.

Cost: ``log_step`` runs once per control step, so it is written for speed (measured by ``armbench
perf``: episode with and without the log; the figures are in the README's performance section):

- encoding: each per-step message is built from ``ndarray.tolist()`` and encoded by orjson, which
  writes every float64 exactly (the shortest text that parses back to it) about 50 times faster than
  ``repr``. The four messages of a step are then checked at once against their skeleton, the JSON text
  with every number byte deleted, which is fixed for a run (see :mod:`armbench.record.packing`): a
  NaN, an infinity, a boolean, a wrong length or shape changes it, and then the step is encoded again
  by the checked path, which converts and checks every value and raises the errors below. That path
  is about three times slower, and never silent: the steps that took it are counted
  (:attr:`Recorder.checked_steps`) and the count is written as ``checked_steps`` in the
  ``armbench.outcome`` metadata, so a run whose values keep missing the fast path (lists instead of
  arrays, a diverged state full of NaN) shows it;
- writing: :class:`~armbench.record.writer.McapWriter` appends a step's messages to the open chunk
  with one ``struct.pack`` each (the mcap library's ``Writer`` spends about 7 µs per message) and
  compresses a full chunk with zstd level 1 (faster than the library's level 3, and smaller here);
- nothing else happens per step: the file is flushed only when a chunk is written, and ``/tf`` (60 Hz
  by default) is the only message that needs kinematics.

Loss window: messages are buffered in the current chunk until it holds ``chunk_size`` bytes of
uncompressed records; the chunk is then compressed and written, and the file flushed, at once. A
step's messages stay in one chunk. A hard kill (SIGKILL, power loss) loses the unwritten chunk, which
:func:`~armbench.record.read_log` reports. The default 256 KiB chunk holds (measured, ``pd_gravity``,
/tf at 60 Hz) 326 steps of the planar 2R arm (0.8 kB per step), 163 of the 6-joint PUMA 560
(1.6 kB) and 145 of the 7-joint RoboTurb (1.8 kB): 0.15 to 0.33 s of a 1 kHz run; a law with
larger signals fills it sooner (``adaptive`` on the PUMA: 83 steps).
"""

from __future__ import annotations

import json
import time
import traceback
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import mujoco
import numpy as np
import orjson
from mcap.writer import LIBRARY_IDENTIFIER

from armbench.record import foxglove, schemas
from armbench.record.jsonenc import dumps
from armbench.record.packing import NUMBER_BYTES, FlatMessage, SignalPacker
from armbench.record.writer import COMPRESSIONS, McapWriter

STATUSES = ("completed", "interrupted")
METADATA_RUN = "armbench"
METADATA_OUTCOME = "armbench.outcome"
ATTACHMENT_MODEL = "model.xml"
ATTACHMENT_CONFIG = "config.json"
_EMPTY: Mapping[str, Any] = MappingProxyType({})


def _metadata_strings(metadata: Mapping[str, Any]) -> dict[str, str]:
    """Returns metadata with every non-string value JSON-encoded."""
    return {str(k): v if isinstance(v, str) else dumps(v) for k, v in metadata.items()}


class Recorder:
    """Writes a run to an MCAP file; use as a context manager.

    ``with Recorder(...) as rec:`` closes the file when the block ends: with status
    ``"completed"``, or ``"interrupted"`` and the exception's text when an exception (including
    ``KeyboardInterrupt``) escapes the block. The exception is never swallowed.

    Args:
        path: the ``.mcap`` file to create (overwritten if present).
        model: the plant's model; its bodies and geoms give ``/tf`` and ``/scene``.
        model_xml: the compiled model XML (``mujoco.mj_saveLastXML``), stored as ``model.xml``.
        config: the full run configuration, stored as ``config.json``.
        metadata: run settings (versions, robot, controller, gains, seed, timestep ...), stored as
            the metadata record ``armbench``; non-string values are JSON-encoded.
        tf_period: simulation time between two ``/tf`` messages, s (0 = every step). The first and
            the last step are always written.
        chunk_size: uncompressed bytes per MCAP chunk; also the most a hard kill can lose.
        compression: chunk compression, ``"zstd"`` or ``""`` (none).
        attachments: further files to attach, name -> (media type, bytes) (e.g. the exact binary
            models that ``replay --verify`` re-simulates).
        library: the writing program and its version, stored in the MCAP header with the mcap library's.

    Raises:
        ValueError: for a negative tf_period, a non-positive chunk_size or an unknown compression.
        TypeError: when config or metadata hold values that are not data (see ``jsonenc``).
    """

    def __init__(
        self,
        path: str | Path,
        model: mujoco.MjModel,
        *,
        model_xml: str,
        config: Mapping[str, Any],
        metadata: Mapping[str, Any],
        tf_period: float = 1 / 60,
        chunk_size: int = 256 * 1024,
        compression: str = "zstd",
        attachments: Mapping[str, tuple[str, bytes]] = _EMPTY,
        library: str = "armbench",
    ):
        """Checks the arguments, creates the file and writes the header, run metadata, model, config and attachments."""
        if not tf_period >= 0:
            raise ValueError(f"tf_period must be >= 0 s, got {tf_period!r}")
        if chunk_size <= 0:
            raise ValueError(f"chunk_size must be > 0 bytes, got {chunk_size!r}")
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
        # Encode everything that can fail before creating the file.
        config_bytes = dumps(dict(config)).encode()
        run_metadata = _metadata_strings(metadata)
        self.path = Path(path)
        self._model = model
        self._tf = foxglove.FrameTransformsEncoder(model)
        self._tf_period_ns = round(tf_period * 1e9)
        # Body poses come from qpos through our own MjData: mj_step leaves data.xpos one step
        # behind data.qpos, and the recorder must not run kinematics on the plant's data.
        self._kin = mujoco.MjData(model)
        self._last_state = b""
        self._steps = 0
        self._checked_steps = 0
        self._closed = False

        self._file = open(self.path, "wb")  # closed by close()
        self._writer = McapWriter(self._file, chunk_size=chunk_size, compression=compression,
                                  library=f"{library}; {LIBRARY_IDENTIFIER}", enable_data_crcs=True)
        self._write_run_records(run_metadata, model_xml.encode(), config_bytes, attachments)
        self._state_ch = self._channel(schemas.TOPIC_STATE, schemas.joint_state_schema())
        self._ref_ch = self._channel(schemas.TOPIC_REFERENCE, schemas.reference_schema())
        self._tf_ch = self._channel(schemas.TOPIC_TF, schemas.frame_transforms_schema())
        self._scene_ch = self._channel(schemas.TOPIC_SCENE, schemas.scene_update_schema())
        # Known at the first step: the joint-vector lengths and the controller/plant keys.
        self._state: FlatMessage | None = None
        self._ref: FlatMessage | None = None
        self._signals: SignalPacker | None = None
        self._plant: SignalPacker | None = None
        self._skeleton = b""
        self._channels = ()
        self._next_tf_ns = 0
        self._last_t_ns = 0
        self._last_tf_ns: int | None = None

    def _write_run_records(self, run_metadata: dict[str, str], model_xml: bytes, config: bytes,
                           attachments: Mapping[str, tuple[str, bytes]]) -> None:
        """Writes the run metadata and the attachments (the writer flushes each to disk)."""
        self._writer.add_metadata(METADATA_RUN, run_metadata)
        created = time.time_ns()
        self._writer.add_attachment(created, 0, ATTACHMENT_MODEL, "application/xml", model_xml)
        self._writer.add_attachment(created, 0, ATTACHMENT_CONFIG, "application/json", config)
        for name, (media_type, blob) in attachments.items():
            self._writer.add_attachment(created, 0, name, media_type, bytes(blob))

    def _channel(self, topic: str, schema: dict[str, Any]) -> int:
        schema_id = self._writer.register_schema(schema["title"], "jsonschema",
                                                 dumps(schema).encode())
        return self._writer.register_channel(topic, "json", schema_id)

    def __enter__(self) -> Recorder:
        """Returns the recorder itself."""
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        """Closes the log, as interrupted with the exception's text if one escaped; never swallows it."""
        if exc_type is None:
            self.close()
        else:
            error = "".join(traceback.format_exception_only(exc_type, exc)).strip()
            self.close(status="interrupted", error=error)
        return False

    def _first_step(self, t_ns: int, vectors: Mapping[str, Any], signals, plant) -> None:
        """Fixes the vector lengths and signal keys, registers their channels, writes /scene."""
        for name, value in vectors.items():
            if np.ndim(value) != 1:
                raise ValueError(f"{name} must be a vector, got shape {np.shape(value)}")
        n = {name: len(value) for name, value in vectors.items()}
        n.update(qpos=self._model.nq, qvel=self._model.nv)
        state = {name: n[name] for name in ("q", "qd", "tau", "qpos", "qvel")}
        ref = {name: n[name] for name in ("q_ref", "qd_ref", "qdd_ref")}
        messages = (FlatMessage(schemas.TOPIC_STATE, state, names={k: k for k in state}),
                    FlatMessage(schemas.TOPIC_REFERENCE, ref, names={k: k for k in ref}),
                    SignalPacker(schemas.TOPIC_CONTROLLER, signals),
                    SignalPacker(schemas.TOPIC_PLANT, plant))  # may raise: nothing written yet
        self._state, self._ref, self._signals, self._plant = messages
        self._skeleton = b"".join(m.skeleton for m in messages)
        ctrl_ch = self._channel(schemas.TOPIC_CONTROLLER, schemas.controller_schema(self._signals.shapes))
        plant_ch = self._channel(schemas.TOPIC_PLANT, schemas.plant_schema(self._plant.shapes))
        self._channels = (self._state_ch, self._ref_ch, ctrl_ch, plant_ch)
        scene = dumps(foxglove.scene_update(self._model, t_ns)).encode()
        self._writer.add_message(self._scene_ch, t_ns, scene)
        self._next_tf_ns = t_ns

    def log_step(
        self,
        t: float,
        qpos: np.ndarray,
        qvel: np.ndarray,
        *,
        q: np.ndarray,
        qd: np.ndarray,
        tau: np.ndarray,
        q_ref: np.ndarray,
        qd_ref: np.ndarray,
        qdd_ref: np.ndarray,
        signals: Mapping[str, float | np.ndarray] = _EMPTY,
        plant: Mapping[str, float | np.ndarray] = _EMPTY,
    ) -> None:
        """Logs one control step: the plant's state at simulation time t and what was applied from t on.

        The body poses of ``/tf`` are computed from qpos by the recorder's own kinematics (mocap bodies,
        if any, at their model pose), so they belong to time t whatever the plant's data holds.

        Args:
            t: simulation time of the sample, s.
            qpos: the plant's full generalized positions at t, shape (nq,).
            qvel: the plant's full generalized velocities at t, shape (nv,).
            q: positions of the controlled joints (the plant's true values), shape (n,), rad (m for prismatic
                joints).
            qd: velocities of the controlled joints (true values), shape (n,), rad/s (m/s).
            tau: torque applied after clipping, shape (n,), N m.
            q_ref: the reference position at t, shape (n,), rad (m).
            qd_ref: the reference velocity at t, shape (n,), rad/s (m/s).
            qdd_ref: the reference acceleration at t, shape (n,), rad/s^2 (m/s^2).
            signals: the controller's signals() (keys and shapes fixed by the first step).
            plant: per-step plant quantities from the env's info (keys fixed likewise).

        Raises:
            RuntimeError: when the recorder is closed.
            ValueError: when a vector's length or the signal/plant keys differ from the first step.
        """
        if self._closed:
            raise RuntimeError(f"Recorder for {self.path} is closed")
        t = float(t)
        t_ns = round(t * 1e9)
        if self._state is None:
            self._first_step(t_ns, {"q": q, "qd": qd, "tau": tau, "q_ref": q_ref, "qd_ref": qd_ref,
                                    "qdd_ref": qdd_ref}, signals, plant)
        # The fast path (see armbench.record.packing): unchecked lists for orjson, then one check of the
        # step's four messages against their skeleton; anything else takes the checked path.
        try:
            messages = (
                orjson.dumps({"t": t, "q": q.tolist(), "qd": qd.tolist(), "tau": tau.tolist(),
                              "qpos": qpos.tolist(), "qvel": qvel.tolist()}),
                orjson.dumps({"t": t, "q_ref": q_ref.tolist(), "qd_ref": qd_ref.tolist(),
                              "qdd_ref": qdd_ref.tolist()}),
                orjson.dumps(self._signals.plain(t, signals)),
                orjson.dumps(self._plant.plain(t, plant)),
            )
            fast = b"".join(messages).translate(None, NUMBER_BYTES) == self._skeleton
        except Exception:  # noqa: BLE001 - the checked path below raises the proper error, if any
            fast = False
        if not fast:  # every message is encoded (every value checked) before the first is written
            self._checked_steps += 1
            messages = (
                self._state.encode(t, {"q": q, "qd": qd, "tau": tau, "qpos": qpos, "qvel": qvel}),
                self._ref.encode(t, {"q_ref": q_ref, "qd_ref": qd_ref, "qdd_ref": qdd_ref}),
                self._signals.encode(t, signals),
                self._plant.encode(t, plant),
            )
        self._writer.add_messages(t_ns, zip(self._channels, messages, strict=True))
        if t_ns >= self._next_tf_ns:
            self._write_tf(qpos, t_ns)
            self._next_tf_ns += self._tf_period_ns
            if self._next_tf_ns <= t_ns:  # a jump in time: don't catch up with a burst
                self._next_tf_ns = t_ns + self._tf_period_ns
        self._last_state = messages[0]  # holds qpos for the last step's /tf, written at close
        self._last_t_ns = t_ns
        self._steps += 1

    def _write_tf(self, qpos: np.ndarray, t_ns: int) -> None:
        kin = self._kin
        kin.qpos[:] = qpos
        mujoco.mj_kinematics(self._model, kin)
        # Non-finite poses (a diverged run) are not drawn: Foxglove's schema has no NaN.
        # The NaNs are in /armbench/state.
        if self._tf.load(kin.xpos, kin.xquat):
            self._writer.add_message(self._tf_ch, t_ns, self._tf.encode(t_ns))
        self._last_tf_ns = t_ns

    def close(
        self,
        *,
        status: str = "completed",
        error: str | None = None,
        summary: Mapping[str, Any] | None = None,
    ) -> None:
        """Writes the last /tf and the ``armbench.outcome`` metadata, and finishes the file.

        Calling it again does nothing.

        Args:
            status: ``"completed"`` or ``"interrupted"``.
            error: the error text, if the run ended with one.
            summary: extra results, written as ``summary.<key>`` with JSON-encoded values.

        Raises:
            ValueError: for an unknown status (the file stays open).
            TypeError: when a summary value is not data (the file stays open).
        """
        if self._closed:
            return
        if status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {status!r}")
        outcome = {"status": status, "steps": str(self._steps), "checked_steps": str(self._checked_steps)}
        if error is not None:
            outcome["error"] = str(error)
        for key, value in (summary or {}).items():
            outcome[f"summary.{key}"] = dumps(value)  # may raise TypeError: file stays open
        self._closed = True
        try:
            if self._steps and self._last_tf_ns != self._last_t_ns:
                # qpos read back from the step's own message: exact, and no copy at every step
                qpos = np.asarray(json.loads(self._last_state)["qpos"], dtype=np.float64)  # null -> NaN
                self._write_tf(qpos, self._last_t_ns)
            self._writer.add_metadata(METADATA_OUTCOME, outcome)
            self._writer.finish()
        finally:
            self._file.close()

    @property
    def closed(self) -> bool:
        """Returns True once close() has run."""
        return self._closed

    @property
    def steps(self) -> int:
        """Returns the number of steps logged so far."""
        return self._steps

    @property
    def checked_steps(self) -> int:
        """Returns how many steps took the checked path so far (written at close; see the module doc)."""
        return self._checked_steps
