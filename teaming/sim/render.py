"""Seeing the world from a fixed camera: named camera presets, headless frames, projection.

Frames come from PyBullet's software renderer (``ER_TINY_RENDERER``: CPU only, no
display, no GPU), so a DIRECT client can record a trial anywhere. The same
presets place the GUI's camera (``resetDebugVisualizerCamera`` uses the same
yaw / pitch / distance convention). Writing frames to video files is
``teaming.viewing.video``'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class CameraPreset:
    """A camera orbiting ``target_m`` (world frame) at ``distance_m``, in PyBullet's
    yaw / pitch convention: yaw 0 looks along +y, yaw 90 along -x; pitch < 0 looks down."""

    target_m: tuple[float, float, float]
    distance_m: float
    yaw_deg: float
    pitch_deg: float
    fov_deg: float = 50.0
    """Vertical field of view."""
    near_m: float = 0.05
    far_m: float = 10.0
    gui_distance_m: float | None = None
    """Distance of the GUI's camera (None: ``distance_m``). The GUI's own lens is wider
    (90 degrees vertically), so it stands nearer to frame the scene alike."""

    def __post_init__(self) -> None:
        if len(self.target_m) != 3 or not all(math.isfinite(v) for v in self.target_m):
            raise ValueError(f"CameraPreset.target_m = {self.target_m!r}: expected 3 finite coordinates in m")
        if not (math.isfinite(self.distance_m) and self.distance_m > 0):
            raise ValueError(f"CameraPreset.distance_m = {self.distance_m!r}: expected a length > 0 m")
        if not (math.isfinite(self.pitch_deg) and -90.0 < self.pitch_deg < 90.0):
            raise ValueError(f"CameraPreset.pitch_deg = {self.pitch_deg!r}: expected an angle in (-90, 90) degrees")
        if not math.isfinite(self.yaw_deg):
            raise ValueError(f"CameraPreset.yaw_deg = {self.yaw_deg!r}: expected a finite angle in degrees")
        if not (math.isfinite(self.fov_deg) and 0.0 < self.fov_deg < 180.0):
            raise ValueError(f"CameraPreset.fov_deg = {self.fov_deg!r}: expected an angle in (0, 180) degrees")
        if self.gui_distance_m is not None and not (math.isfinite(self.gui_distance_m) and self.gui_distance_m > 0):
            raise ValueError(f"CameraPreset.gui_distance_m = {self.gui_distance_m!r}: expected a length > 0 m or None")
        if not (0.0 < self.near_m < self.far_m):
            raise ValueError(f"CameraPreset.near_m = {self.near_m!r}, far_m = {self.far_m!r}: "
                             "expected 0 < near_m < far_m")


# World frame (docs/interfaces.md): HERB at the origin, x toward the person, y to the
# robot's left, z up; the table top (z 0.735 m) is centred at x 1.0 m; the boxes'
# tops are at z 0.815 m; the person sits beyond x 1.37 m.
CAMERA_PRESETS: dict[str, CameraPreset] = {
    "side": CameraPreset(target_m=(0.95, 0.0, 0.85), distance_m=2.3, yaw_deg=-25.0, pitch_deg=-28.0,
                         gui_distance_m=1.6),
    "person": CameraPreset(target_m=(0.7, 0.0, 0.9), distance_m=1.7, yaw_deg=90.0, pitch_deg=-30.0,
                           gui_distance_m=1.3),
    "robot": CameraPreset(target_m=(1.1, 0.0, 0.8), distance_m=1.5, yaw_deg=-90.0, pitch_deg=-35.0,
                          gui_distance_m=1.2),
    "top": CameraPreset(target_m=(1.0, 0.0, 0.8), distance_m=2.0, yaw_deg=-90.0, pitch_deg=-89.0,
                        gui_distance_m=1.4),
}
"""Named cameras: "side" (default, the robot's right front, sees robot, boxes and person),
"person" (over the person's shoulder), "robot" (over HERB's shoulders), "top" (from above)."""

DEFAULT_CAMERA = "side"


class Camera:
    """A preset at an image size: view / projection matrices, headless frames, projection of points."""

    def __init__(self, preset: CameraPreset, width_px: int, height_px: int):
        if width_px < 1 or height_px < 1:
            raise ValueError(f"Camera size {width_px} x {height_px}: expected at least 1 x 1 pixels")
        self.preset = preset
        self.width_px = int(width_px)
        self.height_px = int(height_px)
        self.view_matrix = tuple(pybullet.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=list(preset.target_m), distance=preset.distance_m, yaw=preset.yaw_deg,
            pitch=preset.pitch_deg, roll=0.0, upAxisIndex=2))
        self.projection_matrix = tuple(pybullet.computeProjectionMatrixFOV(
            fov=preset.fov_deg, aspect=self.width_px / self.height_px, nearVal=preset.near_m, farVal=preset.far_m))
        # PyBullet's matrices are column-major (OpenGL); these are the usual row-major ones.
        self._view = np.asarray(self.view_matrix, dtype=float).reshape(4, 4).T
        self._projection = np.asarray(self.projection_matrix, dtype=float).reshape(4, 4).T

    @property
    def position_m(self) -> NDArray[np.float64]:
        """The camera's eye in the world frame, (3,) m."""
        return np.linalg.inv(self._view)[:3, 3]

    @property
    def right_axis(self) -> NDArray[np.float64]:
        """Unit vector of the image's x axis (to the right) in the world frame, (3,)."""
        return self._view[0, :3] / np.linalg.norm(self._view[0, :3])

    def project(self, points_m: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Pixel coordinates of world points and whether each lies in front of the camera.

        ``points_m``: (n, 3) or (3,). Returns ``(pixels (n, 2), in_front (n,))``, pixels
        as (x right, y down) from the image's top-left corner, continuous: pixel
        (i, j) covers [i, i+1) x [j, j+1).
        """
        points = np.atleast_2d(np.asarray(points_m, dtype=float))
        homogeneous = np.c_[points, np.ones(len(points))]
        clip = homogeneous @ (self._projection @ self._view).T
        w = clip[:, 3]
        in_front = w > 1e-9
        safe_w = np.where(in_front, w, 1.0)
        ndc = clip[:, :2] / safe_w[:, None]
        pixels = np.c_[(ndc[:, 0] + 1.0) * 0.5 * self.width_px, (1.0 - ndc[:, 1]) * 0.5 * self.height_px]
        return pixels, in_front

    def pixel_radius(self, centre_m: ArrayLike, radius_m: float) -> float:
        """On-screen radius in pixels of a sphere of ``radius_m`` at ``centre_m`` (3,)."""
        centre = np.asarray(centre_m, dtype=float)
        pixels, _ = self.project(np.stack([centre, centre + radius_m * self.right_axis]))
        return float(np.linalg.norm(pixels[1] - pixels[0]))

    def render(self, client: int) -> NDArray[np.uint8]:
        """One frame of the world of PyBullet client ``client``, (height_px, width_px, 3) RGB uint8.

        Uses the CPU renderer, so it needs no display (DIRECT clients included).
        """
        _, _, rgba, _, _ = pybullet.getCameraImage(
            self.width_px, self.height_px, viewMatrix=self.view_matrix, projectionMatrix=self.projection_matrix,
            renderer=pybullet.ER_TINY_RENDERER, flags=pybullet.ER_NO_SEGMENTATION_MASK,
            physicsClientId=client)
        image = np.asarray(rgba, dtype=np.uint8).reshape(self.height_px, self.width_px, 4)
        return np.ascontiguousarray(image[:, :, :3])



def place_gui_camera(preset: CameraPreset, client: int) -> None:
    """Point the GUI camera of PyBullet client ``client`` like ``preset``, from ``gui_distance_m``.

    The GUI keeps its own lens and window size; the mouse moves the camera afterwards.
    """
    distance_m = preset.distance_m if preset.gui_distance_m is None else preset.gui_distance_m
    pybullet.resetDebugVisualizerCamera(cameraDistance=distance_m, cameraYaw=preset.yaw_deg,
                                        cameraPitch=preset.pitch_deg, cameraTargetPosition=list(preset.target_m),
                                        physicsClientId=client)
