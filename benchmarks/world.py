"""Time the simulated lab: building it, bare physics steps of the full scene, one control
period, and the per-tick calls of the robot arm and the human body.

Prints one row per measurement: the median over repeats of the time per call (and the
calls per second it allows), then the machine it ran on. Add a measurement by adding
a row to ``rows()``. Run from the repository root: ``python benchmarks/world.py`` (with
teaming installed) or ``PYTHONPATH=. python benchmarks/world.py``.
"""

from __future__ import annotations

import argparse
import itertools
from collections.abc import Callable

import numpy as np
import pybullet

from bench_timing import machine, per_call_us
from teaming.sim.proximity import Proximity
from teaming.sim.world import SceneConfig, World


def rows(world: World) -> list[tuple[str, Callable[[], object], int]]:
    """(name, one call, calls per batch) for every measurement in the running world."""
    client, right, human = world.client, world.robot.right, world.human
    sweep = itertools.cycle(np.linspace(world.human.rest_hand_position,
                                        world.box_top_centres[0] + (0.06, 0, 0.03), 100))
    heading = np.array([0.0, 0.05, 0.0])

    def command() -> None:
        right.command_tool_velocity(heading)

    proximity = Proximity.from_world(world)
    reach = itertools.cycle(np.linspace(world.human.rest_hand_position, right.tool_position() + (0.1, 0, 0), 100))

    def proximity_tick() -> None:
        proximity.update()
        proximity.hand_to_end_effectors()
        proximity.min_clearance()

    def reach_and_measure() -> None:
        human.set_hand_position(next(reach))
        proximity_tick()

    return [
        ("physics step, full scene (stepSimulation)", lambda: pybullet.stepSimulation(physicsClientId=client), 500),
        (_control_period_name(world), world.step_control_period, 100),
        ("right.command_tool_velocity", command, 500),
        ("right.tool_position + tool_velocity", lambda: (right.tool_position(), right.tool_velocity()), 1000),
        ("human.set_hand_position", lambda: human.set_hand_position(next(sweep)), 1000),
        ("human.hand_position", human.hand_position, 1000),
        ("proximity.update (FCL shapes from the link poses)", proximity.update, 1000),
        ("proximity.update + hand_to_end_effectors + min_clearance", proximity_tick, 1000),
        ("human.set_hand_position + the same, hand reaching to the stamp", reach_and_measure, 1000),
    ]


def _control_period_name(world: World) -> str:
    """The row name of one ``step_control_period``: kinematic arms run no physics step."""
    if world.kinematic_arms:
        return "control period (kinematic arms: one joint-state call, no physics step)"
    return f"control period ({world.substeps} physics steps)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="timed batches per row (median reported)")
    args = parser.parse_args()

    def build() -> None:
        World(SceneConfig(), control_hz=50.0).close()

    results = [("World(SceneConfig()) build + close", per_call_us(build, 5, max(3, args.repeats // 3))[0])]
    with World(SceneConfig(), control_hz=50.0) as world:
        for name, call, n_calls in rows(world):
            world.robot.reset_to_home()
            results.append((name, per_call_us(call, n_calls, args.repeats)[0]))
    width = max(len(name) for name, _ in results)
    print(f"{'measurement':<{width}}  {'median us/call':>14}  {'calls/s':>10}")
    for name, us in results:
        print(f"{name:<{width}}  {us:>14.1f}  {1e6 / us:>10.0f}")
    control = dict(results)[_control_period_name(world)]
    print(f"simulated time per wall time, bare scene: {world.control_dt_s * 1e6 / control:.1f}x real time")
    print(machine(numpy=np.__version__, pybullet=str(pybullet.getAPIVersion())))


if __name__ == "__main__":
    main()
