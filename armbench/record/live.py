"""LiveStream: streams a run's log topics to Foxglove over its WebSocket protocol while the run goes on.

A second sink beside :class:`~armbench.record.Recorder`, with the same ``log_step`` / ``close`` interface,
so the episode loop feeds it the same way (through :class:`~armbench.record.fanout.FanOut` when it also
writes a log). It publishes the MCAP log's topics with the same schemas and the same message text
(``/armbench/state``, ``/armbench/reference``, ``/armbench/controller``, ``/armbench/plant``, ``/tf`` at
``tf_period``, ``/scene``), through Foxglove's own server (``foxglove-sdk``); in the Foxglove app:
*Open connection* -> *Foxglove WebSocket* -> ``ws://127.0.0.1:8765``.

Time: every message is stamped with the simulation time (ns), and the server's clock, which Foxglove
follows, is broadcast as the simulation time with each ``/tf``. With ``realtime`` the stream also holds the
run back to the wall clock (1 s simulated per s); without it the run goes as fast as it computes.

Clients: the channels are advertised at the first step, and the stream then waits for a client (up to
``wait_for_client`` s) and for its subscriptions to settle (every channel subscribed, or ``settle`` s without
a new subscription), so a viewer that connects first sees the run from its start. A client that subscribes
to ``/scene`` later gets the geometry again at the next step. At ``close`` the stream lingers ``linger`` s
so the server sends what it has queued, then stops. The server keeps ``message_backlog`` messages per client
and drops the oldest beyond that: a client slower than an unpaced run misses messages, a paced one does not.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

import foxglove
import mujoco
import numpy as np
from foxglove.websocket import Capability, ServerListener

from armbench.record import foxglove as fox
from armbench.record import schemas
from armbench.record.jsonenc import dumps

_EMPTY: Mapping[str, Any] = MappingProxyType({})


def _ns(t: float) -> int:
    """Returns a simulation time in s as integer ns (the recorder's rounding)."""
    return int(round(t * 1e9))


def _floats(value: Any) -> float | list[float]:
    """Returns a scalar as a float and a vector as a list of floats (booleans and integers as floats)."""
    array = np.asarray(value, dtype=np.float64)
    return float(array) if array.ndim == 0 else array.tolist()


class _Subscriptions(ServerListener):
    """Tracks which channels the clients subscribe to (called from the server's thread)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.subscribed: set[tuple[int, int]] = set()  # (client id, channel id)
        self.changed_at = 0.0
        self.scene_wanted = False
        self.any = threading.Event()

    def on_subscribe(self, client, channel) -> None:
        """Records the subscription; a new /scene subscriber gets the geometry again."""
        with self._lock:
            self.subscribed.add((client.id, channel.id))
            self.changed_at = time.monotonic()
            self.scene_wanted |= channel.topic == schemas.TOPIC_SCENE
        self.any.set()

    def on_unsubscribe(self, client, channel) -> None:
        """Forgets the subscription."""
        with self._lock:
            self.subscribed.discard((client.id, channel.id))

    def channels(self) -> set[int]:
        """Returns the ids of the channels some client subscribes to."""
        with self._lock:
            return {channel for _, channel in self.subscribed}

    def take_scene_request(self) -> bool:
        """Returns True once after a client subscribed to /scene."""
        with self._lock:
            wanted, self.scene_wanted = self.scene_wanted, False
            return wanted


class LiveStream:
    """Serves a run's topics on a Foxglove WebSocket while it runs; use like a Recorder.

    Args:
        model: the plant's model; its bodies and geoms give ``/tf`` and ``/scene``.
        host: the address to listen on (the default serves this machine only).
        port: the TCP port (0: any free one, see ``port``).
        realtime: hold the run back to the wall clock (1 simulated s per s).
        tf_period: simulation time between two ``/tf`` messages, s, as in the log.
        wait_for_client: how long the first step waits for a client, s (``math.inf``: until one comes; 0: not).
        settle: how long a client's subscriptions may take to settle once it subscribed to one channel, s.
        linger: how long ``close`` leaves the server up to send what it has queued, s.
        message_backlog: messages queued per client before the oldest is dropped.

    Raises:
        OSError: when the server cannot listen on host:port (the message names them).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        host: str = "127.0.0.1",
        port: int = 8765,
        realtime: bool = False,
        tf_period: float = 1 / 60,
        wait_for_client: float = math.inf,
        settle: float = 0.5,
        linger: float = 1.0,
        message_backlog: int = 4096,
    ) -> None:
        """Starts the server; the channels come with the first step."""
        if not tf_period >= 0:
            raise ValueError(f"tf_period must be >= 0 s, got {tf_period!r}")
        self._model = model
        self._kin = mujoco.MjData(model)  # body poses from qpos, as the recorder computes them
        self._tf = fox.FrameTransformsEncoder(model)
        self._tf_period_ns = _ns(tf_period)
        self._realtime, self._wait, self._settle, self._linger = realtime, wait_for_client, settle, linger
        self._context = foxglove.Context()
        self._listener = _Subscriptions()
        try:
            self._server = foxglove.start_server(
                name="armbench", host=host, port=port, capabilities=[Capability.Time],
                server_listener=self._listener, context=self._context, message_backlog_size=message_backlog,
            )  # fmt: skip
        except RuntimeError as error:  # the SDK's FoxgloveError
            raise OSError(f"cannot serve Foxglove's WebSocket on {host}:{port}: {error}") from error
        self.host = host
        self._channels: dict[str, foxglove.Channel] = {}
        self._steps = 0
        self._closed = False
        self._next_tf_ns = 0
        self._last: tuple[int, np.ndarray] | None = None  # (t_ns, qpos) of the last step without a /tf
        self._clock: tuple[float, float] | None = None  # (wall, simulation) time of the first step

    @property
    def port(self) -> int:
        """Returns the TCP port the server listens on."""
        return self._server.port

    @property
    def url(self) -> str:
        """Returns the WebSocket URL to open in Foxglove."""
        return f"ws://{self.host}:{self.port}"

    @property
    def steps(self) -> int:
        """Returns the number of steps streamed so far."""
        return self._steps

    def _channel(self, topic: str, schema: dict[str, Any]) -> None:
        """Creates (and so advertises) the topic's channel with the log's schema."""
        encoded = foxglove.Schema(name=schema["title"], encoding="jsonschema", data=dumps(schema).encode())
        self._channels[topic] = foxglove.Channel(topic, schema=encoded, message_encoding="json",
                                                 context=self._context)  # fmt: skip

    def _first_step(self, signals: Mapping[str, Any], plant: Mapping[str, Any]) -> None:
        """Advertises the six topics, then waits for a client and its subscriptions (see the module doc)."""
        shapes = [{str(k): (np.shape(v)[0] if np.ndim(v) else None) for k, v in d.items()} for d in (signals, plant)]
        self._channel(schemas.TOPIC_STATE, schemas.joint_state_schema())
        self._channel(schemas.TOPIC_REFERENCE, schemas.reference_schema())
        self._channel(schemas.TOPIC_CONTROLLER, schemas.controller_schema(shapes[0]))
        self._channel(schemas.TOPIC_PLANT, schemas.plant_schema(shapes[1]))
        self._channel(schemas.TOPIC_TF, schemas.frame_transforms_schema())
        self._channel(schemas.TOPIC_SCENE, schemas.scene_update_schema())
        listener = self._listener
        if self._wait > 0 and listener.any.wait(None if math.isinf(self._wait) else self._wait):
            ids = {channel.id() for channel in self._channels.values()}
            while not ids <= listener.channels() and time.monotonic() - listener.changed_at < self._settle:
                time.sleep(0.01)
        listener.take_scene_request()  # the scene goes out now anyway

    def _publish(self, topic: str, message: dict[str, Any] | bytes, t_ns: int) -> None:
        # bytes: already encoded (the /tf encoder's UTF-8 JSON)
        data = message if isinstance(message, bytes) else dumps(message).encode()
        self._channels[topic].log(data, log_time=t_ns)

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
        """Streams one control step (the arguments of ``Recorder.log_step``, same units).

        Raises:
            RuntimeError: when the stream is closed.
        """
        if self._closed:
            raise RuntimeError(f"LiveStream on {self.url} is closed")
        t_ns = _ns(float(t))
        if not self._channels:
            self._first_step(signals, plant)
            self._publish(schemas.TOPIC_SCENE, fox.scene_update(self._model, t_ns), t_ns)
            self._next_tf_ns = t_ns
            self._clock = (time.monotonic(), float(t))
        elif self._listener.take_scene_request():
            self._publish(schemas.TOPIC_SCENE, fox.scene_update(self._model, t_ns), t_ns)
        if self._realtime:
            wall, sim = self._clock
            time.sleep(max(0.0, (float(t) - sim) - (time.monotonic() - wall)))
        publish, f = self._publish, _floats
        publish(schemas.TOPIC_STATE, {"t": float(t), "q": f(q), "qd": f(qd), "tau": f(tau), "qpos": f(qpos),
                                      "qvel": f(qvel)}, t_ns)  # fmt: skip
        publish(schemas.TOPIC_REFERENCE, {"t": float(t), "q_ref": f(q_ref), "qd_ref": f(qd_ref),
                                          "qdd_ref": f(qdd_ref)}, t_ns)  # fmt: skip
        publish(schemas.TOPIC_CONTROLLER, {"t": float(t), **{str(k): f(v) for k, v in signals.items()}}, t_ns)
        publish(schemas.TOPIC_PLANT, {"t": float(t), **{str(k): f(v) for k, v in plant.items()}}, t_ns)
        if t_ns >= self._next_tf_ns:
            self._publish_tf(qpos, t_ns)
            self._next_tf_ns += self._tf_period_ns
            if self._next_tf_ns <= t_ns:  # a jump in time: no burst to catch up (the recorder's rule)
                self._next_tf_ns = t_ns + self._tf_period_ns
            self._last = None
        else:
            self._last = (t_ns, np.array(qpos, dtype=float))
        self._steps += 1

    def _publish_tf(self, qpos: np.ndarray, t_ns: int) -> None:
        """Publishes the body poses at qpos (not when non-finite: Foxglove's schema has no NaN) and the clock."""
        kin = self._kin
        kin.qpos[:] = qpos
        mujoco.mj_kinematics(self._model, kin)
        if self._tf.load(kin.xpos, kin.xquat):
            self._publish(schemas.TOPIC_TF, self._tf.encode(t_ns), t_ns)
        self._server.broadcast_time(t_ns)

    def close(self, *, status: str = "completed", error: str | None = None,
              summary: Mapping[str, Any] | None = None) -> None:
        """Publishes the last step's /tf, lingers so queued messages go out, and stops the server.

        ``status``, ``error`` and ``summary`` are the recorder's; a live view has nowhere to keep them.
        Calling it again does nothing.
        """
        if self._closed:
            return
        self._closed = True
        try:
            if self._last is not None:
                self._publish_tf(self._last[1], self._last[0])
            if self._steps and self._linger > 0:
                time.sleep(self._linger)
        finally:
            self._server.stop()

    @property
    def closed(self) -> bool:
        """Returns True once close() has run."""
        return self._closed
