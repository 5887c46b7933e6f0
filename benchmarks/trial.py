"""Per-tick cost of a default trial, beside the bare dynamic scene and the floor, in one run.

Three figures, each a median over repeats (``bench_timing.per_call_us``), in microseconds
per control tick:

- **trial**: participant 0 of the default ``ExperimentConfig`` under each registered
  scheduler, its tick loop (``run_episode``) over its ticks; the world comes from
  ``build_trial`` as a study's trials get it (one PyBullet client per process, reset);
- **bare dynamic**: the same scene with ``[scene] arm_dynamics = "dynamic"``, nothing
  but ``World.step_control_period()`` (``physics_hz / control_hz`` = 5 physics steps per
  tick: the reference of issue 17);
- **floor**: the PyBullet and FCL calls a tick needs and nothing else: both arms' and
  the person's joint states set, the hand and both tool links read, the stamp arm's
  joint states and Jacobian read, every moving link of HERB and the person read for the
  distance shapes, each shape placed in FCL and two FCL distance queries.

The goal (``DESIGN.md``): trial <= 0.6 x bare dynamic; the ratio is printed. Then the
machine. Prints figures only. Run from the repository root: ``python benchmarks/trial.py``
(``--quick``: one repeat).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from teaming.sim.quiet_import import import_pybullet_quietly  # noqa: E402

import_pybullet_quietly()

import fcl  # noqa: E402
import numpy as np  # noqa: E402
import pybullet  # noqa: E402

from bench_timing import machine, per_call_us  # noqa: E402
from teaming.config import ExperimentConfig  # noqa: E402
from teaming.episode import build_trial, make_condition_scheduler, run_episode  # noqa: E402
from teaming.schedulers.registry import available  # noqa: E402
from teaming.sim.proximity import Proximity  # noqa: E402
from teaming.sim.world import World, close_idle_worlds  # noqa: E402

GOAL_RATIO = 0.6


def trial_us_per_tick(config: ExperimentConfig, condition: str) -> tuple[float, int]:
    """``(tick loop us per tick, ticks)`` of participant 0 under ``condition``."""
    scheduler = make_condition_scheduler(config, condition)
    parts = build_trial(config, 0, condition)
    try:
        start = time.perf_counter()
        result = run_episode(parts.trial, scheduler, parts.scheduler_rng)
        seconds = time.perf_counter() - start
    finally:
        parts.world.close()
    return seconds / len(result.log) * 1e6, len(result.log)


def bare_dynamic_us_per_tick(config: ExperimentConfig, repeats: int) -> float:
    """Median us of one ``step_control_period`` of the scene with physics-driven arms."""
    scene = dataclasses.replace(config.scene, arm_dynamics="dynamic")
    with World(scene, config.robot, control_hz=config.episode.control_hz) as world:
        return per_call_us(world.step_control_period, 200, repeats)[0]


def floor_us_per_tick(config: ExperimentConfig, repeats: int) -> float:
    """Median us of the PyBullet and FCL calls of one tick, on the default scene."""
    with World(config.scene, config.robot, control_hz=config.episode.control_hz) as world:
        client, herb, human = world.client, world.robot, world.human
        right = herb.right
        arm_joints = [*right.joint_indices, *herb.left.joint_indices]
        arm_states = [[s[0]] for s in pybullet.getJointStates(herb.body_id, arm_joints, physicsClientId=client)]
        movable = [j for j in range(pybullet.getNumJoints(herb.body_id, physicsClientId=client))
                   if pybullet.getJointInfo(herb.body_id, j, physicsClientId=client)[2] != pybullet.JOINT_FIXED]
        zeros = [0.0] * len(movable)
        human_joints = list(range(pybullet.getNumJoints(human.body_id, physicsClientId=client)))
        human_movable = [j for j in human_joints
                         if pybullet.getJointInfo(human.body_id, j, physicsClientId=client)[2] != pybullet.JOINT_FIXED]
        human_states = [[s[0]] for s in pybullet.getJointStates(human.body_id, human_movable, physicsClientId=client)]
        base = pybullet.getBasePositionAndOrientation(human.body_id, physicsClientId=client)
        herb_links = list(range(pybullet.getNumJoints(herb.body_id, physicsClientId=client)))
        proximity = Proximity.from_world(world)
        n_shapes = proximity.n_human_shapes + proximity.n_robot_shapes
        objects = [fcl.CollisionObject(fcl.Capsule(0.04, 0.1)) for _ in range(n_shapes)]
        rotation, translation = np.eye(3), np.zeros(3)

        def tick() -> None:
            pybullet.resetJointStatesMultiDof(herb.body_id, arm_joints, arm_states, physicsClientId=client)
            pybullet.resetBasePositionAndOrientation(human.body_id, *base, physicsClientId=client)
            pybullet.resetJointStatesMultiDof(human.body_id, human_movable, human_states, physicsClientId=client)
            pybullet.getLinkState(human.body_id, human.hand_link_index, computeForwardKinematics=1,
                                  physicsClientId=client)
            pybullet.getLinkStates(herb.body_id, [right.tool_link_index, herb.left.tool_link_index],
                                   computeLinkVelocity=1, computeForwardKinematics=1, physicsClientId=client)
            q = [s[0] for s in pybullet.getJointStates(herb.body_id, movable, physicsClientId=client)]
            pybullet.calculateJacobian(herb.body_id, right.tool_link_index, [0.0, 0.0, 0.0], q, zeros, zeros,
                                       physicsClientId=client)
            pybullet.getLinkStates(herb.body_id, herb_links, computeForwardKinematics=1, physicsClientId=client)
            pybullet.getLinkStates(human.body_id, human_joints, computeForwardKinematics=1, physicsClientId=client)
            for shape in objects:
                shape.setTransform(fcl.Transform(rotation, translation))
            for _ in range(2):
                fcl.distance(objects[0], objects[-1], fcl.DistanceRequest(), fcl.DistanceResult())

        return per_call_us(tick, 500, repeats)[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs per figure; medians are printed")
    parser.add_argument("--quick", action="store_true", help="one repeat")
    args = parser.parse_args()
    repeats = 1 if args.quick else max(1, args.repeats)
    config = ExperimentConfig()
    conditions = available()
    runs: dict[str, list[float]] = {c: [] for c in conditions}
    ticks: dict[str, int] = {}
    bare, floor = [], []
    for _ in range(repeats):   # interleaved, so a busy spell hits every figure alike
        for condition in conditions:
            us, ticks[condition] = trial_us_per_tick(config, condition)
            runs[condition].append(us)
        bare.append(bare_dynamic_us_per_tick(config, 5))
        floor.append(floor_us_per_tick(config, 5))
    close_idle_worlds()
    bare_us, floor_us = statistics.median(bare), statistics.median(floor)
    print(f"default trial, participant 0, median of {repeats}; scene arm_dynamics = "
          f"{config.scene.arm_dynamics!r}, {config.episode.control_hz:g} Hz ticks")
    print(f"bare dynamic scene: {bare_us:8.1f} us/tick ({round(config.scene.physics_hz / config.episode.control_hz)}"
          f" physics steps of {config.scene.physics_hz:g} Hz per tick, nothing else)")
    print(f"floor:              {floor_us:8.1f} us/tick (the PyBullet and FCL calls of a tick)"
          f"  = {floor_us / bare_us:.2f}x bare")
    print(f"{'scheduler':<12} {'ticks':>6} {'us/tick':>8} {'trial/bare':>10} {'trial/floor':>11}")
    for condition in conditions:
        us = statistics.median(runs[condition])
        print(f"{condition:<12} {ticks[condition]:>6} {us:>8.1f} {us / bare_us:>9.2f}x {us / floor_us:>10.2f}x")
    print(f"goal: trial/bare at most {GOAL_RATIO}x")
    print(machine(numpy=np.__version__, **{"pybullet API": str(pybullet.getAPIVersion())}))


if __name__ == "__main__":
    main()
