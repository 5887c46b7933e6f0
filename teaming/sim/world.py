"""The simulated lab of the gift-wrapping experiment: table, boxes, HERB and the person.

Builds the scene of the paper's section "Human-Robot Teaming Experiment" in its own
PyBullet client (DIRECT unless a GUI is asked for) from a ``SceneConfig``, and steps
it one control period at a time. Frames and names: docs/interfaces.md.
"""

from __future__ import annotations

import atexit
import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
import pybullet
from numpy.typing import NDArray

from teaming.assets import urdf_path
from teaming.schema import Range, check_fields, param
from teaming.sim.client import GuiUnavailableError, connect
from teaming.sim.colours import BOX_COLOURS
from teaming.sim.herb_geometry import POSTURE_JOINT_POSITIONS_RAD, RobotConfig
from teaming.sim.human_body import HumanBody, HumanBodyConfig, reach_shortfall_m
from teaming.sim.kinematics import UnreachableTargetError, solve_tool_ik, stamp_reach_shortfall_m
from teaming.sim.robot import Herb

# --- the lab's furniture (FACTS.md: the authors' lab assets) -----------------------------------

TABLE_CENTRE_XY_M = (1.0, 0.0)
TABLE_SIZE_M = (0.74, 1.85)          # top along x, along y
TABLE_HEIGHT_M = 0.735               # top surface above the floor
TABLE_TOP_THICKNESS_M = 0.04
TABLE_LEG_SIZE_M = 0.05
BOX_SIZE_M = (0.16, 0.12, 0.08)      # along y, along x, height (docs/interfaces.md's order)
BOX_TOP_Z_M = TABLE_HEIGHT_M + BOX_SIZE_M[2]
GRAVITY_M_S2 = 9.81
# Every stamp target must lie this far inside the stretched right arm's reach (with the hand
# at its held heading): at full stretch the elbow (J4) is straight, the arm cannot move
# along its length and velocity control can fold the elbow the wrong way. [prior] At
# row_x_m = 1.14 the far box's transit sits 0.005 m inside the bound and the policy stopped
# for good after three boxes (J4, J5 and J6 at their limits); at 1.12 (0.019 m inside) one
# of four trials (participants 0-1, policy and plan) stalled the same way; at 1.10 (0.033 m)
# all four finished. The default row sits 0.16 m inside, a six-box row 0.22 m apart 0.06 m.
STAMP_REACH_MARGIN_M = 0.03
_TARGET_NAMES = ("stamp-down", "above-box", "transit")
ARM_DYNAMICS = ("kinematic", "dynamic")
MAX_BOXES = 100
"""Most boxes a scene may hold (the paper: four). Each box is a body, a belief entry and a
goal of every prediction; the 1.85 m table fits at most eleven anyway, so a larger count is
a typo, refused before anything is built."""
MAX_PHYSICS_HZ = 10000.0
"""The highest physics rate (40x the default 250 Hz): a dynamic-arm trial steps the physics
``physics_hz * time_limit_s`` times, so a larger rate is a typo, not a request."""


