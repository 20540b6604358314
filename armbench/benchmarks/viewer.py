"""The interactive viewer: a controller drives the robot in MuJoCo's viewer, through the one episode loop.

``armbench view ROBOT -c LAW -t TASK`` opens MuJoCo's own viewer (``mujoco.viewer.launch_passive``) on the
env's plant. The viewer is *passive*: it draws and takes input, while this module owns the loop and steps
``ClosedLoop`` (the loop of ``armbench run`` and the benchmarks) in real time, a frame's worth of control
steps before each ``sync``. dm_control's viewer was the other candidate; it owns the loop itself and calls a
policy on a ``dm_control`` Physics, which would have put a second episode loop beside ``ClosedLoop``.

- The reference is a translucent green ghost of the robot at q_ref (closed chains: with their loops
  closed), drawn through the viewer's ``user_scn``.
- Space pauses and resumes (the viewer's own Pause button is disabled in passive mode).
- Backspace restarts the episode with a fresh controller and ``env.reset(seed)``; so does the viewer's
  Reset button, which zeroes the plant's data: the loop sees simulation time going back.
- At the end of the episode the last state stays on screen until a restart or until the window closes.
"""

from __future__ import annotations

import os
import threading
import time
import warnings
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from armbench.benchmarks.episode import RunConfig, controller_model_for, make_env
from armbench.benchmarks.loop import ClosedLoop
from armbench.controllers import make_controller
from armbench.dynamics import LoopClosureError, close_loops

FRAME_PERIOD = 1 / 60  # s of wall time between two drawn frames
_WINDOW_CLOSE_TIMEOUT = 10.0  # s to wait for the viewer window's thread to finish after it closed
KEY_SPACE, KEY_BACKSPACE = 32, 259  # GLFW key codes, as the viewer's key_callback receives them
GHOST_RGBA = (0.2, 0.85, 0.3, 0.35)  # the reference: translucent green


class NoDisplayError(ValueError):
    """No window can be opened: no display, or GLFW cannot use it."""


def check_display() -> None:
    """Raises NoDisplayError, with what to do, when no window can be opened here."""
    display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    if not display:
        raise NoDisplayError(
            "armbench view needs a display and $DISPLAY is not set; run it on a desktop, or under a virtual "
            "one: xvfb-run -s '-screen 0 1280x800x24' armbench view ..."
        )
    import glfw

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # glfw warns before init() returns False; the error below says it
        ok = glfw.init()
    if not ok:
        raise NoDisplayError(f"armbench view cannot open a window on display {display!r} (GLFW could not "
                             "initialise); check that the display is running and reachable")  # fmt: skip
    glfw.terminate()  # the viewer initialises GLFW again in its own thread


class ReferenceGhost:
    """Draws the robot at a reference configuration into a scene, as translucent geoms."""

    def __init__(self, env: Any) -> None:
        """Keeps a private MjData of the plant for the ghost's kinematics."""
        self.env = env
        self.data = mujoco.MjData(env.model)
        self.option = mujoco.MjvOption()
        self.perturb = mujoco.MjvPerturb()

    def draw(self, scene: mujoco.MjvScene, q_ref: np.ndarray) -> None:
        """Replaces the scene's geoms by the robot's moving geoms at q_ref (shape (n,)), in GHOST_RGBA."""
        env, data = self.env, self.data
        qpos = env.data.qpos.copy()
        qpos[env.qpos_index] = q_ref
        if env.model.neq:  # a closed chain: the passive joints follow from closing its loops
            try:
                qpos = close_loops(env.model, env.joint_names, q_ref, env.data.qpos)
            except LoopClosureError:
                scene.ngeom = 0  # no ghost where the reference cannot be assembled
                return
        data.qpos[:] = qpos
        mujoco.mj_kinematics(env.model, data)
        scene.ngeom = 0
        mujoco.mjv_addGeoms(env.model, data, self.option, self.perturb, mujoco.mjtCatBit.mjCAT_DYNAMIC, scene)
        for i in range(scene.ngeom):
            scene.geoms[i].rgba[:] = GHOST_RGBA


