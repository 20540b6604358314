"""`armbench view`: MuJoCo's passive viewer stepping ClosedLoop, the reference ghost, pause and restart.

The window test runs the real command on a virtual X display (Debian's `xvfb`), reads the drawn frame from
the framebuffer Xvfb keeps in a file (`-fbdir`, XWD format) and presses keys with `xdotool`.
"""

import contextlib
import os
import queue
import shutil
import struct
import subprocess
import sys
import threading
import time

import mujoco
import numpy as np
import pytest

from armbench.benchmarks.episode import RunConfig
from armbench.benchmarks.viewer import GHOST_RGBA, KEY_BACKSPACE, KEY_SPACE, ViewerSession

TIMEOUT = 30.0  # s to wait for any one thing the window test expects (it takes ~6 s in all)


class _FakeHandle:
    """Stands in for mujoco.viewer.Handle: a real user scene, a sync counter and an optional Reset press."""

    def __init__(self, model):
        self.user_scn = mujoco.MjvScene(model, 2000)
        self.syncs = 0
        self.reset_data = None  # an MjData the viewer's Reset button zeroes at the next sync

    def lock(self):
        return contextlib.nullcontext()

    def sync(self):
        self.syncs += 1
        if self.reset_data is not None:
            mujoco.mj_resetData(self.reset_data.model, self.reset_data)
            self.reset_data = None


def _session(lines, **config):
    session = ViewerSession(RunConfig(robot="planar_2r", controller="pd", task="sinusoid", **config), lines.append)
    session.attach(_FakeHandle(session.env.model))
    return session


def test_a_frame_steps_the_loop_to_real_time_and_draws_the_reference_ghost():
    """After 0.25 s of wall time the loop has taken 250 control steps; the ghost is the robot at q_ref."""
    lines = []
    session = _session(lines, duration=1.0)
    session.frame(100.0)  # the first frame starts the clock
    session.frame(100.25)
    assert session.loop.steps == 250 and session.handle.syncs == 2
    scene, env = session.handle.user_scn, session.env
    # The ghost is every visible geom and site (groups 0-2) of the moving bodies (not welded to the world),
    # each where forward kinematics at q_ref puts it.
    model, data = env.model, mujoco.MjData(env.model)
    data.qpos[env.qpos_index] = session.loop.obs["q_ref"]
    mujoco.mj_kinematics(model, data)
    geoms = (model.body_weldid[model.geom_bodyid] != 0) & (model.geom_group < 3)
    sites = (model.body_weldid[model.site_bodyid] != 0) & (model.site_group < 3)
    expected = np.concatenate([data.geom_xpos[geoms], data.site_xpos[sites]])
    drawn = np.array([scene.geoms[i].pos for i in range(scene.ngeom)])
    assert len(drawn) == len(expected) > 0
    np.testing.assert_allclose(sorted(drawn.tolist()), sorted(expected.tolist()), atol=1e-6)
    for i in range(scene.ngeom):
        np.testing.assert_allclose(scene.geoms[i].rgba, GHOST_RGBA, rtol=1e-6)


def test_space_pauses_and_resumes_without_losing_simulated_time():
    """While paused no step is taken; on resume the run continues from where it stopped, in real time."""
    lines = []
    session = _session(lines, duration=1.0)
    session.frame(0.0)
    session.frame(0.1)
    session.key(KEY_SPACE)
    session.frame(0.2)
    steps = session.loop.steps
    session.frame(5.0)
    assert session.loop.steps == steps == 100
    session.key(KEY_SPACE)
    session.frame(5.0)
    session.frame(5.05)
    assert session.loop.steps == 150
    assert lines[1:] == ["paused at t = 0.100 s", "resumed at t = 0.100 s"]


def test_backspace_and_the_viewer_s_reset_button_restart_the_episode_with_a_fresh_controller():
    """Both restarts begin a new episode at the task's start with a new controller (its state cleared)."""
    lines = []
    session = _session(lines, duration=1.0, initial_noise=0.02)
    session.frame(0.0)
    session.frame(0.3)
    first_controller, start = session.loop.controller, session.loop.history.q[0].copy()
    session.key(KEY_BACKSPACE)
    session.frame(0.4)
    session.frame(0.41)
    assert session.episodes == 2 and session.loop.controller is not first_controller
    np.testing.assert_array_equal(session.loop.history.q[0], start)  # same seed: same perturbed start
    session.frame(0.5)
    session.handle.reset_data = session.env.data  # the Reset button: data zeroed during the next sync
    session.frame(0.6)
    session.frame(0.7)
    session.frame(0.8)
    assert session.episodes == 3 and session.loop.steps == 100
    assert lines[-1].startswith("episode 3:")


def test_the_end_of_the_episode_holds_the_last_state_and_says_so():
    """Past the duration no step is taken and one line reports the end and the final error."""
    lines = []
    session = _session(lines, duration=0.1)
    session.frame(0.0)
    session.frame(1.0)
    session.frame(2.0)
    assert session.loop.done and session.loop.steps == 100
    (over,) = [line for line in lines if "over" in line]
    assert over.startswith("episode 1 over at t = 0.100 s: final max |e| = ")