@dataclass(frozen=True)
class SceneConfig:
    """The scene: the row of boxes, the stamping heights and the physics rate.

    ``n_boxes`` boxes stand on the table in one row along y, centred on ``row_y_m``,
    ``box_spacing_m`` apart (centre to centre), their centres at x = ``row_x_m``; box
    k's y increases with k. Stamp-tip targets: ``above_box(k)`` is ``above_box_m``
    over box k's top centre, ``stamp_down(k)`` touches it, ``transit(k)`` is
    ``transit_height_m`` over it (the robot moves between boxes that high).

    ``row_x_m`` defaults to 0.90 m, FACTS.md's "about 0.9 m in front of HERB". There the
    right arm reaches every default box's transit, above-box and stamp-down targets
    with the stamp straight down (tests/test_sim_robot.py; by velocity control from
    home every joint stays 0.29 rad inside its limits), as it does anywhere from 0.85
    to 0.95 m, and a six-box row 0.25 m apart too (at 0.30 m apart the sixth box, at
    y = 0.75, is out of its reach at any x). Nearer the robot the person leans more:
    across the table (right shoulder at x = 1.62, y = 0.20) they reach boxes 1-3
    leaning 0.15-0.28 m; box 0, 0.65 m to their left, takes their largest lean
    (HumanBodyConfig).

    ``arm_dynamics``: ``"kinematic"`` (the default) moves HERB's arms by integrating the
    commanded joint velocities over each control period and setting the joint states,
    with no physics step (nothing else in the scene needs one: the person is kinematic
    too, the furniture static); ``"dynamic"`` drives them by joint motors through
    ``physics_hz / control_hz`` physics steps per period. The commands, and so the
    joint limits, are the same in both.

    ``physics_hz`` is the physics step rate; the control rate is the episode's
    (``[episode] control_hz``, passed to ``World``), and ``substeps_per_tick`` checks
    that a control period is a whole number of physics steps (250 Hz: five per 50 Hz tick).
    """

    n_boxes: int = param(4, Range(1, MAX_BOXES, "boxes", "a count", integer=True))
    box_spacing_m: float = param(0.30, Range(0, math.inf, "m", "a length", open_low=True))
    row_x_m: float = param(0.90, Range(unit="m", what="a position"))
    row_y_m: float = param(0.0, Range(unit="m", what="a position"))
    above_box_m: float = param(0.04, Range(0, math.inf, "m", "a height"))
    transit_height_m: float = param(0.22, Range(0, math.inf, "m", "a height", open_low=True))
    physics_hz: float = param(250.0, Range(0, MAX_PHYSICS_HZ, "Hz", "a rate", open_low=True))
    arm_dynamics: Literal["kinematic", "dynamic"] = "kinematic"
    box_size_m: ClassVar[tuple[float, float, float]] = BOX_SIZE_M

    def __post_init__(self) -> None:
        check_fields(self)
        name = type(self).__name__
        if self.arm_dynamics not in ARM_DYNAMICS:
            raise ValueError(f"{name}.arm_dynamics = {self.arm_dynamics!r}: expected one of "
                             + ", ".join(repr(mode) for mode in ARM_DYNAMICS))
        if self.transit_height_m <= self.above_box_m:
            raise ValueError(f"{name}.transit_height_m = {self.transit_height_m!r}: expected a height above "
                             f"above_box_m = {self.above_box_m} m (the robot descends from transit to above-box)")
        if self.n_boxes > 1 and self.box_spacing_m < BOX_SIZE_M[0]:
            raise ValueError(f"{name}.box_spacing_m = {self.box_spacing_m!r}: expected at least the box "
                             f"width {BOX_SIZE_M[0]} m, else neighbouring boxes overlap")
        row_width_m = (self.n_boxes - 1) * self.box_spacing_m + BOX_SIZE_M[0]
        if row_width_m > TABLE_SIZE_M[1]:
            raise ValueError(f"{name}.box_spacing_m = {self.box_spacing_m!r}: {self.n_boxes} boxes this far "
                             f"apart span {row_width_m:.3g} m, more than the table's {TABLE_SIZE_M[1]} m")
        for field, value, half_box, centre, half_table in (
            ("row_x_m", self.row_x_m, BOX_SIZE_M[1] / 2, TABLE_CENTRE_XY_M[0], TABLE_SIZE_M[0] / 2),
            ("row_y_m", self.row_y_m, (self.n_boxes - 1) * self.box_spacing_m / 2 + BOX_SIZE_M[0] / 2,
             TABLE_CENTRE_XY_M[1], TABLE_SIZE_M[1] / 2),
        ):
            if abs(value - centre) + half_box > half_table + 1e-9:
                raise ValueError(
                    f"{name}.{field} = {value!r}: the row of {self.n_boxes} boxes {self.box_spacing_m} m apart "
                    f"must stand on the table ({centre - half_table:.3g} to {centre + half_table:.3g} m), "
                    f"but reaches {abs(value - centre) + half_box - half_table:.3g} m past its edge")
        fault = _reach_fault(self)
        if fault is not None:
            k, j, target, beyond_m = fault
            key = self.blame_for(lambda scene: _reach_fault(scene) is None, j)
            raise ValueError(
                f"{name}.{key} = {getattr(self, key)!r}: box {k}'s {_TARGET_NAMES[j]} target "
                f"{np.round(target, 3).tolist()} is {beyond_m:.3g} m beyond the right arm's reach "
                f"(kept {STAMP_REACH_MARGIN_M} m short of the stretched arm); expected a value of {key} at which the arm "
                f"reaches every box (the default {getattr(SceneConfig, key)!r} does)")

    def blame_for(self, works: Callable[[SceneConfig], bool], target_kind: int) -> str:
        """The setting a failed reach check of a ``target_kind`` target (0 stamp-down,
        1 above-box, 2 transit) is blamed on: the first of the target's own height, then
        ``row_x_m``, ``row_y_m``, ``box_spacing_m`` and ``n_boxes``, that is not at its
        default and whose default would make ``works(scene)`` true; else the first not at
        its default (``row_x_m`` if all are)."""
        keys = (("above_box_m",) if target_kind == 1 else ("transit_height_m",) if target_kind == 2 else ()) + (
            "row_x_m", "row_y_m", "box_spacing_m", "n_boxes")
        changed = [key for key in keys if getattr(self, key) != getattr(SceneConfig, key)]
        for key in changed:
            try:
                if works(dataclasses.replace(self, **{key: getattr(SceneConfig, key)})):
                    return key
            except ValueError:
                continue
        return changed[0] if changed else "row_x_m"

    def box_centre_y_m(self, k: int) -> float:
        """The y (m) of box ``k``'s centre."""
        return self.row_y_m + (k - (self.n_boxes - 1) / 2) * self.box_spacing_m

    def box_top_centres(self) -> NDArray[np.float64]:
        """The centre of each box's top surface, world frame, m, shape (n_boxes, 3)."""
        return np.array([[self.row_x_m, self.box_centre_y_m(k), BOX_TOP_Z_M] for k in range(self.n_boxes)])

    def stamp_down(self, k: int) -> NDArray[np.float64]:
        """Stamp-tip target touching box ``k``'s top centre, m, shape (3,)."""
        return np.array([self.row_x_m, self.box_centre_y_m(k), BOX_TOP_Z_M])

    def above_box(self, k: int) -> NDArray[np.float64]:
        """Stamp-tip target ``above_box_m`` over box ``k``'s top centre, m, shape (3,)."""
        return self.stamp_down(k) + (0.0, 0.0, self.above_box_m)

    def transit(self, k: int) -> NDArray[np.float64]:
        """Stamp-tip target ``transit_height_m`` over box ``k``'s top centre, m, shape (3,)."""
        return self.stamp_down(k) + (0.0, 0.0, self.transit_height_m)


