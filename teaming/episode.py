"""One gift-wrap trial: the control loop at fixed rates, its per-tick log and its metrics.

The only place where world, participant, tracker, task and scheduler meet. The
order of one 50 Hz control tick (docs/interfaces.md, ../shared/DESIGN.md):

1. physics substeps, with the kinematic human body at the hand position the
   participant chose last tick;
2. the tracker turns the true hand into what the robot sees;
3. the participant reads the true world and decides;
4. the scheduler reads the observation (tracked hand) and commands the robot;
5. the task registers stamps and ties, proximity measures, a log row is kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
import pandas as pd

from teaming.human import Participant, ParticipantView, Population
from teaming.metrics import MetricsConfig, episode_metrics
from teaming.schedulers.base import (
    Observation,
    RobotState,
    Scheduler,
    TaskState,
    TaskView,
)
from teaming.schedulers.registry import make as make_scheduler
from teaming.seeds import trial_seed_sequence
from teaming.sim.proximity import Proximity
from teaming.sim.tracker import Tracker
from teaming.sim.world import World
from teaming.task import GiftWrapTask

if TYPE_CHECKING:
    from teaming.config import ExperimentConfig


@dataclass(frozen=True)
class EpisodeConfig:
    """Rates and limits of one trial ([episode] section)."""

    control_hz: float = 50.0
    """Control tick rate: prediction and robot action (the paper's 50 Hz)."""
    time_limit_s: float = 180.0
    """A trial still running at this time ends with ``completed = false``."""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.control_hz) and self.control_hz > 0):
            raise ValueError(f"EpisodeConfig.control_hz = {self.control_hz!r}: expected a rate > 0 Hz")
        if not (np.isfinite(self.time_limit_s) and self.time_limit_s > 0):
            raise ValueError(
                f"EpisodeConfig.time_limit_s = {self.time_limit_s!r}: expected a duration > 0 s"
            )


@dataclass
class TrialResult:
    """What one trial gives: its metrics, its per-tick log, how many physics steps it took."""

    metrics: dict[str, Any]
    log: pd.DataFrame
    sim_steps: int
    info: dict[str, Any] = field(default_factory=dict)


def substeps_per_tick(physics_hz: float, control_hz: float) -> int:
    """Physics steps per control tick; ValueError unless ``physics_hz / control_hz`` is whole."""
    ratio = physics_hz / control_hz
    n = int(round(ratio))
    if n < 1 or abs(ratio - n) > 1e-9:
        raise ValueError(
            f"EpisodeConfig.control_hz = {control_hz!r}: the control period must be a whole number "
            f"of physics steps, but physics_hz / control_hz = {physics_hz!r} / {control_hz!r} = {ratio:.4g}"
        )
    return n


def task_view(world: World, task: GiftWrapTask, control_dt_s: float) -> TaskView:
    """The trial's fixed geometry as a scheduler sees it."""
    n = task.n_boxes
    scene = world.scene
    approach = world.box_top_centres + np.array([0.0, 0.0, scene.transit_height_m])
    return TaskView(
        box_top_centres=world.box_top_centres.copy(),
        above_box=np.array([scene.above_box(k) for k in range(n)]),
        approach=approach,
        stamp_down=np.array([scene.stamp_down(k) for k in range(n)]),
        home_tool_position=np.asarray(world.robot.right.home_tool_position, dtype=float).copy(),
        restricted=task.restricted.copy(),
        control_dt_s=control_dt_s,
        max_tool_speed_mps=float(world.robot.config.max_tool_speed_mps),
    )


class EpisodeLog:
    """Per-tick columns, preallocated for the time limit (docs/interfaces.md lists them)."""

    FLOAT_COLUMNS = ("t_s", "hand_x", "hand_y", "hand_z", "tracked_x", "tracked_y", "tracked_z",
                     "tool_x", "tool_y", "tool_z", "left_x", "left_y", "left_z", "distance_m",
                     "clearance_m", "hand_speed_mps", "tool_speed_mps")

    def __init__(self, max_ticks: int, n_boxes: int):
        self.n = 0
        self.n_boxes = n_boxes
        self.floats = np.full((max_ticks, len(self.FLOAT_COLUMNS)), np.nan)
        self.belief = np.full((max_ticks, n_boxes), np.nan)
        self.ints = np.full((max_ticks, 5), -1, dtype=np.int64)  # goal, tying, robot goal, n_tied, n_stamped
        self.flags = np.zeros((max_ticks, 2), dtype=bool)  # human_done, robot_done
        self.tracker_state: list[str] = []
        self.activity: list[str] = []

    def to_frame(self) -> pd.DataFrame:
        """The log as a DataFrame, one row per tick (missing boxes as NaN, not -1)."""
        n = self.n
        data: dict[str, Any] = {c: self.floats[:n, i] for i, c in enumerate(self.FLOAT_COLUMNS)}
        data["tracker_state"] = self.tracker_state
        data["human_activity"] = self.activity
        for i, c in enumerate(("human_goal_box", "human_tying_box", "robot_goal_box")):
            col = self.ints[:n, i].astype(float)
            col[col < 0] = np.nan
            data[c] = col
        for k in range(self.n_boxes):
            data[f"belief_{k}"] = self.belief[:n, k]
        data["n_tied"] = self.ints[:n, 3]
        data["n_stamped"] = self.ints[:n, 4]
        data["human_done"] = self.flags[:n, 0]
        data["robot_done"] = self.flags[:n, 1]
        return pd.DataFrame(data)


