"""The teleoperation world: one of HERB's WAM arms over a table, under 6-DOF twist control.

Paper section "Shared Control Teleoperation": the state is the end-effector pose and
user and robot actions are end-effector velocities. The right WAM arm of
``herb.urdf`` (PyBullet, DIRECT, its own client) is driven kinematically: every
control tick a twist (linear m/s, angular rad/s, world frame) becomes joint
velocities by damped least squares on the full 6-row Jacobian, scaled to the joint
speed and braking bounds and held to the acceleration limit (``teaming.sim.velocity_control``'s
``twist_joint_velocities``, the gift-wrap arm's limits and solver), then integrated; PyBullet's joint states follow. Grasping: a
canteen, a block and a glass on the table in a per-repetition random order, each
with several side-grasp poses. Feeding: the hand's marker stands in for a fork (its
tip is the control point), a plate with three bites, each target the fork pointing
down above the bite at one of several yaws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from teaming.assets import urdf_path
from teaming.schema import Range, check_fields, param
from teaming.sim.herb_geometry import HERB_JOINT_SPEED_LIMITS_RAD_S, PALM_CENTRE_IN_FLANGE_M, TOOL_OFFSETS_M
from teaming.sim.kinematics import frame_from_frames, jacobian_from_frames, tool_frame, wam_frames
from teaming.sim.robot import Herb
from teaming.sim.velocity_control import (
    joint_velocity_bounds,
    margin_limits_rad,
    speed_limits_rad_s,
    twist_joint_velocities,
)
from teaming.sim.world import TABLE_CENTRE_XY_M, TABLE_HEIGHT_M
from teaming.teleop.pose import PoseTargets, yaw_rotation

import pybullet  # noqa: E402, I001 (after teaming.sim, which imports it without its build-time banner)

SIDE = "right"
OBJECT_NAMES = ("canteen", "block", "glass")
# (shape, radius or half width m, height m): a canteen, a block, a glass.
OBJECT_SHAPES = {"canteen": ("cylinder", 0.045, 0.20), "block": ("box", 0.035, 0.12), "glass": ("cylinder", 0.04, 0.12)}
# The hand's grasp point: palm centre plus half the finger length, in the tool-plate frame.
GRASP_POINT_IN_PLATE_M = PALM_CENTRE_IN_FLANGE_M + np.array([0.0, 0.0, 0.06])
FORK_TIP_IN_PLATE_M = TOOL_OFFSETS_M[SIDE]
# Start configurations (rad). Grasping: the grasp point at (0.68, -0.30, 1.10) m, high and
# back, in the orientation of the objects' first grasp targets (found by driving the twist
# controller there from a grasp of the middle object, so every grasp target is reachable
# from it within the joint limits). Feeding: HERB's stamping posture with J6 turned so the
# fork, 0.55 m above the table near the plate, is tilted 58 deg off vertical (the paper's
# "detect" pose, from which turning the fork down is the first hard part).
GRASP_START_RAD = (0.343411, -1.72707, -0.103379, 2.758418, -3.116847, 0.511197, -2.000862)
FEED_START_RAD = (0.961773, -0.851042, 0.808384, 1.868704, -3.965689, 0.3, -1.799711)
FEED_REFERENCE_YAW_RAD = -0.4  # the bites' yaw-0 fork orientation: the posture's, turned about z
# The fork-down posture the bite targets' orientation is read from: HERB's stamping posture
# as it was when the feeding start was derived from it (FEED_START_RAD is this with J6 turned).
# Kept here rather than read from teaming.sim.robot, whose posture is tuned for the
# gift-wrapping row and may change: the feeding targets must not move with it.
FEED_REFERENCE_RAD = (0.961773, -0.851042, 0.808384, 1.868704, -3.965689, -0.731979, -1.799711)

MAX_TELEOP_HZ = 1000.0
"""The highest teleoperation control rate (20x the paper's 50 Hz), as ``[episode] control_hz``'s."""
MAX_TELEOP_TIME_LIMIT_S = 3600.0
"""The longest episode: an hour (the paper's take well under two minutes); longer is a typo."""
MAX_REPETITIONS = 100
"""Most episodes per participant and method (the paper: 3 grasping, 5 feeding); each is a
whole episode of up to ``time_limit_s``, so a larger count is a typo."""
MAX_PRESS_S = 60.0
"""The longest button hold or mode-switch press (the defaults: 0.5 s, 0.4 s)."""
_REPETITIONS = Range(1, MAX_REPETITIONS, "episodes", "a count", integer=True)
_LENGTH = Range(0, math.inf, "m", "a length", open_low=True)
_ANGLE = Range(0, math.inf, "rad", "an angle", open_low=True)
_YAW = Range(unit="rad", what="an angle")
_PRESS = Range(0, MAX_PRESS_S, "s", "a duration", open_low=True)
_SPEED = Range(0, math.inf, "m/s", "a speed", open_low=True)
_TURN_RATE = Range(0, math.inf, "rad/s", "a turn rate", open_low=True)


@dataclass(frozen=True)
class TeleopConfig:
    """The teleoperation scenarios' world, devices and episode ([teleop] section)."""

    control_hz: float = param(50.0, Range(0, MAX_TELEOP_HZ, "Hz", "a rate", open_low=True))
    """Control tick rate: input, prediction, assistance (the paper's 50 Hz)."""
    time_limit_s: float = param(90.0, Range(0, MAX_TELEOP_TIME_LIMIT_S, "s", "a duration", open_low=True))
    """An episode still running at this time ends with ``completed = false``."""
    repetitions_grasping: int = param(3, _REPETITIONS)
    """Episodes per participant and method in grasping (the paper: each object once)."""
    repetitions_feeding: int = param(5, _REPETITIONS)
    """Episodes per participant and method in feeding (the paper: five trials)."""
    object_row_x_m: float = param(0.95, _LENGTH)
    """Grasping: distance of the object row from HERB's base along x."""
    object_row_centre_y_m: float = param(-0.05, Range(unit="m", what="a position"))
    """Grasping: y of the middle object."""
    object_spacing_m: float = param(0.16, _LENGTH)
    """Grasping: centre-to-centre spacing of the objects along y."""
    grasp_yaw_offsets_rad: tuple[float, ...] = param((0.0, -0.4, 0.4), _YAW)
    """Grasping: the grasp targets of a cylinder, turns of the start hand orientation about z
    (the block has the first two); the first must be 0 (the start orientation grasps)."""
    grasp_translation_tolerance_m: float = param(0.02, _LENGTH)
    """Grasping: closing the hand grasps an object if the grasp point is this close to one of its targets..."""
    grasp_rotation_tolerance_rad: float = param(0.25, _ANGLE)
    """... and the hand is within this angle of that target's orientation."""
    plate_centre_xy_m: tuple[float, float] = param((0.92, 0.0), Range(unit="m", what="a position"))
    """Feeding: the plate's centre on the table."""
    bite_ring_radius_m: float = param(0.045, _LENGTH)
    """Feeding: the three bites sit on a circle of this radius around the plate centre."""
    bite_height_m: float = param(0.05, _LENGTH)
    """Feeding: the aligned fork tip is this far above the bite."""
    bite_yaw_offsets_rad: tuple[float, ...] = param((-0.5, 0.0, 0.4), _YAW)
    """Feeding: allowed yaws of the down-pointing fork (turns about z of a reference pose)."""
    spear_radius_m: float = param(0.012, _LENGTH)
    """Feeding: the fork's straight descent spears a bite whose centre is this close (horizontally)..."""
    spear_tilt_tolerance_rad: float = param(0.2, _ANGLE)
    """... if the fork is within this angle of pointing straight down."""
    bite_localisation_error_m: float = param(0.004, Range(0, math.inf, "m", "a length"))
    """Feeding: SD (per horizontal axis) of the robot's bite detection error, drawn per bite and
    repetition (the robot's targets) [prior]; the sensitivity range is 2-10 mm (docs/teleop.md)."""
    bite_calibration_error_m: float = param(0.003, Range(0, math.inf, "m", "a length"))
    """Feeding: SD (per horizontal axis) of the camera-to-arm calibration error, one offset of every
    detected bite drawn per participant (a session's calibration) [prior]; 0 leaves it out."""
    acquire_hold_s: float = param(0.5, _PRESS)
    """Feeding: how long the mode button must be held to make the robot acquire the bite."""
    max_linear_speed_mps: float = param(0.1, _SPEED)
    """Joystick full deflection: end-effector speed (m/s)."""
    max_angular_speed_rad_s: float = param(0.4, _TURN_RATE)
    """Joystick full deflection: end-effector turn rate (rad/s)."""
    mode_switch_time_s: float = param(0.4, _PRESS)
    """Feeding: time one mode-switch press takes (no input meanwhile)."""
    max_tool_linear_mps: float = param(0.25, _SPEED)
    """Executed twists are clipped to this linear speed (m/s)..."""
    max_tool_angular_rad_s: float = param(1.0, _TURN_RATE)
    """... and this turn rate (rad/s); the joints' limits then slow the arm further where needed."""
    joint_acceleration_limit_rad_s2: float = param(2.0, Range(0, math.inf, "rad/s^2", "an acceleration", open_low=True))
    """Every joint's acceleration bound (HERB's)."""
    dls_damping: float = param(0.03, Range(0, 1, what="a damping", open_low=True, open_high=True))
    """Damped-least-squares damping of the 6-row twist solve."""
    posture_gain_per_s: float = param(0.5, Range(0, math.inf, "1/s", "a gain"))
    """Null-space pull of the joints back toward the start configuration."""
    joint_limit_margin_rad: float = param(0.05, Range(0, math.inf, "rad", "a margin"))
    """Joints stop this far inside their limits."""

    def __post_init__(self) -> None:
        check_fields(self)
        name = type(self).__name__
        if len(self.plate_centre_xy_m) != 2:
            raise ValueError(f"{name}.plate_centre_xy_m = {self.plate_centre_xy_m!r}: expected (x, y) in m")
        if len(self.grasp_yaw_offsets_rad) < 2:
            raise ValueError(f"{name}.grasp_yaw_offsets_rad = {self.grasp_yaw_offsets_rad!r}: expected >= 2 yaws")
        if self.grasp_yaw_offsets_rad[0] != 0.0:
            raise ValueError(f"{name}.grasp_yaw_offsets_rad = {self.grasp_yaw_offsets_rad!r}: "
                             "expected 0 first (the start orientation grasps)")

    @property
    def control_dt_s(self) -> float:
        """One control period, s."""
        return 1.0 / self.control_hz


@dataclass(frozen=True)
class Layout:
    """One repetition's goals: ``targets`` (true poses, what the user sees), ``robot_targets``
    (what the robot believes: feeding's bites carry the detection error), ``goal_names``,
    ``goal_centres_m`` (G, 3) (object centres / bite positions) and, grasping only, the
    object order (``order[i]`` = index in ``OBJECT_NAMES`` of goal ``i``)."""

    targets: PoseTargets
    robot_targets: PoseTargets
    goal_names: tuple[str, ...]
    goal_centres_m: NDArray[np.float64]
    order: tuple[int, ...]


def grasp_layout(config: TeleopConfig, start_rotation: NDArray[np.float64], rng: np.random.Generator) -> Layout:
    """The three objects in a random order along y; side-grasp targets at the object's axis."""
    order = tuple(int(i) for i in rng.permutation(len(OBJECT_NAMES)))
    goals, centres = [], []
    for slot, index in enumerate(order):
        shape, _, height_m = OBJECT_SHAPES[OBJECT_NAMES[index]]
        y = config.object_row_centre_y_m + (slot - 1) * config.object_spacing_m
        centre = np.array([config.object_row_x_m, y, TABLE_HEIGHT_M + 0.5 * height_m])
        yaws = config.grasp_yaw_offsets_rad if shape == "cylinder" else config.grasp_yaw_offsets_rad[:2]
        goals.append([(centre, yaw_rotation(yaw) @ start_rotation) for yaw in yaws])
        centres.append(centre)
    targets = PoseTargets.from_goals(goals)
    names = tuple(OBJECT_NAMES[i] for i in order)
    return Layout(targets, targets, names, np.array(centres), order)


def bite_positions_m(config: TeleopConfig) -> NDArray[np.float64]:
    """The three bites' positions (3, 3) m on the plate (on the table top)."""
    angles = np.radians([90.0, 210.0, 330.0])
    x0, y0 = config.plate_centre_xy_m
    r = config.bite_ring_radius_m
    return np.stack([x0 + r * np.cos(angles), y0 + r * np.sin(angles), np.full(3, TABLE_HEIGHT_M + 0.01)], axis=1)


def feed_reference_rotation() -> NDArray[np.float64]:
    """The fork-down reference orientation (yaw offset 0): the tool frame in ``FEED_REFERENCE_RAD``."""
    return yaw_rotation(FEED_REFERENCE_YAW_RAD) @ tool_frame(SIDE, np.asarray(FEED_REFERENCE_RAD), FORK_TIP_IN_PLATE_M)[1]


def feed_layout(config: TeleopConfig, rng: np.random.Generator,
                offset_m: NDArray[np.float64] | None = None) -> Layout:
    """Three bites; targets above each at the allowed yaws; the robot's copy is shifted by
    a detection error drawn per bite and by ``offset_m`` (3,) (the session's calibration error)."""
    bites = bite_positions_m(config)
    reference = feed_reference_rotation()
    lift = np.array([0.0, 0.0, config.bite_height_m])
    error = np.zeros_like(bites)
    error[:, :2] = rng.normal(0.0, config.bite_localisation_error_m, size=(len(bites), 2))
    if offset_m is not None:
        error = error + offset_m

    def goals(points: NDArray[np.float64]) -> list[list[tuple[NDArray[np.float64], NDArray[np.float64]]]]:
        return [[(p + lift, yaw_rotation(yaw) @ reference) for yaw in config.bite_yaw_offsets_rad] for p in points]

    return Layout(PoseTargets.from_goals(goals(bites)), PoseTargets.from_goals(goals(bites + error)),
                  ("bite 0", "bite 1", "bite 2"), bites, tuple(range(len(bites))))


class TwistArm:
    """HERB's right arm driven by end-effector twists, kinematically (pure numpy), mirrored in PyBullet.

    ``point_in_plate_m`` is the control point (grasp point or fork tip); ``command(twist)``
    moves the joints for one control period and returns the executed joint velocities.
    """

    def __init__(self, config: TeleopConfig, point_in_plate_m: NDArray[np.float64],
                 start_rad: tuple[float, ...], client: int | None = None, herb: Herb | None = None) -> None:
        self.config = config
        self.point = np.asarray(point_in_plate_m, dtype=float)
        self.start = np.asarray(start_rad, dtype=float)
        self.client, self.herb = client, herb
        self.lower, self.upper = margin_limits_rad(config.joint_limit_margin_rad)
        self.speeds = speed_limits_rad_s(HERB_JOINT_SPEED_LIMITS_RAD_S)
        # the PyBullet mirror's joints and zero velocities, made once (the mirror runs every tick)
        self._joint_indices = list(herb.right.joint_indices) if herb is not None else []
        self._at_rest = [[0.0]] * len(self._joint_indices)
        self.reset()

    def reset(self) -> None:
        """Back to the start configuration, at rest."""
        self.q = self.start.copy()
        self.qdot = np.zeros(7)
        self._update_pose()
        self._sync()

    def _update_pose(self) -> None:
        # the DH frames of q, kept for the next period's Jacobian (the same q until command())
        self._frames = wam_frames(SIDE, self.q)
        self.position_m, self.rotation = frame_from_frames(SIDE, self._frames, self.point)

    def _sync(self) -> None:
        if self.herb is not None:
            pybullet.resetJointStatesMultiDof(self.herb.body_id, self._joint_indices, [[float(v)] for v in self.q],
                                              targetVelocities=self._at_rest, physicsClientId=self.client)

    def joint_velocities(self, twist: NDArray[np.float64]) -> NDArray[np.float64]:
        """The joint velocities (7,) rad/s this period for ``twist`` (6,): DLS on the 6-row
        Jacobian plus a null-space pull to the start, within speed, braking and acceleration limits.

        A joint whose solution leaves its bounds is held at that bound and the rest of the
        twist is solved again by the other joints (up to three passes), so one joint at its
        limit slows only what it must; whatever still does not fit scales the whole velocity
        (``twist_joint_velocities``, which says how this differs from the gift-wrap arm)."""
        c = self.config
        twist = np.asarray(twist, dtype=float).copy()
        for part, limit in ((slice(0, 3), c.max_tool_linear_mps), (slice(3, 6), c.max_tool_angular_rad_s)):
            speed = float(np.linalg.norm(twist[part]))
            if speed > limit:
                twist[part] *= limit / speed
        dt = c.control_dt_s
        low, high = joint_velocity_bounds(self.q, self.lower, self.upper, self.speeds,
                                          c.joint_acceleration_limit_rad_s2, dt)
        return twist_joint_velocities(jacobian_from_frames(SIDE, self._frames, self.point), twist,
                                      c.posture_gain_per_s * (self.start - self.q), self.qdot, low, high,
                                      c.dls_damping, c.joint_acceleration_limit_rad_s2 * dt)

    def command(self, twist: NDArray[np.float64]) -> None:
        """Move for one control period under ``twist`` (6,) (linear m/s, angular rad/s, world)."""
        self.qdot = self.joint_velocities(twist)
        self.q = self.q + self.qdot * self.config.control_dt_s
        self._update_pose()
        self._sync()


class TeleopScene:
    """The PyBullet world of one task (table, HERB, the task's objects or plate) and its ``TwistArm``.

    ``task`` is a ``teaming.teleop.tasks.TeleopTaskRecord``: its tool point and start pose, and how
    it places its bodies (``add_static_body``).

    ``client`` is the DIRECT client id; ``close()`` disconnects it (idempotent)."""

    def __init__(self, config: TeleopConfig, task: Any) -> None:
        self.config, self.task = config, task
        self.client = pybullet.connect(pybullet.DIRECT)
        self._connected = True
        self.body_ids: list[int] = []
        self.detection_offset_m = np.zeros(3)
        """The robot's calibration error this session, m (3,): added to every detected bite."""
        try:
            pybullet.loadURDF(str(urdf_path("table.urdf")), [*TABLE_CENTRE_XY_M, 0.0], useFixedBase=True,
                              physicsClientId=self.client)
            self.herb = Herb(self.client)
            self.arm = TwistArm(config, task.tool_point_in_plate_m, task.start_joint_positions_rad,
                                self.client, self.herb)
            self.start_rotation = self.arm.rotation.copy()
        except BaseException:
            self.close()
            raise

    def new_layout(self, rng: np.random.Generator) -> Layout:
        """Reset the arm, draw this repetition's layout from ``rng`` and place the bodies."""
        self.arm.reset()
        for body in self.body_ids:
            pybullet.removeBody(body, physicsClientId=self.client)
        self.body_ids = []
        return self.task.place(self, rng)

    def add_static_body(self, shape: str, size_m: float, height_m: float, centre: NDArray[np.float64]) -> int:
        """Place a fixed ``"cylinder"`` (radius ``size_m``) or ``"box"`` (half-width ``size_m``) of
        ``height_m`` centred at ``centre``; removed at the next layout. Its body id."""
        c = self.client
        if shape == "cylinder":
            visual = pybullet.createVisualShape(pybullet.GEOM_CYLINDER, radius=size_m, length=height_m, physicsClientId=c)
            collision = pybullet.createCollisionShape(pybullet.GEOM_CYLINDER, radius=size_m, height=height_m, physicsClientId=c)
        else:
            half = [size_m, size_m, height_m / 2]
            visual = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=c)
            collision = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=c)
        body = pybullet.createMultiBody(0.0, collision, visual, centre.tolist(), physicsClientId=c)
        self.body_ids.append(body)
        return body

    def close(self) -> None:
        """Disconnect the PyBullet client; safe to call more than once."""
        if self._connected:
            self._connected = False
            pybullet.disconnect(physicsClientId=self.client)