def substeps_per_tick(physics_hz: float, control_hz: float) -> int:
    """Physics steps per control tick, ``physics_hz / control_hz``; ValueError naming
    ``[episode] control_hz`` unless that is a whole number >= 1. The one check of the ratio:
    ``World`` and the config validation both call it."""
    ratio = physics_hz / control_hz
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-9:
        raise ValueError(
            f"EpisodeConfig.control_hz = {control_hz!r}: expected a rate that makes the control period a "
            f"whole number of physics steps ([scene] physics_hz / control_hz = {physics_hz!r} / {control_hz!r} "
            f"= {ratio:.4g})")
    return n


@functools.lru_cache(maxsize=64)
def stamp_joint_positions(scene: SceneConfig, joint_limit_margin_rad: float = 0.05) -> NDArray[np.float64]:
    """The right arm's joint positions (rad) for each box's transit, above-box and stamp-down
    targets, shape (n_boxes, 3, 7), each found from the previous one (a stamping action's
    order) starting at the control posture. ValueError naming the scene setting if one is
    unreachable. Pure numpy, cached per scene."""
    solutions = np.empty((scene.n_boxes, 3, 7))
    for k in range(scene.n_boxes):
        seed = POSTURE_JOINT_POSITIONS_RAD["right"]
        for j, target in enumerate((scene.transit(k), scene.above_box(k), scene.stamp_down(k))):
            try:
                seed = solve_tool_ik("right", target, seed, margin_rad=joint_limit_margin_rad)
            except UnreachableTargetError as error:
                key = scene.blame_for(functools.partial(_stamp_targets_reachable, margin_rad=joint_limit_margin_rad),
                                      2 - j)
                raise ValueError(
                    f"SceneConfig.{key} = {getattr(scene, key)!r}: box {k}'s "
                    f"{('transit', 'above-box', 'stamp-down')[j]} target {np.round(target, 3).tolist()} "
                    f"(row_x_m = {scene.row_x_m}, row_y_m = {scene.row_y_m}, box_spacing_m = {scene.box_spacing_m}, "
                    f"n_boxes = {scene.n_boxes}) is out of the right arm's reach with the stamp down at its "
                    f"held heading; expected a box the arm reaches: {error}") from None
            solutions[k, j] = seed
    solutions.setflags(write=False)
    return solutions


