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
    RobotCommand,
    RobotState,
    Scheduler,
    TaskState,
    TaskView,
)
from teaming.schedulers.registry import make_for
from teaming.seeds import trial_seed_sequence
from teaming.sim.proximity import Proximity
from teaming.sim.tracker import Tracker
from teaming.sim.world import World, world_for_trial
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
    command: RobotCommand
    distance_m: float
    task: GiftWrapTask


class Trial:
    """One trial, advanced a control tick at a time by whoever chooses the robot's command.

    ``begin_tick()`` runs steps 1-3 of the tick and returns the scheduler's
    ``Observation``; ``end_tick(command)`` applies the command and runs step 5.
    ``run_episode`` drives it with a scheduler; a learning environment drives
    it with an agent's actions. The same code path either way.
    """

    def __init__(self, world: World, participant: Participant, tracker: Tracker, task: GiftWrapTask,
                 proximity: Proximity, episode: EpisodeConfig, metrics_config: MetricsConfig):
        self.world, self.participant, self.tracker = world, participant, tracker
        self.task, self.proximity = task, proximity
        self.episode, self.metrics_config = episode, metrics_config
        self.dt_s = 1.0 / episode.control_hz
        self.substeps = world.substeps
        self.max_ticks = int(math.ceil(episode.time_limit_s / self.dt_s - 1e-9))
        self.log = EpisodeLog(self.max_ticks, task.n_boxes)
        self.view = task_view(world, task, self.dt_s)
        self.sim_steps = 0
        self.ticks = 0
        self._hand_target = np.asarray(world.human.hand_position(), dtype=float)
        self._previous_hand = self._hand_target.copy()
        self._pending: tuple[Any, ...] | None = None

    @property
    def over(self) -> bool:
        """Both parties done, or the time limit reached."""
        return self.task.done or self.ticks >= self.max_ticks

    def begin_tick(self) -> Observation:
        """Physics, tracker and participant for the next tick; the scheduler's observation."""
        if self._pending is not None:
            raise RuntimeError("begin_tick() called twice without end_tick()")
        if self.over:
            raise RuntimeError("the trial is over")
        world, task = self.world, self.task
        t = (self.ticks + 1) * self.dt_s
        # 1. physics, with the body at the hand position chosen last tick
        world.human.set_hand_position(self._hand_target)
        world.step_control_period()
        self.sim_steps += self.substeps
        hand = np.asarray(world.human.hand_position(), dtype=float)
        # 2. what the robot sees
        tracked = self.tracker.observe(t, hand)
        # 3. the participant decides from the true world
        tool_positions, tool_velocities, hand_points = world.robot.hand_states()   # rows: right, left
        tool, tool_v, left_tool = tool_positions[0].copy(), tool_velocities[0].copy(), tool_positions[1].copy()
        stamped, tied = task.stamped.copy(), task.tied.copy()
        decision = self.participant.decide(ParticipantView(
            t_s=t, dt_s=self.dt_s, hand_position=hand,
            robot_tool_positions=tool_positions, robot_tool_velocities=tool_velocities,
            box_top_centres=world.box_top_centres, tied=tied, stamped=stamped,
            robot_done=task.robot_done, robot_hand_points=hand_points))
        self._hand_target = np.asarray(decision.hand_target, dtype=float)
        obs = Observation(t, tracked, RobotState(tool, tool_v, left_tool), TaskState(stamped, tied))
        self._pending = (t, hand, tracked, decision, tool, tool_v, left_tool)
        return obs

    def end_tick(self, command: RobotCommand) -> Tick:
        """4. apply the robot command; 5. task progress, distances, the log row."""
        if self._pending is None:
            raise RuntimeError("end_tick() called without begin_tick()")
        t, hand, tracked, decision, tool, tool_v, left_tool = self._pending
        self._pending = None
        task, log = self.task, self.log
        self.world.robot.right.command_tool_velocity(np.asarray(command.tool_velocity_mps, dtype=float))
        task.update(t, tool, decision.tied_now)
        self.proximity.update()
        distance = self.proximity.hand_to_end_effectors()
        clearance = self.proximity.min_clearance()
        row = log.n
        floats = log.floats[row]
        floats[0] = t
        floats[1:4] = hand
        floats[4:7] = tracked.position
        floats[7:10] = tool
        floats[10:13] = left_tool
        step = hand - self._previous_hand
        # math.sqrt(v.dot(v)) is what np.linalg.norm computes for a vector, without its overhead
        floats[13:] = (distance.distance_m, clearance.distance_m,
                       math.sqrt(step.dot(step)) / self.dt_s, math.sqrt(tool_v.dot(tool_v)))
        if command.belief is not None:
            log.belief[row] = command.belief
        log.ints[row] = (_box_or_minus_one(decision.goal_box), _box_or_minus_one(decision.tying_box),
                         _box_or_minus_one(command.goal_box), int(task.tied.sum()),
                         int(task.stamped.sum()))
        log.flags[row] = (task.human_done, task.robot_done)
        log.tracker_state.append(tracked.state)
        log.activity.append(decision.activity)
        log.n += 1
        self._previous_hand = hand
        tick = Tick(self.ticks, t, self.world, hand, tracked, decision, command,
                    distance.distance_m, task)
        self.ticks += 1
        return tick

    def result(self) -> TrialResult:
        """The log and metrics of the ticks run so far."""
        frame = self.log.to_frame()
        metrics = episode_metrics(frame, self.metrics_config, self.dt_s, self.task.human_done_s,
                                  self.task.robot_done_s)
        info = {"stamp_times_s": self.task.stamp_times_s.tolist(),
                "tie_times_s": self.task.tie_times_s.tolist()}
        return TrialResult(metrics=metrics, log=frame, sim_steps=self.sim_steps, info=info)


