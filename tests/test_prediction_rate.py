"""The hand-goal predictor at the trial's control rate (25 Hz, 100 Hz), against a direct computation.

The oracle below is the per-tick cost of ``teaming.inference.cost`` written out
scalar by scalar from its formulas (V, the slope, Q = C + V, the 0.99 cap), not
the vectorised code under test. The step of the cost is the nominal hand
speed times the control period, which a scheduler must take from the
``TaskView`` it is reset with.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from teaming.config import experiment_from_dict
from teaming.episode import build_trial, make_condition_scheduler
from teaming.inference.restriction import gift_wrap_restriction
from teaming.schedulers.base import Observation, PredictorConfig, RobotState, TaskState, TaskView
from teaming.schedulers.prediction import HandGoalPredictor
from teaming.schedulers.registry import make
from teaming.sim.world import SceneConfig

TOPS = np.array([[0.9, y, 0.815] for y in (-0.45, -0.15, 0.15, 0.45)])
HOME = np.array([0.6, -0.35, 1.1])
HAND_SPEED_MPS = 0.5


class Hand:
    """A tracked hand sample."""

    def __init__(self, position: np.ndarray, state: str = "tracked"):
        self.position, self.state, self.age_s, self.new_sample = position, state, 0.0, True


def view(control_dt_s: float) -> TaskView:
    return TaskView(box_top_centres=TOPS, above_box=TOPS + [0, 0, 0.04], approach=TOPS + [0, 0, 0.15],
                    stamp_down=TOPS.copy(), home_tool_position=HOME, restricted=gift_wrap_restriction(4),
                    control_dt_s=control_dt_s, max_tool_speed_mps=0.5)


def hand_path(control_dt_s: float, duration_s: float = 0.75) -> list[np.ndarray]:
    """The hand toward box 2's tying point at 0.5 m/s, one position per tick, arriving and
    lingering briefly (within delta of it the step of the cost matters; far away it cancels)."""
    start = np.array([1.25, 0.3, 0.95])
    goal = TOPS[2] + np.array(PredictorConfig().target_offset_m)
    direction = (goal - start) / np.linalg.norm(goal - start)
    length = float(np.linalg.norm(goal - start))
    ticks = int(round(duration_s / control_dt_s))
    return [start + min(HAND_SPEED_MPS * i * control_dt_s, length) * direction for i in range(ticks + 1)]


def oracle_belief(path: list[np.ndarray], config: PredictorConfig, control_dt_s: float) -> list[float]:
    """The belief after ``path`` (one position per tick), scalar arithmetic from the cost's formulas."""
    L, delta, c = config.linear_slope, config.switch_distance_m, config.constant
    step_m = config.nominal_hand_speed_mps * control_dt_s
    targets = [[float(v) for v in top + np.array(config.target_offset_m)] for top in TOPS]

    def value(d: float) -> float:
        return L / (2 * delta) * d * d + c * d if d <= delta else (L + c) * d - L * delta / 2

    def slope(d: float) -> float:
        return L / delta * min(d, delta) + c

    log_belief = [math.log(0.25)] * 4
    for x, x_next in zip(path[:-1], path[1:]):
        for g, target in enumerate(targets):
            d, d_next = math.dist(x, target), math.dist(x_next, target)
            log_belief[g] += config.prediction_scale * (value(d) - (step_m * slope(d_next) + value(d_next)))
        top = max(log_belief)
        total = top + math.log(sum(math.exp(v - top) for v in log_belief))
        belief = [math.exp(v - total) for v in log_belief]
        best = belief.index(max(belief))
        cap = config.probability_cap
        if belief[best] > cap:  # a cap >= 0.5 clips the top goal only; the rest keep their ratios
            rest = sum(b for k, b in enumerate(belief) if k != best)
            belief = [cap if k == best else b * (1 - cap) / rest for k, b in enumerate(belief)]
        log_belief = [math.log(b) for b in belief]
    return [math.exp(v) for v in log_belief]


def scheduler_belief(name: str, path: list[np.ndarray], control_dt_s: float) -> np.ndarray:
    """The belief a scheduler reset with a ``TaskView`` at ``control_dt_s`` holds after ``path``."""
    scheduler = make(name)
    scheduler.reset(view(control_dt_s), np.random.default_rng(0))
    robot = RobotState(HOME.copy(), np.zeros(3), np.zeros(3))
    task = TaskState(np.zeros(4, dtype=bool), np.zeros(4, dtype=bool))
    for i, x in enumerate(path):
        scheduler.act(Observation(i * control_dt_s, Hand(x), robot, task))
    return scheduler.prediction.belief


@pytest.mark.parametrize("name", ["plan", "policy", "policy_fast"])
@pytest.mark.parametrize("control_hz", [25.0, 100.0])
def test_scheduler_belief_matches_the_oracle_at_its_control_rate(name: str, control_hz: float) -> None:
    dt = 1.0 / control_hz
    path = hand_path(dt)
    want = oracle_belief(path, PredictorConfig(), dt)
    np.testing.assert_allclose(scheduler_belief(name, path, dt), want, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("control_hz", [25.0, 100.0])
def test_the_oracle_tells_the_control_rate_apart(control_hz: float) -> None:
    """At 25 or 100 Hz the 50 Hz step gives another belief: the test above would catch a fixed 0.02 s."""
    dt = 1.0 / control_hz
    path = hand_path(dt)
    right, wrong = oracle_belief(path, PredictorConfig(), dt), oracle_belief(path, PredictorConfig(), 0.02)
    assert max(abs(a - b) for a, b in zip(right, wrong)) > 1e-3


def test_the_predictor_has_no_default_rate() -> None:
    with pytest.raises(TypeError):
        HandGoalPredictor(PredictorConfig(), TOPS)  # type: ignore[call-arg]
    with pytest.raises(ValueError, match="control_dt_s = 0"):
        HandGoalPredictor(PredictorConfig(), TOPS, 0.0)


@pytest.mark.parametrize(("control_hz", "overrides"), [
    (25.0, {"tracker": {"rate_hz": 25.0}}),
    (100.0, {"scene": {"physics_hz": 500.0}}),
])
def test_a_trial_hands_its_control_period_to_the_predictor(control_hz: float, overrides: dict) -> None:
    data = {"episode": {"control_hz": control_hz}, **overrides}
    if any(f.name == "control_hz" for f in dataclasses.fields(SceneConfig)):  # a second copy, while it lasts
        data["scene"] = {**data.get("scene", {}), "control_hz": control_hz}
    config = experiment_from_dict(data)
    scheduler = make_condition_scheduler(config, "policy")
    parts = build_trial(config, 0, "policy")
    try:
        scheduler.reset(parts.trial.view, parts.scheduler_rng)
        for _ in range(3):
            parts.trial.end_tick(scheduler.act(parts.trial.begin_tick()))
    finally:
        parts.world.close()
    assert scheduler.prediction.control_dt_s == pytest.approx(1.0 / control_hz, rel=1e-12)
    assert scheduler.prediction.cost.step_m == pytest.approx(PredictorConfig().nominal_hand_speed_mps / control_hz, rel=1e-12)