def _stamp_targets_reachable(scene: SceneConfig, margin_rad: float) -> bool:
    """Whether ``stamp_joint_positions`` finds joint positions for every stamp target of ``scene``."""
    try:
        stamp_joint_positions(scene, margin_rad)
    except ValueError:
        return False
    return True


def _reach_fault(scene: SceneConfig) -> tuple[int, int, NDArray[np.float64], float] | None:
    """The first box target (``(box, kind, target (3,), m beyond)``, kind 0 stamp-down, 1
    above-box, 2 transit) lying less than STAMP_REACH_MARGIN_M inside the right arm's
    closed-form reach (``stamp_reach_shortfall_m``), or None."""
    for k in range(scene.n_boxes):
        for j, target in enumerate((scene.stamp_down(k), scene.above_box(k), scene.transit(k))):
            beyond_m = stamp_reach_shortfall_m(target) + STAMP_REACH_MARGIN_M
            if beyond_m > 0:
                return k, j, target, beyond_m
    return None


def check_scene(scene: SceneConfig, robot: RobotConfig, human: HumanBodyConfig) -> None:
    """ValueError naming the setting if the person cannot reach a box's top centre (closed
    form, checked first) or the right arm cannot reach a box's stamp targets (IK); runs
    no simulation."""
    for k, top in enumerate(scene.box_top_centres()):
        shortfall = reach_shortfall_m(human, top)
        if shortfall > 0:
            key = scene.blame_for(lambda other: all(reach_shortfall_m(human, box) <= 0
                                                    for box in other.box_top_centres()), 0)
            raise ValueError(f"SceneConfig.{key} = {getattr(scene, key)!r}: box {k}'s top centre "
                             f"{np.round(top, 3).tolist()} is {shortfall:.3g} m beyond the person's reach "
                             f"(HumanBodyConfig.max_lean_rad = {human.max_lean_rad})")
    stamp_joint_positions(scene, robot.joint_limit_margin_rad)