def run_episode(trial: Trial, scheduler: Scheduler, scheduler_rng: np.random.Generator,
                on_tick: Callable[[Tick], None] | None = None) -> TrialResult:
    """Run ``trial`` with ``scheduler`` to completion or its time limit; its log and metrics.

    ``on_tick``, if given, is called at the end of every tick (after logging).
    """
    scheduler.reset(trial.view, scheduler_rng)
    while not trial.over:
        obs = trial.begin_tick()
        tick = trial.end_tick(scheduler.act(obs))
        if on_tick is not None:
            on_tick(tick)
    return trial.result()


@dataclass
class TrialParts:
    """Everything one trial is built from, before any tick (see ``build_trial``)."""

    trial: Trial
    world: World
    params: Any
    scheduler_rng: np.random.Generator


def build_trial(config: ExperimentConfig, participant: int, condition: str,
                gui: bool = False) -> TrialParts:
    """The world, participant, tracker and task of one trial, seeded from (seed, participant, condition).

    Every random draw comes from seeds keyed by (study seed, participant,
    condition), so the result does not depend on which process runs it or when.
    The caller owns ``parts.world`` and must close it (which hands the PyBullet client back
    for the process's next trial: ``teaming.sim.world.world_for_trial``).
    """
    config.tracker.validate_against(config.episode.control_hz)
    params = Population(config.human).sample(config.study.seed, participant)
    participant_rng, tracker_rng, scheduler_rng = (
        np.random.default_rng(s) for s in trial_seed_sequence(config.study.seed, participant, condition).spawn(3)
    )
    world = world_for_trial(config.scene, config.robot, gui=gui, control_hz=config.episode.control_hz)
    try:
        tracker = Tracker(config.tracker, tracker_rng, control_hz=config.episode.control_hz)
        task = GiftWrapTask(world.box_top_centres, world.scene.box_size_m,
                            world.robot.right.home_tool_position, config.task)
        person = Participant(params, participant_rng, world.box_top_centres,
                             world.human.rest_hand_position)
        proximity = Proximity.from_world(world)
        trial = Trial(world, person, tracker, task, proximity, config.episode, config.metrics)
    except BaseException:
        world.close()
        raise
    return TrialParts(trial, world, params, scheduler_rng)


def make_condition_scheduler(config: ExperimentConfig, condition: str) -> Scheduler:
    """The scheduler registered as ``condition``, built with the experiment's configs."""
    return make_for(condition, config)


def run_trial(config: ExperimentConfig, participant: int, condition: str,
              on_tick: Callable[[Tick], None] | None = None, gui: bool = False) -> TrialResult:
    """Run participant ``participant`` of the study under scheduler ``condition``."""
    scheduler = make_condition_scheduler(config, condition)
    parts = build_trial(config, participant, condition, gui=gui)
    try:
        return run_episode(parts.trial, scheduler, parts.scheduler_rng, on_tick=on_tick)
    finally:
        parts.world.close()