def _box_or_minus_one(k: int | None) -> int:
    return -1 if k is None else int(k)


@dataclass(frozen=True)
class Tick:
    """What happened in one control tick, handed to an ``on_tick`` callback (viewers, recorders)."""

    index: int
    t_s: float
    world: World
    hand_position: np.ndarray
    tracked: Any
    decision: Any
    command: Any
    distance_m: float
    task: GiftWrapTask


def run_episode(world: World, participant: Participant, tracker: Tracker, scheduler: Scheduler,
                task: GiftWrapTask, proximity: Proximity, episode: EpisodeConfig,
                metrics_config: MetricsConfig, scheduler_rng: np.random.Generator,
                on_tick: Callable[[Tick], None] | None = None) -> TrialResult:
    """Run one trial to completion or its time limit; return its log and metrics.

    ``on_tick``, if given, is called at the end of every tick (after logging).
    """
    dt = 1.0 / episode.control_hz
    substeps = substeps_per_tick(world.scene.physics_hz, episode.control_hz)
    max_ticks = int(math.ceil(episode.time_limit_s / dt - 1e-9))
    log = EpisodeLog(max_ticks, task.n_boxes)
    scheduler.reset(task_view(world, task, dt), scheduler_rng)
    right, left = world.robot.right, world.robot.left
    hand_target = np.asarray(world.human.hand_position(), dtype=float)
    previous_hand = hand_target.copy()
    box_tops = world.box_top_centres
    steps = 0
    for i in range(max_ticks):
        t = (i + 1) * dt
        # 1. physics, with the body at the hand position chosen last tick
        world.human.set_hand_position(hand_target)
        world.step_control_period()
        steps += substeps
        hand = np.asarray(world.human.hand_position(), dtype=float)
        # 2. what the robot sees
        tracked = tracker.observe(t, hand)
        # 3. the participant decides from the true world
        tool, tool_v = right.tool_position(), right.tool_velocity()
        left_tool, left_v = left.tool_position(), left.tool_velocity()
        view = ParticipantView(
            t_s=t, dt_s=dt, hand_position=hand,
            robot_tool_positions=np.stack([tool, left_tool]),
            robot_tool_velocities=np.stack([tool_v, left_v]),
            box_top_centres=box_tops, tied=task.tied.copy(), stamped=task.stamped.copy(),
            robot_done=task.robot_done)
        decision = participant.decide(view)
        hand_target = np.asarray(decision.hand_target, dtype=float)
        # 4. the scheduler reads the tracked hand and commands the stamping arm
        obs = Observation(t, tracked, RobotState(tool, tool_v, left_tool),
                          TaskState(task.stamped.copy(), task.tied.copy()))
        command = scheduler.act(obs)
        right.command_tool_velocity(np.asarray(command.tool_velocity_mps, dtype=float))
        # 5. task progress, distances, log
        task.update(t, tool, decision.tied_now)
        proximity.update()
        distance = proximity.hand_to_end_effectors()
        clearance = proximity.min_clearance()
        row = log.n
        log.floats[row] = (t, *hand, *tracked.position, *tool, *left_tool, distance.distance_m,
                           clearance.distance_m, np.linalg.norm(hand - previous_hand) / dt,
                           np.linalg.norm(tool_v))
        if command.belief is not None:
            log.belief[row] = command.belief
        log.ints[row] = (_box_or_minus_one(decision.goal_box), _box_or_minus_one(decision.tying_box),
                         _box_or_minus_one(command.goal_box), int(task.tied.sum()),
                         int(task.stamped.sum()))
        log.flags[row] = (task.human_done, task.robot_done)
        log.tracker_state.append(tracked.state)
        log.activity.append(decision.activity)
        log.n += 1
        previous_hand = hand
        if on_tick is not None:
            on_tick(Tick(i, t, world, hand, tracked, decision, command, distance.distance_m, task))
        if task.done:
            break
    frame = log.to_frame()
    metrics = episode_metrics(frame, metrics_config, dt, task.human_done_s, task.robot_done_s)
    info = {"stamp_times_s": task.stamp_times_s.tolist(), "tie_times_s": task.tie_times_s.tolist()}
    return TrialResult(metrics=metrics, log=frame, sim_steps=steps, info=info)


def run_trial(config: ExperimentConfig, participant: int, condition: str,
              on_tick: Callable[[Tick], None] | None = None, gui: bool = False) -> TrialResult:
    """Run participant ``participant`` of the study under scheduler ``condition``.

    Every random draw comes from seeds keyed by (study seed, participant,
    condition), so the result does not depend on which process runs it or when.
    """
    params = Population(config.human).sample(config.study.seed, participant)
    participant_rng, tracker_rng, scheduler_rng = (
        np.random.default_rng(s) for s in trial_seed_sequence(config.study.seed, participant, condition).spawn(3)
    )
    world = World(config.scene, config.robot, gui=gui)
    try:
        tracker = Tracker(config.tracker, tracker_rng, control_hz=config.episode.control_hz)
        task = GiftWrapTask(world.box_top_centres, world.scene.box_size_m,
                            world.robot.right.home_tool_position, config.task)
        person = Participant(params, participant_rng, world.box_top_centres,
                             world.human.rest_hand_position)
        scheduler = make_scheduler(condition, motion=config.motion, predictor=config.predictor,
                                   plan=config.plan, policy=config.policy)
        proximity = Proximity.from_world(world)
        return run_episode(world, person, tracker, scheduler, task, proximity, config.episode,
                           config.metrics, scheduler_rng, on_tick=on_tick)
    finally:
        world.close()
