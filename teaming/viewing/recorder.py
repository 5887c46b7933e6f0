"""Recording a trial headless: an ``on_tick`` callback that renders a frame whenever one is due.

Frame j of a recording at ``fps`` shows the end of the tick during which instant
j / fps falls (:func:`teaming.viewing.video.frames_due`); the overlay of
:mod:`teaming.viewing.overlay` is drawn on each frame with Pillow.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from teaming.viewing.overlay import annotate_frame, overlay_state
from teaming.viewing.video import frames_due

if TYPE_CHECKING:
    from teaming.episode import Tick
    from teaming.sim.render import Camera
    from teaming.viewing.video import VideoWriter


class StopTrial(Exception):
    """Raised from the ``on_tick`` callback to end the trial early (``--max-seconds``)."""


def end_time_s(config: Any, max_seconds: float | None) -> float:
    """Simulated time at which watching ends: ``max_seconds`` or the trial's time limit."""
    limit = float(config.episode.time_limit_s)
    return limit if max_seconds is None else min(limit, max_seconds)


def at_end(t_s: float, end_s: float) -> bool:
    # The first tick ending at or after ``end_s`` is the last one watched.
    return t_s >= end_s - 1e-6


class Recorder:
    """``on_tick`` callback rendering frames headless: one whenever :func:`frames_due` goes up.

    Frame j shows the end of the tick during which instant j / fps falls. It
    stops (StopTrial) at the first tick ending at or after ``end_s``, so a
    recording holds ``ceil(D * fps)`` frames, D = ``end_s`` or the trial's
    duration if shorter; a ``.png`` holds the last frame only.
    """

    def __init__(self, writer: VideoWriter, camera: Camera, fps: float, end_s: float, control_dt_s: float,
                 threshold_m: float, title: str = "", overlay: bool = True, progress: Any = None):
        if fps > 1.0 / control_dt_s + 1e-9:
            raise ValueError(f"--fps {fps:g}: expected at most the control rate {1.0 / control_dt_s:g} Hz")
        self.writer, self.camera, self.fps = writer, camera, fps
        self.end_s, self.control_dt_s, self.threshold_m = end_s, control_dt_s, threshold_m
        self.title, self.overlay, self.progress = title, overlay, progress
        self.still = writer.format == "png"
        self.last_t_s = 0.0

    def frame(self, tick: Tick) -> Any:
        """The frame of ``tick``: the rendered world with the overlay drawn on it."""
        image = self.camera.render(tick.world.client)
        if self.overlay:
            image = annotate_frame(image, overlay_state(tick, self.threshold_m), self.camera, self.title)
        return image

    def __call__(self, tick: Tick) -> None:
        t_s = float(tick.t_s)
        last = at_end(t_s, self.end_s)
        if self.still:
            if last or tick.task.done:
                self.writer.append(self.frame(tick))
        elif self.writer.n_frames < frames_due(min(t_s, self.end_s), self.fps):
            self.writer.append(self.frame(tick))
        if self.progress is not None:
            self.progress.update(t_s - self.last_t_s)
        self.last_t_s = t_s
        if last and not tick.task.done:
            raise StopTrial
