"""How the simulated participant reads the robot: is it at a box, heading into one, closing in on the hand.

``RobotPerception`` holds one person's thresholds (``ParticipantParams``) and the
boxes; the participant asks it every tick. Its answers are about the arms'
motion alone, never the robot's bookkeeping. The thresholds and their sources:
docs/participant.md.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from teaming.human.population import ParticipantParams

# The person judges the gap between their hand and the robot's, not between centres:
# the hand point is the middle of a 0.185 m hand (FACTS.md: wrist to fingertip), the
# robot's hand points are the axes of links about 0.04 m in radius (FACTS.md: the
# finger spheres of HERB's planner). Reach clearances are gaps; the retreat distance
# stays centre to centre (a late flinch when the robot's hand is about to touch).
HAND_HALF_LENGTH_M = 0.0925
ROBOT_HAND_RADIUS_M = 0.04
GAP_OFFSET_M = HAND_HALF_LENGTH_M + ROBOT_HAND_RADIUS_M


class RobotPerception:
    """One person's reading of the robot, for the boxes ``box_top_centres`` (n_boxes, 3) m."""

    def __init__(self, params: ParticipantParams, box_top_centres: NDArray[np.float64]) -> None:
        self.params = params
        self.box_top_centres = box_top_centres
        self.n_boxes = len(box_top_centres)
        self._cos_heading = math.cos(math.radians(params.robot_heading_angle_deg))

    def robot_at_boxes(self, tools: NDArray) -> NDArray[np.bool_]:
        """(n_boxes,) bool: some robot tool (rows of ``tools``, (n_arms, 3) m) is at the box:
        within ``robot_near_box_m`` horizontally and below ``robot_over_box_height_m`` above its top."""
        rel = tools[:, None, :] - self.box_top_centres[None, :, :]
        horizontal = np.hypot(rel[..., 0], rel[..., 1])
        near = (horizontal < self.params.robot_near_box_m) & (rel[..., 2] < self.params.robot_over_box_height_m)
        return near.any(axis=0)

    def robot_heading_into_boxes(self, tools: NDArray, velocities: NDArray) -> NDArray[np.bool_]:
        """(n_boxes,) bool: some robot tool within ``robot_heading_radius_m`` of the box's top centre
        moves toward it (faster than ``robot_heading_speed_mps``, within ``robot_heading_angle_deg``)."""
        p = self.params
        speed = np.sqrt((velocities * velocities).sum(axis=1))[:, None]  # (n_arms, 1)
        if not (speed > p.robot_heading_speed_mps).any():
            return np.zeros(self.n_boxes, dtype=bool)
        to_box = self.box_top_centres[None, :, :] - tools[:, None, :]
        distance = np.sqrt((to_box * to_box).sum(axis=2))
        along = (to_box * velocities[:, None, :]).sum(axis=2)
        heading = (distance < p.robot_heading_radius_m) & (speed > p.robot_heading_speed_mps) \
            & (along > self._cos_heading * speed * distance)
        return heading.any(axis=0)

    def threat(self, hand: NDArray, points: NDArray, velocities: NDArray) -> tuple[bool, bool]:
        """(threatened, clear) for the hand at ``hand`` (3,) m: a robot hand point (rows of
        ``points``, moving at ``velocities``) within ``retreat_distance_m`` closes in on the
        hand; every point is past the clear distance or no longer closing in beyond
        ``retreat_distance_m``."""
        p = self.params
        offset = hand - points
        distance = np.sqrt((offset * offset).sum(axis=1))
        if distance.min() >= p.retreat_distance_m + p.retreat_clear_margin_m:
            return False, True
        closing = (velocities * offset).sum(axis=1) / np.maximum(distance, 1e-9)
        approaching = closing > p.retreat_closing_speed_mps
        threatened = bool(((distance < p.retreat_distance_m) & approaching).any())
        clear = bool(((distance >= p.retreat_distance_m + p.retreat_clear_margin_m)
                      | ((distance >= p.retreat_distance_m) & ~approaching)).all())
        return threatened, clear