def test_view_without_a_display_says_so_in_one_line():
    """Without $DISPLAY the command exits 2 with one line that says so and how to get a virtual display."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "armbench.cli", "view", "planar_2r", "-c", "pd"],
                            capture_output=True, text=True, timeout=60, env=env)  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "needs a display" in result.stderr and "xvfb-run" in result.stderr


def test_view_names_a_wrong_input_before_it_looks_for_a_display():
    """A misspelt robot is the error to report, display or not (the episode is built before the window)."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "armbench.cli", "view", "puma", "-c", "pd"],
                            capture_output=True, text=True, timeout=60, env=env)  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "unknown robot 'puma'" in result.stderr


def _read_xwd(path) -> np.ndarray:
    """Returns the RGB image (H, W, 3) of an XWD file with 32 bits per pixel (Xvfb's -fbdir screen)."""
    raw = path.read_bytes()
    header = struct.unpack(">25I", raw[:100])  # XWDFileHeader: 25 big-endian CARD32
    header_size, byte_order, bits_per_pixel, bytes_per_line = header[0], header[7], header[11], header[12]
    width, height, ncolors = header[4], header[5], header[19]
    assert bits_per_pixel == 32, bits_per_pixel
    offset = header_size + 12 * ncolors  # then the XWDColor table, then the pixels
    rows = np.frombuffer(raw, np.uint8, count=height * bytes_per_line, offset=offset).reshape(height, -1)
    pixels = rows[:, : 4 * width].reshape(height, width, 4)
    return pixels[..., [2, 1, 0]] if byte_order == 0 else pixels[..., [1, 2, 3]]  # LSBFirst: B G R x


def _ghost_pixels(image: np.ndarray) -> int:
    """Returns the number of pixels in the ghost's green (green well above red and blue)."""
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return int(np.count_nonzero((g > r + 60) & (g > b + 60)))


def _tools_or_skip() -> None:
    missing = [tool for tool in ("Xvfb", "xdotool") if shutil.which(tool) is None]
    if missing:
        reason = f"{' and '.join(missing)} not installed (Debian: apt-get install -y xvfb xdotool)"
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the viewer test: {reason}")
        pytest.skip(reason)


def _wait_for(predicate, what: str):
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        value = predicate()
        if value is not None and value is not False:
            return value
        time.sleep(0.1)
    pytest.fail(f"timed out waiting for {what}")


def test_view_draws_the_robot_and_its_ghost_under_xvfb_and_answers_space_backspace_and_quit(tmp_path):
    """A real window on Xvfb: the frame shows the ghost, Space pauses, Backspace restarts, Ctrl+Q quits (exit 0)."""
    _tools_or_skip()
    read_end, write_end = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0", "800x600x24", "-fbdir",
                             str(tmp_path), "-nolisten", "tcp", "-br"], pass_fds=[write_end],
                            stderr=subprocess.DEVNULL)  # fmt: skip
    os.close(write_end)
    viewer = None
    try:
        with os.fdopen(read_end) as pipe:
            display = f":{pipe.readline().strip()}"  # Xvfb writes its display number once it is ready
        env = {**os.environ, "DISPLAY": display, "PYTHONFAULTHANDLER": "1"}  # a crash prints its stacks
        viewer = subprocess.Popen(
            [sys.executable, "-m", "armbench.cli", "view", "planar_2r", "-c", "pd", "-t", "sinusoid",
             "--duration", "60"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
        )  # fmt: skip
        lines: queue.Queue = queue.Queue()
        threading.Thread(target=lambda: [lines.put(line) for line in viewer.stdout], daemon=True).start()
        seen: list[str] = []

        def line_with(text):
            while not lines.empty():
                seen.append(lines.get())
            return any(text in line for line in seen)

        _wait_for(lambda: line_with("episode 1:"), "the first episode")
        screen = tmp_path / "Xvfb_screen0"
        image = _wait_for(lambda: (lambda im: im if _ghost_pixels(im) > 200 else None)(_read_xwd(screen)),
                          "a frame with the reference ghost")  # fmt: skip
        assert len(np.unique(image.reshape(-1, 3), axis=0)) > 100  # a rendered scene, not a blank window

        def press(*keys):
            subprocess.run(["xdotool", "mousemove", "400", "300", "key", *keys], env=env, check=True, timeout=10)

        press("space")
        _wait_for(lambda: line_with("paused at t ="), "the pause")
        press("space")
        _wait_for(lambda: line_with("resumed at t ="), "the resume")
        press("BackSpace")
        _wait_for(lambda: line_with("episode 2:"), "the restart")
        press("ctrl+q")
        status = viewer.wait(timeout=TIMEOUT)
        time.sleep(0.2)  # the reader thread takes the last lines
        line_with("")
        assert status == 0, "".join(seen)
    finally:
        if viewer is not None and viewer.poll() is None:
            viewer.kill()
        xvfb.terminate()
        xvfb.wait(timeout=10)
