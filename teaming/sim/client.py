"""A new PyBullet client: DIRECT, or the GUI where a display can be opened (else one clean error)."""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

import pybullet


class GuiUnavailableError(RuntimeError):
    """The PyBullet GUI cannot open here (no display); ``str(error)`` is one line to print."""


def connect(gui: bool) -> int:
    """A new PyBullet client id: DIRECT, or the GUI if a display can be opened."""
    if not gui:
        return pybullet.connect(pybullet.DIRECT)
    problem = _display_problem()
    if problem is not None:
        raise GuiUnavailableError(f"cannot open the PyBullet GUI: {problem}; run without the GUI")
    client = pybullet.connect(pybullet.GUI)
    if client < 0:
        raise GuiUnavailableError("cannot open the PyBullet GUI: pybullet.connect(GUI) failed "
                                  "(is another GUI window open?); run without the GUI")
    return client


def _display_problem() -> str | None:
    """Why a GUI window cannot open here, or None. On Linux PyBullet's GUI needs an X
    display and exits the whole process without one, so open one first to find out."""
    if not sys.platform.startswith("linux"):
        return None
    if not os.environ.get("DISPLAY"):
        return "no X display (DISPLAY is not set)"
    library = ctypes.util.find_library("X11")
    if library is None:
        return "no X11 library (libX11) found"
    x11 = ctypes.cdll.LoadLibrary(library)
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    display = x11.XOpenDisplay(None)
    if not display:
        return f"cannot connect to X display {os.environ['DISPLAY']!r}"
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    x11.XCloseDisplay(display)
    return None
