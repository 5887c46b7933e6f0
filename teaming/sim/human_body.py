"""The participant's body in the world: a seated torso and right arm that follow the hand.

The participant model (``teaming.human``) decides where the hand goes; this file puts
the body there, kinematically (base and joints reset, no physics): the seated trunk
leans toward targets beyond a comfortable reach, and a closed-form two-link IK places
the elbow. Lengths are 50th-percentile adult male (FACTS.md). The body's collision
shapes exist only for proximity (FCL): in PyBullet it collides with nothing.
The body is placed every control tick, so its geometry works on plain floats
(numpy costs about a microsecond per operation on a 3-vector).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import ArrayLike, NDArray

from teaming.assets import urdf_path
from teaming.schema import Range, check_fields, param

# --- dimensions (FACTS.md, 50th-percentile men) -----------------------------------------------

UPPER_ARM_LENGTH_M = 0.365          # shoulder-elbow
FOREARM_LENGTH_M = 0.29             # elbow-wrist: elbow-fingertip 0.475 minus the hand
HAND_LENGTH_M = 0.185               # wrist-fingertip
HAND_BREADTH_M = 0.085
HAND_THICKNESS_M = 0.03             # [prior]
UPPER_ARM_RADIUS_M = 0.05           # [prior] capsule radii
FOREARM_RADIUS_M = 0.04
SHOULDER_BREADTH_M = 0.40           # biacromial
TORSO_DEPTH_M = 0.22                # [prior]
TORSO_HEIGHT_M = 0.55               # shoulder line down to near the seat (sitting shoulder height 0.595)
SITTING_SHOULDER_HEIGHT_M = 0.595   # above the seat: the trunk's lean radius
HEAD_RADIUS_M = 0.10                # [prior]
HEAD_ABOVE_SHOULDERS_M = 0.22       # shoulder line to the head's centre [prior]
HAND_POINT_FROM_WRIST_M = HAND_LENGTH_M / 2   # "the hand" = the middle of the hand (the grip)
FOREARM_TO_HAND_POINT_M = FOREARM_LENGTH_M + HAND_POINT_FROM_WRIST_M
ARM_REACH_M = UPPER_ARM_LENGTH_M + FOREARM_TO_HAND_POINT_M      # shoulder to hand, arm straight

# --- names in urdf/human_arm.urdf (tools/make_urdf.py writes them from here) ---------------------

BASE_LINK = "human_torso"           # its frame: at the right shoulder, x forward, y to the left, z up
HEAD_LINK = "human_head"
UPPER_ARM_LINK = "human_upper_arm"  # its frame: at the shoulder, x along the arm, z the elbow axis
FOREARM_LINK = "human_forearm"      # its frame: at the elbow, x along the forearm
HAND_LINK = "human_hand"            # its frame: at the hand point, x along the hand, z across the palm
ARM_JOINTS = ("human_shoulder_pitch", "human_shoulder_yaw", "human_shoulder_roll", "human_elbow")
SHOULDER_LINKS = ("human_shoulder_pitch_link", "human_shoulder_yaw_link")  # between the shoulder joints

_UPRIGHT_YAW_RAD = math.pi          # the person faces -x (their right is +y)
_ELBOW_DIRECTION = (0.0, 0.4 / math.hypot(0.4, 1.0), -1.0 / math.hypot(0.4, 1.0))   # down and out to their right

_POINT = Range(unit="m", what="a coordinate")


@dataclass(frozen=True)
class HumanBodyConfig:
    """Where the participant sits and how far they lean.

    ``shoulder_position_m``: the right shoulder when sitting upright, world frame: 0.25 m
    behind the table's far edge (x = 1.37), 0.20 m right of the table's centre line (half
    the shoulder breadth), seat 0.46 m + sitting shoulder height 0.595 m up.
    ``comfortable_reach_m``: the trunk stays upright while the hand is within this of
    the shoulder (functional reach is 0.665 m); beyond it the trunk leans, pivoting at
    the seat under the shoulder, just enough to bring the hand back to this distance,
    but no more than ``max_lean_rad`` from upright in any direction (0.7 rad: the
    shoulder then moves up to 0.38 m over the table and drops 0.14 m). Farther targets
    get the arm stretched toward them, the hand as far as it goes.
    ``rest_hand_position_m``: the relaxed hand, on the table's far edge in front of the
    right shoulder, just above the top.
    """

    shoulder_position_m: tuple[float, float, float] = param((1.62, 0.20, 1.055), _POINT)
    comfortable_reach_m: float = param(0.55, Range(0.2, ARM_REACH_M, "m", "a length", open_high=True))
    max_lean_rad: float = param(0.7, Range(0, 1.2, "rad", "an angle"))
    rest_hand_position_m: tuple[float, float, float] = param((1.36, 0.20, 0.735 + HAND_THICKNESS_M / 2 + 0.01), _POINT)

    def __post_init__(self) -> None:
        check_fields(self)
        name = type(self).__name__
        for field in ("shoulder_position_m", "rest_hand_position_m"):
            if len(getattr(self, field)) != 3:
                raise ValueError(f"{name}.{field} = {list(getattr(self, field))}: expected a point (x, y, z) in m")
        rest = np.subtract(self.rest_hand_position_m, self.shoulder_position_m)
        if np.linalg.norm(rest) > self.comfortable_reach_m:
            raise ValueError(f"{name}.rest_hand_position_m = {list(self.rest_hand_position_m)}: expected a "
                             f"point within comfortable_reach_m = {self.comfortable_reach_m} m of the shoulder")


def lean_for(config: HumanBodyConfig, hand_target: ArrayLike) -> tuple[float, NDArray[np.float64]]:
    """``(lean angle rad, lean direction (3,) horizontal unit)`` of the trunk for ``hand_target``
    (3,): 0 while the target is within the comfortable reach of the upright shoulder,
    else the smallest lean (closed form) bringing the shoulder back to that distance,
    capped at ``config.max_lean_rad``."""
    angle, dx, dy = _lean(config, *np.asarray(hand_target, dtype=float).tolist())
    return angle, np.array([dx, dy, 0.0])


def _lean(config: HumanBodyConfig, x: float, y: float, z: float) -> tuple[float, float, float]:
    """``lean_for`` on floats: (angle rad, direction x, direction y)."""
    ux, uy, uz = config.shoulder_position_m
    ox, oy, oz = x - ux, y - uy, z - uz
    horizontal = math.hypot(ox, oy)
    if math.sqrt(ox * ox + oy * oy + oz * oz) <= config.comfortable_reach_m or horizontal < 1e-9:
        return 0.0, 1.0, 0.0
    # Shoulder on a circle of radius L about the seat pivot: L (sin t e + cos t z).
    # |target - shoulder| = r  <=>  a sin t + b cos t = c.
    trunk = SITTING_SHOULDER_HEIGHT_M
    a, b = horizontal, oz + trunk
    radius = math.hypot(a, b)
    c = (radius * radius + trunk * trunk - config.comfortable_reach_m ** 2) / (2 * trunk)
    toward = math.atan2(a, b)
    angle = toward if c >= radius else toward - math.acos(c / radius)
    return min(max(angle, 0.0), config.max_lean_rad), ox / horizontal, oy / horizontal


def reach_shortfall_m(config: HumanBodyConfig, hand_target: ArrayLike) -> float:
    """How far (m) ``hand_target`` (3,) lies beyond the hand's reach at the most helpful
    lean; <= 0 means the body can put the hand there."""
    x, y, z = np.asarray(hand_target, dtype=float).tolist()
    sx, sy, sz = _shoulder_at(config, *_lean(config, x, y, z))
    return math.hypot(x - sx, y - sy, z - sz) - ARM_REACH_M


def _shoulder_at(config: HumanBodyConfig, angle: float, dx: float, dy: float) -> tuple[float, float, float]:
    """The shoulder (m) with the trunk leaning by ``angle`` rad toward the horizontal unit (dx, dy)."""
    ux, uy, uz = config.shoulder_position_m
    s, c = math.sin(angle), math.cos(angle)
    trunk = SITTING_SHOULDER_HEIGHT_M
    return ux + trunk * (s * dx), uy + trunk * (s * dy), (uz - trunk) + trunk * c


class HumanBody:
    """The participant's torso, head and right arm (``urdf/human_arm.urdf``) in ``client``.

    ``set_hand_position(p)`` places the whole body so that the hand is at ``p``;
    ``link_indices`` maps link names to indices (the torso, the base, is -1),
    ``hand_link_indices`` lists the hand's.
    """

    def __init__(self, client: int, config: HumanBodyConfig = HumanBodyConfig()) -> None:
        self.client, self.config = client, config
        self.body_id = pybullet.loadURDF(str(urdf_path("human_arm.urdf")), list(config.shoulder_position_m),
                                         useFixedBase=True, flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
                                         physicsClientId=client)
        self.link_indices: dict[str, int] = {BASE_LINK: -1}
        joints: dict[str, int] = {}
        for index in range(pybullet.getNumJoints(self.body_id, physicsClientId=client)):
            info = pybullet.getJointInfo(self.body_id, index, physicsClientId=client)
            joints[info[1].decode()] = index
            self.link_indices[info[12].decode()] = index
        self._joints = [joints[name] for name in ARM_JOINTS]
        self._zero_velocities = [[0.0] for _ in ARM_JOINTS]
        self.hand_link_index = self.link_indices[HAND_LINK]
        self.hand_link_indices = [self.hand_link_index]
        for link in self.link_indices.values():
            pybullet.setCollisionFilterGroupMask(self.body_id, link, 0, 0, physicsClientId=client)
        # The joints are placed by reset every tick; between resets the motors hold them
        # still against gravity.
        pybullet.setJointMotorControlArray(self.body_id, self._joints, pybullet.VELOCITY_CONTROL,
                                           targetVelocities=[0.0] * 4, forces=[1000.0] * 4,
                                           physicsClientId=client)
        self._upright = pybullet.getQuaternionFromEuler([0.0, 0.0, _UPRIGHT_YAW_RAD], physicsClientId=client)
        # The upright trunk (lean 0, the direction lean_for then gives), computed once.
        self._upright_shoulder = _shoulder_at(config, 0.0, 1.0, 0.0)
        self._upright_torso = pybullet.getMatrixFromQuaternion(self._upright, physicsClientId=client)
        self.rest_hand_position = np.asarray(config.rest_hand_position_m, dtype=float)
        self.set_hand_position(self.rest_hand_position)

    def set_hand_position(self, p: ArrayLike) -> NDArray[np.float64]:
        """Place the body with the hand at ``p`` (3,) m, world frame; returns where the hand
        is (3,): ``p`` itself unless it lies beyond the arm's reach at the largest lean,
        then the point the stretched arm reaches toward it."""
        target = np.asarray(p, dtype=float).tolist()
        angle, dx, dy = _lean(self.config, *target)
        if angle > 0.0:
            shoulder = _shoulder_at(self.config, angle, dx, dy)
            axis = [-dy, dx, 0.0]     # z x direction: tilt toward the target
            lean = pybullet.getQuaternionFromAxisAngle(axis, angle, physicsClientId=self.client)
            orientation = pybullet.multiplyTransforms([0, 0, 0], lean, [0, 0, 0], self._upright,
                                                      physicsClientId=self.client)[1]
            torso = pybullet.getMatrixFromQuaternion(orientation, physicsClientId=self.client)
        else:  # upright: at lean 0 the shoulder and trunk do not depend on the direction
            shoulder, orientation, torso = self._upright_shoulder, self._upright, self._upright_torso
        pybullet.resetBasePositionAndOrientation(self.body_id, shoulder, orientation,
                                                 physicsClientId=self.client)
        angles, hand = _arm_joints(torso, *shoulder, *target)
        pybullet.resetJointStatesMultiDof(self.body_id, self._joints, [[value] for value in angles],
                                          targetVelocities=self._zero_velocities, physicsClientId=self.client)
        return np.array(hand)

    def hand_position(self) -> NDArray[np.float64]:
        """The hand point (middle of the hand) in the world, m, shape (3,)."""
        state = pybullet.getLinkState(self.body_id, self.hand_link_index, computeForwardKinematics=1,
                                      physicsClientId=self.client)
        return np.array(state[4])

    def shoulder_position(self) -> NDArray[np.float64]:
        """The right shoulder (the torso frame's origin) in the world, m, shape (3,)."""
        return np.array(pybullet.getBasePositionAndOrientation(self.body_id, physicsClientId=self.client)[0])


def arm_joint_positions(torso_rotation: ArrayLike, shoulder: Sequence[float], hand_target: Sequence[float]
                        ) -> tuple[list[float], tuple[float, float, float]]:
    """``(joint positions [pitch, yaw, roll, elbow] rad, hand point (x, y, z) m)`` of the right
    arm with the torso's rotation ``torso_rotation`` ((3, 3), or its nine entries row by row
    as ``pybullet.getMatrixFromQuaternion`` gives them) and the shoulder at ``shoulder`` (3,).

    Closed-form two-link IK (wrist straight, forearm and hand one link) in the plane
    through shoulder, hand and the natural elbow direction (down and out to the person's
    right); a target out of reach gets the arm stretched toward it, one too near the
    shoulder is pushed out to 0.1 m.
    """
    rotation = np.asarray(torso_rotation, dtype=float).reshape(9).tolist()
    sx, sy, sz = np.asarray(shoulder, dtype=float).tolist()
    tx, ty, tz = np.asarray(hand_target, dtype=float).tolist()
    return _arm_joints(rotation, sx, sy, sz, tx, ty, tz)


def _arm_joints(r: Sequence[float], sx: float, sy: float, sz: float, tx: float, ty: float, tz: float
                ) -> tuple[list[float], tuple[float, float, float]]:
    """``arm_joint_positions`` on floats (``r``: the rotation's nine entries row by row); it runs
    every tick, so the 3-vector algebra is written out."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r
    upper, lower = UPPER_ARM_LENGTH_M, FOREARM_TO_HAND_POINT_M
    ox, oy, oz = tx - sx, ty - sy, tz - sz
    distance = math.hypot(ox, oy, oz)
    if distance > 1e-9:
        ax, ay, az = ox / distance, oy / distance, oz / distance
    else:
        ax, ay, az = r00, r10, r20
    distance = min(max(distance, 0.1), ARM_REACH_M - 1e-9)
    ex, ey, ez = _ELBOW_DIRECTION
    e_along = ex * ax + ey * ay + ez * az
    bx, by, bz = ex - e_along * ax, ey - e_along * ay, ez - e_along * az
    if math.hypot(bx, by, bz) < 1e-6:            # reaching straight along the elbow direction
        bx, by, bz = _cross((ax, ay, az), (r00, r10, r20))
    length = math.hypot(bx, by, bz)
    bx, by, bz = bx / length, by / length, bz / length
    cos_shoulder = (upper * upper + distance * distance - lower * lower) / (2 * upper * distance)
    sin_shoulder = math.sqrt(max(0.0, 1.0 - cos_shoulder * cos_shoulder))
    elbow_x = sx + upper * (cos_shoulder * ax + sin_shoulder * bx)
    elbow_y = sy + upper * (cos_shoulder * ay + sin_shoulder * by)
    elbow_z = sz + upper * (cos_shoulder * az + sin_shoulder * bz)
    hand = (sx + distance * ax, sy + distance * ay, sz + distance * az)
    arm = ((elbow_x - sx) / upper, (elbow_y - sy) / upper, (elbow_z - sz) / upper)
    forearm = ((hand[0] - elbow_x) / lower, (hand[1] - elbow_y) / lower, (hand[2] - elbow_z) / lower)
    nx, ny, nz = _cross((bx, by, bz), (ax, ay, az))
    length = math.hypot(nx, ny, nz)
    nx, ny, nz = nx / length, ny / length, nz / length
    flexion = math.atan2(math.hypot(*_cross(arm, forearm)),
                         arm[0] * forearm[0] + arm[1] * forearm[1] + arm[2] * forearm[2])
    # Shoulder: pitch about the torso's y, yaw about the new z, roll about the arm (x);
    # the arm axis is the frame's x after pitch and yaw, the elbow axis its z after roll.
    # In the torso frame (rotation transposed times the vector):
    arm_x = r00 * arm[0] + r10 * arm[1] + r20 * arm[2]
    arm_y = r01 * arm[0] + r11 * arm[1] + r21 * arm[2]
    arm_z = r02 * arm[0] + r12 * arm[1] + r22 * arm[2]
    axis_x = r00 * nx + r10 * ny + r20 * nz
    axis_y = r01 * nx + r11 * ny + r21 * nz
    axis_z = r02 * nx + r12 * ny + r22 * nz
    yaw = math.asin(max(-1.0, min(1.0, arm_y)))
    pitch = math.atan2(-arm_z, arm_x)
    sin_pitch, cos_pitch, sin_yaw = math.sin(pitch), math.cos(pitch), math.sin(yaw)
    # the elbow axis against z after the pitch (sin p, 0, cos p) and y after the pitch and
    # yaw (-sin y cos p, cos y, sin y sin p)
    along_z = axis_x * sin_pitch + axis_y * 0.0 + axis_z * cos_pitch
    along_y = axis_x * (-sin_yaw * cos_pitch) + axis_y * math.cos(yaw) + axis_z * (sin_yaw * sin_pitch)
    roll = math.atan2(-along_y, along_z)
    return [pitch, yaw, roll, flexion], hand


def _cross(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """a x b for two 3-vectors."""
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]