class World:
    """The lab in its own PyBullet client: ``client`` (the id), ``table_id``, ``box_ids``,
    ``box_top_centres`` (n_boxes, 3), ``robot`` (Herb), ``human`` (HumanBody).

    ``control_hz`` is the episode's control rate (``[episode] control_hz``, its one owner):
    ``step_control_period`` advances ``control_dt_s = 1 / control_hz``, ``substeps`` physics
    steps of ``physics_dt_s``. The scene is checked (``check_scene``) before anything is
    built. Gravity is on; the table and boxes are static; HERB and the person collide with nothing (see Herb,
    HumanBody). ``gui=True`` opens PyBullet's viewer, or raises GuiUnavailableError.
    Use as a context manager or call ``close()`` (idempotent). ``reset()`` puts it back
    as it was built, for a new trial; ``world_for_trial`` reuses one per process.
    """

    def __init__(self, scene: SceneConfig, robot: RobotConfig = RobotConfig(), gui: bool = False,
                 human: HumanBodyConfig = HumanBodyConfig(), *, control_hz: float) -> None:
        self.substeps = substeps_per_tick(scene.physics_hz, control_hz)
        check_scene(scene, robot, human)
        self.scene, self.gui = scene, gui
        self.key = (scene, robot, human, float(control_hz))
        self._pooled = False
        self.kinematic_arms = scene.arm_dynamics == "kinematic"
        self.physics_dt_s = 1.0 / scene.physics_hz
        self.control_dt_s = self.substeps * self.physics_dt_s
        self.time_s = 0.0
        self.client = connect(gui)
        self._connected = True
        try:
            self._build(robot, human)
        except BaseException:
            self.close()
            raise

    def _build(self, robot: RobotConfig, human: HumanBodyConfig) -> None:
        client = self.client
        pybullet.setGravity(0.0, 0.0, -GRAVITY_M_S2, physicsClientId=client)
        pybullet.setTimeStep(self.physics_dt_s, physicsClientId=client)
        pybullet.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=client)
        if self.gui:
            pybullet.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 0, physicsClientId=client)
            pybullet.resetDebugVisualizerCamera(2.2, 60.0, -30.0, [1.0, 0.0, 0.8], physicsClientId=client)
        self.table_id = pybullet.loadURDF(str(urdf_path("table.urdf")), [*TABLE_CENTRE_XY_M, 0.0],
                                          useFixedBase=True, physicsClientId=client)
        self.box_top_centres = self.scene.box_top_centres()
        self.box_top_centres.setflags(write=False)
        self.box_ids = []
        for k, top in enumerate(self.box_top_centres):
            box = pybullet.loadURDF(str(urdf_path("gift_box.urdf")), [top[0], top[1], TABLE_HEIGHT_M],
                                    useFixedBase=True, physicsClientId=client)
            pybullet.changeVisualShape(box, -1, rgbaColor=BOX_COLOURS[k % len(BOX_COLOURS)],
                                       physicsClientId=client)
            self.box_ids.append(box)
        self.robot = Herb(client, robot, self.control_dt_s, kinematic=self.kinematic_arms)
        self.human = HumanBody(client, human)
        self._built_state = pybullet.saveState(physicsClientId=client)

    def reset(self) -> None:
        """Back to the state it was built in, for a new trial: every body's positions and
        velocities and the solver's contact and warm-start state (PyBullet's
        ``restoreState`` of the state saved after building), both arms at home and held
        (their velocity control's memory cleared), the person's hand at rest, the clock
        at 0. A trial on a reset world logs the same as on a new one
        (tests/test_world_reuse.py)."""
        pybullet.restoreState(self._built_state, physicsClientId=self.client)
        self.robot.reset_to_home()
        self.human.set_hand_position(self.human.rest_hand_position)
        self.time_s = 0.0

    def step_control_period(self) -> None:
        """Advance the world by one control period: kinematic arms move in one call and
        no physics step runs; dynamic arms by ``substeps`` physics steps of ``physics_dt_s``."""
        if self.kinematic_arms:
            self.robot.move_kinematically()
        else:
            for _ in range(self.substeps):
                pybullet.stepSimulation(physicsClientId=self.client)
        self.time_s += self.control_dt_s

    def close(self) -> None:
        """Disconnect the PyBullet client (a world from ``world_for_trial`` is handed back to
        the process's cache instead, connected); safe to call more than once."""
        if not self._connected:
            return
        if self._pooled:
            if self not in _IDLE_WORLDS:
                while _IDLE_WORLDS:   # keep one idle world per process: the latest
                    _IDLE_WORLDS.pop()._disconnect()
                _IDLE_WORLDS.append(self)
            return
        self._disconnect()

    def _disconnect(self) -> None:
        if self._connected:
            self._connected = False
            pybullet.disconnect(physicsClientId=self.client)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


__all__ = ["GuiUnavailableError", "SceneConfig", "World", "check_scene", "close_idle_worlds",
           "stamp_joint_positions", "substeps_per_tick", "world_for_trial"]

_IDLE_WORLDS: list[World] = []   # this process's world handed back by its last trial (at most one)


def world_for_trial(scene: SceneConfig, robot: RobotConfig = RobotConfig(), gui: bool = False,
                    human: HumanBodyConfig = HumanBodyConfig(), *, control_hz: float) -> World:
    """A ``World(scene, robot, gui, human, control_hz=)`` for a new trial, reusing this
    process's PyBullet client: the world the last trial handed back (``close()``), reset
    (``World.reset``), if it was built for the same scene, robot, person and control
    rate; else a new one (an idle world of another scene is disconnected). Its
    ``close()`` hands it back rather than disconnecting; ``close_idle_worlds`` (also run
    at exit) disconnects. GUI worlds are never reused."""
    if gui:
        return World(scene, robot, gui, human, control_hz=control_hz)
    key = (scene, robot, human, float(control_hz))
    while _IDLE_WORLDS:
        world = _IDLE_WORLDS.pop()
        if world.key == key:
            world.reset()
            return world
        world._disconnect()
    world = World(scene, robot, gui, human, control_hz=control_hz)
    world._pooled = True
    _register_exit_once()
    return world


def close_idle_worlds() -> None:
    """Disconnect the world this process keeps for its next trial, if any."""
    while _IDLE_WORLDS:
        _IDLE_WORLDS.pop()._disconnect()


@functools.lru_cache(maxsize=1)
def _register_exit_once() -> None:
    atexit.register(close_idle_worlds)
