"""Recorder: writes one run to one MCAP file (JSON messages, zstd chunks, sim-time stamps).

File layout, in write order: header; metadata ``armbench`` (the run's settings); attachments
``model.xml`` and ``config.json``; then chunks holding the schemas, channels and messages; the
metadata ``armbench.outcome`` at close; MCAP's summary and footer. Everything a reader needs before
the first message is flushed to disk in ``__init__``.

Log time and publish time of every message are the simulation time ``mjData.time`` in ns.

Loss window: messages are buffered in the current chunk until it holds ``chunk_size`` bytes of
uncompressed records; the chunk is then compressed and written, and the file flushed, at once. A
hard kill (SIGKILL, power loss) loses the unwritten chunk, which :func:`~armbench.record.read_log`
reports. At about 2 kB per 1 kHz control step for a 6-joint arm, the default 256 KiB is roughly
0.13 s of simulated time.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import mujoco
import numpy as np
from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, Writer

from armbench import __version__
from armbench.record import foxglove, schemas
from armbench.record.jsonenc import FlatEncoder, dumps

STATUSES = ("completed", "interrupted")
METADATA_RUN = "armbench"
METADATA_OUTCOME = "armbench.outcome"
ATTACHMENT_MODEL = "model.xml"
ATTACHMENT_CONFIG = "config.json"
_EMPTY: Mapping[str, Any] = MappingProxyType({})


def _ns(t: float) -> int:
    """Returns a simulation time in s as integer ns (MCAP log time)."""
    return int(round(t * 1e9))


def _metadata_strings(metadata: Mapping[str, Any]) -> dict[str, str]:
    """Returns metadata with every non-string value JSON-encoded."""
    return {str(k): v if isinstance(v, str) else dumps(v) for k, v in metadata.items()}


class _SignalPacker:
    """Flattens a fixed-key dict of scalars and vectors (signals, plant info) into floats.

    The keys and the shape of every value are fixed by the first dict seen.
    """

    def __init__(self, topic: str, first: Mapping[str, Any]):
        self.topic = topic
        self.keys = frozenset(first)
        if "t" in self.keys:
            raise ValueError(f"{topic}: the key 't' is reserved for the time; rename it")
        self.shapes: dict[str, int | None] = {}
        for key, value in first.items():
            shape = np.shape(value)
            if len(shape) > 1:
                raise ValueError(
                    f"{topic}: {key!r} has shape {shape}; log scalars or 1-D vectors only "
                    "(flatten it and say so in the key name)"
                )
            self.shapes[str(key)] = shape[0] if shape else None
        self.encoder = FlatEncoder({"t": None, **self.shapes})

    def encode(self, t: float, values: Mapping[str, Any]) -> bytes:
        """Returns the JSON message {"t": t, key: value ...} for values."""
        if values.keys() != self.keys:
            missing, extra = sorted(self.keys - values.keys()), sorted(values.keys() - self.keys)
            raise ValueError(
                f"{self.topic}: keys are fixed per run; missing {missing}, unexpected {extra}"
            )
        flat = [t]
        for key, length in self.shapes.items():
            if length is None:
                flat.append(float(values[key]))
            else:
                flat += _vector(f"{self.topic} {key!r}", values[key], length)
        return self.encoder.encode(flat)


def _vector(name: str, value: Any, length: int) -> list[float]:
    """Returns value as a list of floats, checking its length."""
    out = np.asarray(value, dtype=np.float64).tolist()
    if not isinstance(out, list) or len(out) != length:
        raise ValueError(f"{name} must have shape ({length},), got shape {np.shape(value)}")
    return out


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

    Raises:
        ValueError: for a negative tf_period or a non-positive chunk_size.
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
    ):
        if not tf_period >= 0:
            raise ValueError(f"tf_period must be >= 0 s, got {tf_period!r}")
        if chunk_size <= 0:
            raise ValueError(f"chunk_size must be > 0 bytes, got {chunk_size!r}")
        # Encode everything that can fail before creating the file.
        config_bytes = dumps(dict(config)).encode()
        run_metadata = _metadata_strings(metadata)
        self.path = Path(path)
        self._model = model
        self._tf = foxglove.FrameTransformsEncoder(model)
        self._tf_period_ns = _ns(tf_period)
        # Body poses come from qpos through our own MjData: mj_step leaves data.xpos one step
        # behind data.qpos, and the recorder must not run kinematics on the plant's data.
        self._kin = mujoco.MjData(model)
        self._last_qpos = np.zeros(model.nq)
        self._last_mocap = (np.zeros((model.nmocap, 3)), np.zeros((model.nmocap, 4)))
        self._steps = 0
        self._closed = False

        self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library=f"armbench {__version__}; {LIBRARY_IDENTIFIER}")
        self._writer.add_metadata(METADATA_RUN, run_metadata)
        created = time.time_ns()
        self._writer.add_attachment(created, 0, ATTACHMENT_MODEL, "application/xml",
                                    model_xml.encode())
        self._writer.add_attachment(created, 0, ATTACHMENT_CONFIG, "application/json",
                                    config_bytes)
        self._file.flush()
        self._state_ch = self._channel(schemas.TOPIC_STATE, schemas.joint_state_schema())
        self._ref_ch = self._channel(schemas.TOPIC_REFERENCE, schemas.reference_schema())
        self._tf_ch = self._channel(schemas.TOPIC_TF, schemas.frame_transforms_schema())
        self._scene_ch = self._channel(schemas.TOPIC_SCENE, schemas.scene_update_schema())
        # Known at the first step: the controller/plant keys and the joint-vector lengths.
        self._signals: _SignalPacker | None = None
        self._plant: _SignalPacker | None = None
        self._ctrl_ch = self._plant_ch = 0
        self._n: dict[str, int] = {}
        self._next_tf_ns = 0
        self._last_t_ns = 0
        self._last_tf_ns: int | None = None

    def _channel(self, topic: str, schema: dict[str, Any]) -> int:
        schema_id = self._writer.register_schema(schema["title"], "jsonschema",
                                                 dumps(schema).encode())
        return self._writer.register_channel(topic, "json", schema_id)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc_type is None:
            self.close()
        else:
            error = "".join(traceback.format_exception_only(exc_type, exc)).strip()
            self.close(status="interrupted", error=error)
        return False

    def _first_step(self, t_ns: int, vectors: Mapping[str, Any], signals, plant) -> None:
        self._n = {name: int(np.size(v)) for name, v in vectors.items()}
        n = self._n
        self._state_enc = FlatEncoder({"t": None, "q": n["q"], "qd": n["qd"], "tau": n["tau"],
                                       "qpos": self._model.nq, "qvel": self._model.nv})
        self._ref_enc = FlatEncoder({"t": None, "q_ref": n["q_ref"], "qd_ref": n["qd_ref"],
                                     "qdd_ref": n["qdd_ref"]})
        self._signals = _SignalPacker(schemas.TOPIC_CONTROLLER, signals)
        self._plant = _SignalPacker(schemas.TOPIC_PLANT, plant)
        self._ctrl_ch = self._channel(schemas.TOPIC_CONTROLLER,
                                      schemas.controller_schema(self._signals.shapes))
        self._plant_ch = self._channel(schemas.TOPIC_PLANT,
                                       schemas.plant_schema(self._plant.shapes))
        scene = dumps(foxglove.scene_update(self._model, t_ns)).encode()
        self._writer.add_message(self._scene_ch, t_ns, scene, t_ns)
        self._next_tf_ns = t_ns

    def log_step(
        self,
        data: mujoco.MjData,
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
        """Logs one control step at t = data.time; qpos, qvel and body poses are read from data.

        The body poses of ``/tf`` are computed from data.qpos (and the mocap poses), so they
        belong to time t even right after ``mj_step``, which leaves data.xpos one step behind.

        Args:
            data: the plant's data after the step.
            q, qd: measured positions and velocities of the controlled joints, shape (n,).
            tau: torque applied after clipping, shape (n,), N m.
            q_ref, qd_ref, qdd_ref: the reference at t, shape (n,).
            signals: the controller's signals() (keys and shapes fixed by the first step).
            plant: per-step plant quantities from the env's info (keys fixed likewise).

        Raises:
            RuntimeError: when the recorder is closed.
            ValueError: when a vector's length or the signal/plant keys differ from the first step.
        """
        if self._closed:
            raise RuntimeError(f"Recorder for {self.path} is closed")
        t = float(data.time)
        t_ns = _ns(t)
        vectors = {"q": q, "qd": qd, "tau": tau, "q_ref": q_ref, "qd_ref": qd_ref,
                   "qdd_ref": qdd_ref}
        if self._steps == 0:
            self._first_step(t_ns, vectors, signals, plant)
        n = self._n
        state = [t]
        state += _vector("q", q, n["q"])
        state += _vector("qd", qd, n["qd"])
        state += _vector("tau", tau, n["tau"])
        state += data.qpos.tolist()
        state += data.qvel.tolist()
        ref = [t]
        ref += _vector("q_ref", q_ref, n["q_ref"])
        ref += _vector("qd_ref", qd_ref, n["qd_ref"])
        ref += _vector("qdd_ref", qdd_ref, n["qdd_ref"])
        ctrl = self._signals.encode(t, signals)
        plant_msg = self._plant.encode(t, plant)
        add = self._writer.add_message
        add(self._state_ch, t_ns, self._state_enc.encode(state), t_ns)
        add(self._ref_ch, t_ns, self._ref_enc.encode(ref), t_ns)
        add(self._ctrl_ch, t_ns, ctrl, t_ns)
        add(self._plant_ch, t_ns, plant_msg, t_ns)
        if t_ns >= self._next_tf_ns:
            self._write_tf(data.qpos, data.mocap_pos, data.mocap_quat, t_ns)
            self._next_tf_ns += self._tf_period_ns
            if self._next_tf_ns <= t_ns:  # a jump in time: don't catch up with a burst
                self._next_tf_ns = t_ns + self._tf_period_ns
        else:  # kept for the last step's /tf, written at close
            np.copyto(self._last_qpos, data.qpos)
            np.copyto(self._last_mocap[0], data.mocap_pos)
            np.copyto(self._last_mocap[1], data.mocap_quat)
        self._last_t_ns = t_ns
        self._steps += 1
        # A chunk is written when full; flush it to the OS at once so a kill loses at most
        # the chunk in progress (a no-op costing well under a microsecond otherwise).
        self._file.flush()

    def _write_tf(self, qpos: np.ndarray, mocap_pos: np.ndarray, mocap_quat: np.ndarray,
                  t_ns: int) -> None:
        kin = self._kin
        kin.qpos[:] = qpos
        kin.mocap_pos[:] = mocap_pos
        kin.mocap_quat[:] = mocap_quat
        mujoco.mj_kinematics(self._model, kin)
        # Non-finite poses (a diverged run) are not drawn: Foxglove's schema has no NaN.
        # The NaNs are in /armbench/state.
        if self._tf.load(kin.xpos, kin.xquat):
            self._writer.add_message(self._tf_ch, t_ns, self._tf.encode(t_ns).encode(), t_ns)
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
        outcome = {"status": status, "steps": str(self._steps)}
        if error is not None:
            outcome["error"] = str(error)
        for key, value in (summary or {}).items():
            outcome[f"summary.{key}"] = dumps(value)  # may raise TypeError: file stays open
        self._closed = True
        try:
            if self._steps and self._last_tf_ns != self._last_t_ns:
                self._write_tf(self._last_qpos, *self._last_mocap, self._last_t_ns)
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