class ViewerSession:
    """One viewer window driving episodes of a configuration; ``frame`` is called once per drawn frame.

    Args:
        config: the episode (robot, controller, task, scenario, seed, gains, ...).
        handle: the viewer (``mujoco.viewer.Handle``) showing ``env.model`` and ``env.data``, or None before
            ``attach``.
        report: where the one-line status messages go (episode start, end, pause).
    """

    def __init__(self, config: RunConfig, report: Callable[[str], None] = print) -> None:
        """Builds the env and the controller's model; ``attach`` a viewer, then call ``frame``."""
        self.config = config
        self.env = make_env(config)
        self.model = controller_model_for(self.env, config)
        self.report = report
        self.ghost = ReferenceGhost(self.env)
        self.handle: Any = None
        self.episodes = 0
        self._pause_requested = False  # toggled by Space
        self._restart_requested = False  # set by Backspace
        self.restart()

    def attach(self, handle: Any) -> None:
        """Keeps the viewer to draw into."""
        self.handle = handle

    def restart(self) -> None:
        """Starts the episode again with a fresh controller (adaptive estimates, integrators reset)."""
        config = self.config
        controller = make_controller(config.controller, self.env, config.gains, model=self.model)
        self.loop = ClosedLoop(self.env, controller)
        self.loop.reset(seed=config.seed)
        self.episodes += 1
        self._clock: float | None = None  # wall time at which the simulation time was 0
        self._paused = self._pause_requested = False
        self._ended = False
        self._last_time = float(self.env.data.time)
        self.report(f"episode {self.episodes}: {config.robot} / {config.controller} / {config.task} / "
                    f"{config.scenario}, {self.env.duration:g} s (Space pauses, Backspace restarts)")  # fmt: skip

    def key(self, keycode: int) -> None:
        """Handles a key pressed in the viewer (called from the viewer's thread): Space and Backspace."""
        if keycode == KEY_SPACE:
            self._pause_requested = not self._pause_requested
        elif keycode == KEY_BACKSPACE:
            self._restart_requested = True

    def frame(self, now: float) -> None:
        """Steps the loop up to real time ``now`` (s, monotonic), draws the ghost and syncs the viewer."""
        # The viewer's thread renders model, data and the user scene: they change only under its lock (sync
        # takes the lock itself, so it comes after). Stepping without it crashed the window now and then.
        with self.handle.lock():
            self._advance(now)
        self.handle.sync()

    def _advance(self, now: float) -> None:
        """Steps the loop up to real time ``now`` and draws the ghost (the caller holds the viewer's lock)."""
        env, loop = self.env, self.loop
        if self._restart_requested or float(env.data.time) < self._last_time:  # time going back: Reset button
            self._restart_requested = False
            self.restart()
            env, loop = self.env, self.loop
        paused = self._pause_requested
        if paused != self._paused:
            self._paused = paused
            self.report(f"{'paused' if paused else 'resumed'} at t = {env.data.time:.3f} s")
        if self._clock is None or paused:
            self._clock = now - float(env.data.time)  # real time resumes from the current state
        else:
            target = now - self._clock
            while not loop.done and float(env.data.time) + 0.5 * env.control_period < target:
                loop.step()
        if loop.done and not self._ended:
            self._ended = True
            error = float(np.abs(loop.history.q_ref[loop.steps - 1] - loop.history.q[loop.steps - 1]).max())
            reason = f" ({loop.reason})" if loop.diverged else ""
            self.report(f"episode {self.episodes} over at t = {env.data.time:.3f} s{reason}: final max |e| = "
                        f"{error:.3g}; Backspace restarts, closing the window quits")  # fmt: skip
        self.ghost.draw(self.handle.user_scn, loop.obs["q_ref"])
        self._last_time = float(env.data.time)  # before sync: the viewer's Reset acts inside it

    def close(self) -> None:
        """Closes the env."""
        self.env.close()


def view(config: RunConfig, launch: Callable[..., Any] | None = None, report: Callable[[str], None] = print) -> int:
    """Opens the viewer and drives episodes of config until the window is closed; returns the episode count.

    Args:
        config: the episode to show.
        launch: ``mujoco.viewer.launch_passive`` (None), or a stand-in with its signature (tests).
        report: where status lines go.

    Raises:
        ValueError: for a bad robot, law, task, scenario, gain or task parameter (the episode is built first,
            so a wrong input is reported as such, with or without a display).
        NoDisplayError: when no window can be opened.
    """
    session = ViewerSession(config, report)
    if launch is None:
        try:
            check_display()
        except NoDisplayError:
            session.close()
            raise
        import mujoco.viewer

        launch = mujoco.viewer.launch_passive
    threads_before = set(threading.enumerate())
    handle = launch(session.env.model, session.env.data, key_callback=session.key, show_left_ui=True,
                    show_right_ui=False)  # fmt: skip
    with handle.lock():
        mujoco.mjv_defaultFreeCamera(session.env.model, handle.cam)  # the whole robot in view
    session.attach(handle)
    try:
        while handle.is_running():
            start = time.monotonic()
            session.frame(start)
            time.sleep(max(0.0, FRAME_PERIOD - (time.monotonic() - start)))
    finally:
        handle.close()
        # The window's (daemon) thread destroys the GL context after is_running() turns False; exiting while
        # it does races glfw.terminate at interpreter exit and crashed now and then (SIGSEGV). Wait for it.
        for thread in set(threading.enumerate()) - threads_before:
            thread.join(timeout=_WINDOW_CLOSE_TIMEOUT)
        session.close()
    return session.episodes
