"""Frames to video files: MP4 (imageio's ffmpeg), GIF and PNG (Pillow), all the ``video`` extra.

Which frames a recording holds (:func:`frames_due`), which format a path asks
for, whether its packages are installed (one line naming the extra if not), and
:class:`VideoWriter`, which writes under a temporary name and renames on close.
"""

from __future__ import annotations

import importlib.util
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray


def frames_due(t_s: float, fps: float) -> int:
    """Frames of a video at ``fps`` that show instants before ``t_s``: ``ceil(t_s * fps)``.

    Frame j shows the instant j / fps; a recorder that renders whenever this
    count goes up renders the first tick ending after each instant, and a video
    of ``duration_s`` holds ``frames_due(duration_s, fps)`` frames.
    """
    return int(math.ceil(round(t_s * fps, 6)))


VIDEO_SUFFIXES: dict[str, str] = {".mp4": "mp4", ".gif": "gif", ".png": "png"}
"""Output suffix -> format. ``.png`` is one still frame: the last one rendered."""

VIDEO_EXTRA = 'pip install ".[video]"'


class VideoUnavailable(RuntimeError):
    """A package the requested video format needs is missing; ``str()`` is one line for the user."""


def video_format(path: Path) -> str:
    """The format ("mp4", "gif", "png") of an output path; ValueError for another suffix."""
    suffix = Path(path).suffix.lower()
    if suffix not in VIDEO_SUFFIXES:
        raise ValueError(f"{path}: unknown video suffix {suffix or '(none)'!r}: expected one of "
                         f"{', '.join(VIDEO_SUFFIXES)}")
    return VIDEO_SUFFIXES[suffix]


def check_video_support(fmt: str) -> None:
    """VideoUnavailable (naming the extra to install) unless the packages for ``fmt`` are importable."""
    needed = {"mp4": ("imageio", "imageio_ffmpeg", "PIL"), "gif": ("PIL",), "png": ("PIL",)}[fmt]
    missing = [name for name in needed if importlib.util.find_spec(name) is None]
    if missing:
        names = ", ".join({"PIL": "pillow", "imageio_ffmpeg": "imageio-ffmpeg"}.get(m, m) for m in missing)
        hint = " (or record a .gif, which needs only Pillow)" if fmt == "mp4" and "PIL" not in missing else ""
        raise VideoUnavailable(f"writing .{fmt} needs {names}: {VIDEO_EXTRA}{hint}")


def even_size_required(fmt: str) -> bool:
    """Whether ``fmt`` needs even frame sizes (H.264 in yuv420p subsamples colour by 2)."""
    return fmt == "mp4"


class VideoWriter:
    """Frames to a file, written under a temporary name and renamed on :meth:`close`.

    A recording that fails leaves no half-written file behind (:meth:`discard`).
    MP4: H.264 (yuv420p) through imageio's ffmpeg, frames streamed. GIF: Pillow,
    frames held palettised (1 byte a pixel) until close; the GIF format stores
    delays in 1/100 s, so the frame delay is ``round(100 / fps) / 100`` s, and
    Pillow merges identical consecutive frames. PNG: the last frame only.
    """

    def __init__(self, path: Path, fps: float, width_px: int, height_px: int):
        self.path = Path(path)
        self.format = video_format(self.path)
        check_video_support(self.format)
        if even_size_required(self.format) and (width_px % 2 or height_px % 2):
            raise ValueError(f"{self.path}: an MP4 needs an even width and height, got {width_px} x {height_px}")
        self.fps = float(fps)
        self.size = (int(width_px), int(height_px))
        self.n_frames = 0
        self._tmp = self.path.with_name(f".{self.path.stem}.partial{self.path.suffix}")
        self._frames: list[Any] = []
        self._last: NDArray[np.uint8] | None = None
        self._writer: Any = None
        if self.format == "mp4":
            import imageio.v2 as imageio_v2

            self._writer = imageio_v2.get_writer(
                self._tmp, format="FFMPEG", mode="I", fps=self.fps, codec="libx264", pixelformat="yuv420p",
                macro_block_size=2, quality=8, ffmpeg_log_level="error")

    def append(self, frame: NDArray[np.uint8]) -> None:
        """Add one (height_px, width_px, 3) uint8 RGB frame."""
        frame = np.asarray(frame)
        if frame.shape != (self.size[1], self.size[0], 3) or frame.dtype != np.uint8:
            raise ValueError(f"frame of shape {frame.shape} {frame.dtype}: expected "
                             f"({self.size[1]}, {self.size[0]}, 3) uint8")
        if self.format == "mp4":
            self._writer.append_data(frame)
        elif self.format == "gif":
            from PIL import Image

            self._frames.append(Image.fromarray(frame, "RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT))
        else:
            self._last = frame.copy()
        self.n_frames += 1

    def close(self) -> Path:
        """Finish the file and move it to ``path``; return ``path``. ValueError if no frame came."""
        if self.n_frames == 0:
            self.discard()
            raise ValueError(f"{self.path}: no frame was rendered")
        if self.format == "mp4":
            self._writer.close()
            self._writer = None
        elif self.format == "gif":
            first, *rest = self._frames
            first.save(self._tmp, format="GIF", save_all=True, append_images=rest,
                       duration=round(1000.0 / self.fps), loop=0)
            self._frames = []
        else:
            from PIL import Image

            Image.fromarray(self._last, "RGB").save(self._tmp, format="PNG")
        os.replace(self._tmp, self.path)
        return self.path

    def discard(self) -> None:
        """Drop the recording: close the encoder and remove the temporary file."""
        if self._writer is not None:
            try:
                self._writer.close()
            except Exception:  # the encoder may already be broken; the file goes anyway
                pass
            self._writer = None
        self._frames = []
        self._tmp.unlink(missing_ok=True)

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is not None:
            self.discard()
