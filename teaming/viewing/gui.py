"""Watching a trial in the PyBullet GUI: whether a display is there, pacing to real time, the viewer.

:class:`GuiViewer` is an ``on_tick`` callback: it draws the overlay of
:mod:`teaming.viewing.overlay` as debug items and sleeps so that simulated time
runs ``speed`` times as fast as the wall clock (:class:`Pacer`).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from teaming.viewing.overlay import GuiOverlay, overlay_state
from teaming.viewing.recorder import StopTrial, at_end

if TYPE_CHECKING:
    from teaming.episode import Tick
    from teaming.sim.render import CameraPreset


def display_problem(environ: dict[str, str] | None = None) -> str | None:
    """Why the PyBullet GUI cannot open here, as one line; None if it can (or we cannot tell).

    On Linux the GUI needs an X display: DISPLAY set and an X server answering on it
    (PyBullet itself ends the process when it cannot connect, so ask first).
    """
    environ = os.environ if environ is None else environ
    if not sys.platform.startswith("linux"):
        return None
    display = environ.get("DISPLAY", "")
    hint = "run it under a virtual display (xvfb-run -a python -m teaming.view ...) or record headless with --record trial.mp4"
    if not display:
        return f"no display for the PyBullet GUI (DISPLAY is not set): {hint}"
    name = ctypes.util.find_library("X11")
    if name is None:
        return f"the PyBullet GUI needs libX11, which is not installed: {hint}"
    x11 = ctypes.CDLL(name)
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = x11.XOpenDisplay(display.encode())
    if not handle:
        return f"cannot open the X display DISPLAY={display!r} for the PyBullet GUI: {hint}"
    x11.XCloseDisplay(handle)
    return None


@dataclass
class Pacer:
    """Keeps simulated time ``speed`` times as fast as the wall clock by sleeping.

    ``wait(t_s)`` returns the seconds slept. Ticks are never skipped: after a
    tick that ran late the next ones do not sleep until the schedule is met again.
    """

    speed: float = 1.0
    clock: Callable[[], float] = time.perf_counter
    sleep: Callable[[float], None] = time.sleep
    _start: tuple[float, float] | None = field(default=None, init=False, repr=False)

    def wait(self, t_s: float) -> float:
        """Sleep until the wall clock reaches simulated time ``t_s``; return the seconds slept."""
        now = self.clock()
        if self._start is None:
            self._start = (now, t_s)
            return 0.0
        wall0, t0 = self._start
        ahead = wall0 + (t_s - t0) / self.speed - now
        if ahead > 0:
            self.sleep(ahead)
            return ahead
        return 0.0


class GuiViewer:
    """``on_tick`` callback for the PyBullet GUI: overlay debug items, paced to ``speed`` x real time."""

    def __init__(self, preset: CameraPreset, speed: float, end_s: float, control_dt_s: float,
                 threshold_m: float, title: str = "", hold_s: float = 3.0, pacer: Pacer | None = None):
        self.preset, self.end_s, self.control_dt_s = preset, end_s, control_dt_s
        self.threshold_m, self.title, self.hold_s = threshold_m, title, max(0.0, hold_s)
        self.pacer = pacer or Pacer(speed)
        self.overlay: Any = None
        self.played: tuple[float, float, float, float] | None = None  # first / last (wall s, trial s)

    def achieved_speed(self) -> float:
        """Trial seconds shown per wall-clock second from the first tick to the last (nan before two)."""
        if self.played is None or self.played[2] <= self.played[0]:
            return float("nan")
        wall0, t0, wall1, t1 = self.played
        return (t1 - t0) / (wall1 - wall0)

    def _open(self, client: int) -> None:
        import pybullet

        from teaming.sim.render import place_gui_camera

        pybullet.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 0, physicsClientId=client)
        # Shadows double the GUI's rendering, and every debug call waits for a rendered frame.
        pybullet.configureDebugVisualizer(pybullet.COV_ENABLE_SHADOWS, 0, physicsClientId=client)
        place_gui_camera(self.preset, client)
        self.overlay = GuiOverlay(client, self.title)

    def __call__(self, tick: Tick) -> None:
        client = tick.world.client
        if self.overlay is None:
            self._open(client)
            human = getattr(tick.world, "human", None)
            if human is not None:
                self.overlay.attach_sphere(human.body_id, human.hand_link_index, tick.hand_position)
        self.overlay.update(overlay_state(tick, self.threshold_m))
        self.pacer.wait(float(tick.t_s))
        now = self.pacer.clock()
        first = self.played[:2] if self.played is not None else (now, float(tick.t_s))
        self.played = (*first, now, float(tick.t_s))
        last = at_end(float(tick.t_s), self.end_s)
        if last or tick.task.done:
            self.overlay.flush_all()
            self.pacer.sleep(self.hold_s)
        if last and not tick.task.done:
            raise StopTrial
