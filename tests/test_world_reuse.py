"""One PyBullet client per process, reused between trials: trials stay independent.

``build_trial`` takes its world from ``world_for_trial``, which resets the world the last
trial handed back when the scene matches. The same trials run on fresh worlds, on one
reused world in one order and in the reverse order, must give identical per-tick logs,
with physics-driven arms (where the solver carries state between steps) and kinematic ones.
"""

from __future__ import annotations

import pybullet
import pytest

from log_fingerprint import fingerprint
from teaming.config import experiment_from_dict
from teaming.episode import run_trial
from teaming.sim.world import SceneConfig, close_idle_worlds, world_for_trial

TRIALS = [(0, "policy"), (1, "fixed"), (2, "plan")]


def config(arm_dynamics: str):
    # 6 s of each trial: long enough for the robot to reach and stamp the first box.
    return experiment_from_dict({"study": {"participants": 3, "seed": 0}, "episode": {"time_limit_s": 6.0},
                                 "scene": {"arm_dynamics": arm_dynamics}})


def run(cfg, trials, fresh: bool) -> tuple[dict, set[int]]:
    """Fingerprints of ``trials`` run in that order, and the ids of the worlds they ran in."""
    prints, worlds = {}, set()
    for participant, condition in trials:
        if fresh:
            close_idle_worlds()
        result = run_trial(cfg, participant, condition, on_tick=lambda tick: worlds.add(id(tick.world)))
        prints[(participant, condition)] = fingerprint(result.log)
    return prints, worlds


@pytest.mark.slow
@pytest.mark.parametrize("arm_dynamics", ["dynamic", "kinematic"])
def test_trials_on_a_reused_world_in_any_order_log_the_same_as_on_fresh_worlds(arm_dynamics):
    cfg = config(arm_dynamics)
    fresh, fresh_worlds = run(cfg, TRIALS, fresh=True)
    close_idle_worlds()
    forward, forward_worlds = run(cfg, TRIALS, fresh=False)
    backward, backward_worlds = run(cfg, TRIALS[::-1], fresh=False)
    close_idle_worlds()
    assert len(fresh_worlds) == len(TRIALS)
    assert len(forward_worlds) == 1 and backward_worlds == forward_worlds     # really reused
    for trial in TRIALS:
        assert forward[trial] == fresh[trial], trial
        assert backward[trial] == fresh[trial], trial


def test_a_world_is_reused_only_for_the_same_scene_and_rate():
    close_idle_worlds()
    first = world_for_trial(SceneConfig(), control_hz=50.0)
    client = first.client
    first.close()
    assert pybullet.getConnectionInfo(physicsClientId=client)["isConnected"] == 1   # handed back, not closed
    again = world_for_trial(SceneConfig(), control_hz=50.0)
    assert again is first and again.time_s == 0.0
    again.close()
    other = world_for_trial(SceneConfig(), control_hz=25.0)     # another rate: a new world
    assert other is not first and not first._connected     # the idle one is disconnected
    other.close()
    close_idle_worlds()
    assert pybullet.getConnectionInfo(physicsClientId=other.client)["isConnected"] == 0
