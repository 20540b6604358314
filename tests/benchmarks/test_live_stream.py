"""Live streaming: `armbench run --live` serves the log's topics over Foxglove's WebSocket protocol.

A WebSocket client on localhost (the `websockets` package) speaks the protocol as the Foxglove app does:
it reads the advertisements, subscribes to every channel and decodes the binary message frames.
"""

import asyncio
import json
import os
import socket
import struct
import subprocess
import sys
import time

import pytest
import websockets

from armbench.benchmarks.episode import RunConfig, run_episode
from armbench.record.fanout import FanOut
from armbench.record.live import LiveStream
from armbench.record.scan import scan_mcap

SUBPROTOCOL = "foxglove.sdk.v1"  # the SDK's server accepts this one (Foxglove's ws-protocol, SDK flavour)
MESSAGE_DATA, TIME = 0x01, 0x02  # server binary opcodes: [1][u32 subscription][u64 log time ns][payload]
TOPICS = {"/armbench/state", "/armbench/reference", "/armbench/controller", "/armbench/plant", "/tf", "/scene"}


async def _receive(url: str, deadline: float) -> dict:
    """Connects (retrying until the server is up), subscribes to every advertised channel, reads to the close."""
    while True:
        try:
            ws = await websockets.connect(url, subprotocols=[SUBPROTOCOL], max_size=None)
            break
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.1)
    channels, messages, clock = {}, [], []
    try:
        async for frame in ws:
            if isinstance(frame, str):
                op = json.loads(frame)
                # A channel created while the client connects can be advertised twice; subscribe once.
                new = [c for c in op.get("channels", ()) if op["op"] == "advertise" and c["id"] not in channels]
                channels.update({c["id"]: c for c in new})
                if new:
                    subscriptions = [{"id": c["id"], "channelId": c["id"]} for c in new]
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
            elif frame[0] == MESSAGE_DATA:
                subscription, log_time = struct.unpack_from("<IQ", frame, 1)
                messages.append((channels[subscription]["topic"], log_time, json.loads(frame[13:])))
            elif frame[0] == TIME:
                clock.append(struct.unpack_from("<Q", frame, 1)[0])
    except websockets.ConnectionClosedError:
        pass  # the server stopped: everything it sent has been read
    return {"channels": list(channels.values()), "messages": messages, "clock": clock}


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _logged(path) -> tuple[list, dict]:
    """Returns the log's (topic, log time, decoded message) in order and its schema per topic."""
    contents = scan_mcap(path)
    topic_of = {cid: c.topic for cid, c in contents.channels.items()}
    schema_of = {c.topic: contents.schemas[c.schema_id] for c in contents.channels.values()}
    messages = [(topic_of[m.channel_id], m.log_time, json.loads(m.data)) for m in contents.messages]
    return messages, schema_of


def test_run_live_streams_the_log_s_topics_and_messages_to_a_websocket_client(tmp_path):
    """`armbench run --live -o` advertises the six topics with the log's schemas and sends every logged message.

    The stream waits for the client before the first step, so nothing is missed: per topic, the messages
    received equal the log's, in order, with the same simulation-time stamps; the server clock is the
    simulation time of the /tf messages.
    """
    port, log = _free_port(), tmp_path / "run.mcap"
    command = [sys.executable, "-m", "armbench.cli", "run", "planar_2r", "-c", "pd_gravity", "-t", "quintic",
               "--duration", "0.1", "--live", "--port", str(port), "-o", str(log)]  # fmt: skip
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env={**os.environ, "MUJOCO_GL": "egl"})  # fmt: skip
    try:
        received = asyncio.run(_receive(f"ws://127.0.0.1:{port}", time.monotonic() + 60))
        out, err = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 0, err
    assert f"streaming on ws://127.0.0.1:{port}" in err
    logged, schema_of = _logged(log)
    assert {c["topic"] for c in received["channels"]} == TOPICS
    for channel in received["channels"]:
        schema = schema_of[channel["topic"]]
        assert (channel["encoding"], channel["schemaEncoding"]) == ("json", "jsonschema")
        assert channel["schemaName"] == schema.name
        assert json.loads(channel["schema"]) == json.loads(schema.data)
    for topic in TOPICS:
        expected = [(t, m) for name, t, m in logged if name == topic]
        got = [(t, m) for name, t, m in received["messages"] if name == topic]
        assert got == expected, topic
    assert len([m for m in logged if m[0] == "/armbench/state"]) == 100  # 0.1 s at 1 kHz
    tf_times = [t for name, t, _ in logged if name == "/tf"]
    assert received["clock"] == tf_times


def test_realtime_holds_the_run_to_the_wall_clock():
    """With realtime a 0.3 s episode takes at least 0.3 s of wall time (the stream sleeps; no client needed)."""
    config = RunConfig(robot="planar_2r", controller="pd", duration=0.3)
    stream = []

    def open_stream(env):
        stream.append(LiveStream(env.model, port=0, realtime=True, wait_for_client=0, linger=0))
        return stream[0]

    start = time.monotonic()
    result = run_episode(config, sinks=[open_stream])
    elapsed = time.monotonic() - start
    assert result.steps == 300 and stream[0].closed and stream[0].steps == 300
    assert elapsed >= 0.3 - 1e-3  # simulated time 0 to 0.299 s is paced; a lower bound cannot flake


class _Sink:
    def __init__(self, fail: bool):
        self.fail, self.closed, self.steps = fail, None, 0

    def log_step(self, *args, **kwargs):
        self.steps += 1

    def close(self, **kwargs):
        self.closed = kwargs
        if self.fail:
            raise OSError("disk full")


def test_fan_out_feeds_every_sink_and_closes_them_all_when_one_fails():
    """A failing close does not leave the other sinks open; its error is raised after they closed."""
    first, second = _Sink(fail=True), _Sink(fail=False)
    sinks = FanOut(first, second)
    sinks.log_step(0.0, [0.0], [0.0], q=[0.0])
    with pytest.raises(OSError, match="disk full"):
        sinks.close(status="interrupted", error="KeyboardInterrupt")
    assert first.steps == second.steps == 1
    assert second.closed == {"status": "interrupted", "error": "KeyboardInterrupt"}


def test_a_busy_port_is_a_one_line_error(tmp_path):
    """`--live` on a port in use fails with exit 2 and one line naming the port, not a traceback."""
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        result = subprocess.run(
            [sys.executable, "-m", "armbench.cli", "run", "planar_2r", "-c", "pd", "--duration", "0.01", "--live",
             "--port", str(port)], capture_output=True, text=True, timeout=60, env={**os.environ, "MUJOCO_GL": "egl"},
        )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and f"127.0.0.1:{port}" in result.stderr, result.stderr
