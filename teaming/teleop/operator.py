"""The simulated teleoperator: a noisy, near-optimal user steering the arm to their own goal.

Model (docs/teleop.md gives the sources): the user knows their goal (fixed per
episode) and steers its least-cost target through the device. They see the world
``reaction_time_s`` late, misjudge the target's pose by a per-episode perception error,
and push the stick in proportion to the remaining time-to-go, at full deflection
when more than ``slowdown_time_s`` away (so a late view overshoots). Joystick noise
is an AR(1) process. They watch the robot's own contribution (the executed twist
minus theirs): where it already moves their way they push less (``reliance``), where
it moves against them they push back (``correction_gain``). With modal control they
steer one mode at a time and switch (a press costs the switch time) only when the
active mode's remaining time-to-go is below ``switch_ratio`` of the best other mode's,
counting a mode the robot is visibly handling as ``1 - reliance`` of its size. Within
their tolerance they close the hand (grasping) or hold the button (feeding).
"""

from __future__ import annotations

from collections import deque
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from teaming.schema import Range, check_fields, param
from teaming.seeds import participant_seed_sequence
from teaming.teleop.interface import OperatorAction, saturate
from teaming.teleop.pose import PoseTargets, turn_vectors

_PARAMETERS = ("reaction_time_s", "slowdown_time_s", "input_noise", "reliance", "correction_gain",
               "switch_ratio", "perception_error_m", "perception_error_rad", "align_tolerance_m",
               "align_tolerance_rad", "persistence_per_s", "patience_s")
# Valid range of each sampled parameter: draws are clipped into it.
_BOUNDS = {
    "reaction_time_s": (0.05, 1.0), "slowdown_time_s": (0.1, 3.0), "input_noise": (0.0, 0.5),
    "reliance": (0.0, 1.0), "correction_gain": (0.0, 3.0), "switch_ratio": (0.05, 0.95),
    "perception_error_m": (0.0, 0.02), "perception_error_rad": (0.0, 0.3),
    "align_tolerance_m": (0.002, 0.03), "align_tolerance_rad": (0.02, 0.4),
    "persistence_per_s": (0.0, 5.0), "patience_s": (0.5, 20.0),
}
_UNITS = {"reaction_time_s": "s", "slowdown_time_s": "s", "perception_error_m": "m",
          "perception_error_rad": "rad", "align_tolerance_m": "m", "align_tolerance_rad": "rad",
          "persistence_per_s": "1/s", "patience_s": "s"}
_SD = Range(0, math.inf, what="a spread")


def _mean(parameter: str) -> Range:
    """The range of a parameter's population mean: the parameter's own valid range."""
    low, high = _BOUNDS[parameter]
    return Range(low, high, _UNITS.get(parameter, ""), "a mean")


@dataclass(frozen=True)
class OperatorParams:
    """One participant's parameters (see the module docstring for what each does)."""

    reaction_time_s: float
    slowdown_time_s: float
    input_noise: float
    reliance: float
    correction_gain: float
    switch_ratio: float
    perception_error_m: float
    perception_error_rad: float
    align_tolerance_m: float
    align_tolerance_rad: float
    persistence_per_s: float = 1.0
    patience_s: float = 4.0
    noise_correlation_s: float = 0.3
    deadzone: float = 0.05


@dataclass(frozen=True)
class OperatorConfig:
    """The population of simulated teleoperators ([operator] section): a normal per
    parameter (mean, SD), each draw clipped into the parameter's valid range."""

    reaction_time_s_mean: float = param(0.3, _mean("reaction_time_s"))
    """Seeing-to-acting delay, s (visuomotor reaction times are 0.2-0.4 s)."""
    reaction_time_s_sd: float = param(0.05, _SD)
    """Its spread across participants."""
    slowdown_time_s_mean: float = param(0.6, _mean("slowdown_time_s"))
    """Time-to-go under which the stick is eased off in proportion, s."""
    slowdown_time_s_sd: float = param(0.15, _SD)
    """Its spread."""
    input_noise_mean: float = param(0.1, _mean("input_noise"))
    """SD of the joystick noise while steering, in full deflections."""
    input_noise_sd: float = param(0.03, _SD)
    """Its spread."""
    reliance_mean: float = param(0.6, _mean("reliance"))
    """How much of the robot's helpful motion the user leaves to it (0: none, 1: all)."""
    reliance_sd: float = param(0.2, _SD)
    """Its spread (the paper: some users let the robot work, others fought it)."""
    correction_gain_mean: float = param(1.0, _mean("correction_gain"))
    """How strongly the user pushes against robot motion away from their goal."""
    correction_gain_sd: float = param(0.3, _SD)
    """Its spread."""
    switch_ratio_mean: float = param(0.4, _mean("switch_ratio"))
    """Switch mode when the active mode's remaining motion is below this fraction of another's."""
    switch_ratio_sd: float = param(0.1, _SD)
    """Its spread."""
    perception_error_m_mean: float = param(0.003, _mean("perception_error_m"))
    """SD per horizontal axis of the user's misjudgement of the target position, m (drawn per episode)."""
    perception_error_m_sd: float = param(0.001, _SD)
    """Its spread."""
    perception_error_rad_mean: float = param(0.05, _mean("perception_error_rad"))
    """SD per axis of the user's misjudgement of the target orientation, rad (per episode)."""
    perception_error_rad_sd: float = param(0.02, _SD)
    """Its spread."""
    align_tolerance_m_mean: float = param(0.007, _mean("align_tolerance_m"))
    """The user acts (close / acquire) when they judge the position this close, m."""
    align_tolerance_m_sd: float = param(0.002, _SD)
    """Its spread."""
    align_tolerance_rad_mean: float = param(0.12, _mean("align_tolerance_rad"))
    """... and the orientation this close, rad."""
    align_tolerance_rad_sd: float = param(0.03, _SD)
    """Its spread."""
    persistence_per_s_mean: float = param(1.0, _mean("persistence_per_s"))
    """How fast the user's push grows while the target is not reached (an integral effort, per s)."""
    persistence_per_s_sd: float = param(0.3, _SD)
    """Its spread."""
    patience_s_mean: float = param(4.0, _mean("patience_s"))
    """Nearly aligned (within twice the tolerances) this long, the user acts anyway, s."""
    patience_s_sd: float = param(1.0, _SD)
    """Its spread."""
    noise_correlation_s: float = param(0.3, Range(0, math.inf, "s", "a duration", open_low=True))
    """Correlation time of the joystick noise (every participant), s."""
    deadzone: float = param(0.05, Range(0, 1, what="a deflection", open_high=True))
    """Deflections smaller than this are not made (the user lets go of the stick)."""

    def __post_init__(self) -> None:
        check_fields(self)


def operator_rng(study_seed: int, participant: int) -> np.random.Generator:
    """The Generator of participant ``participant``'s parameters: the first child of their seed sequence."""
    return np.random.default_rng(participant_seed_sequence(study_seed, participant).spawn(1)[0])


def sample_operator(config: OperatorConfig, study_seed: int, participant: int) -> OperatorParams:
    """Participant ``participant``'s parameters, deterministic in the arguments."""
    rng = operator_rng(study_seed, participant)
    values = {}
    for parameter in _PARAMETERS:
        low, high = _BOUNDS[parameter]
        draw = rng.normal(getattr(config, f"{parameter}_mean"), getattr(config, f"{parameter}_sd"))
        values[parameter] = float(min(max(draw, low), high))
    return OperatorParams(**values, noise_correlation_s=config.noise_correlation_s, deadzone=config.deadzone)


@dataclass(frozen=True)
class OperatorView:
    """What the user sees at one tick: the end effector's pose, the robot's own contribution
    to the last executed twist (6,), the device's mode and whether a switch is under way."""

    position_m: NDArray[np.float64]
    rotation: NDArray[np.float64]
    assistance: NDArray[np.float64]
    mode: int
    busy: bool


class SimulatedOperator:
    """One participant steering one episode toward ``goal`` of ``targets`` (true poses).

    ``speeds`` (6,) are the device's full-deflection speeds per twist component;
    ``modes`` its modes' twist components; ``can_switch`` whether the device switches
    modes; ``input_counts`` False when the method ignores input (the user then neither
    switches nor presses: the robot acts alone); ``trigger`` "close" or "hold"."""

    def __init__(self, params: OperatorParams, targets: PoseTargets, goal: int, speeds: NDArray[np.float64],
                 modes: tuple[tuple[int, ...], ...], trigger: str, dt_s: float, rng: np.random.Generator,
                 input_counts: bool = True) -> None:
        self.params, self.goal, self.dt_s, self.rng = params, goal, dt_s, rng
        self.speeds, self.modes, self.trigger, self.input_counts = speeds, modes, trigger, input_counts
        real = targets.mask[goal]
        bias = np.zeros(3)
        bias[:2] = rng.normal(0.0, params.perception_error_m, size=2)
        self.target_positions = targets.positions_m[goal][real] + bias
        tilt = rng.normal(0.0, params.perception_error_rad, size=3)
        self.target_rotations = Rotation.from_rotvec(tilt).as_matrix() @ targets.rotations[goal][real]
        self.delay_ticks = int(round(params.reaction_time_s / dt_s))
        self.views: deque[OperatorView] = deque(maxlen=self.delay_ticks + 1)
        self.noise = np.zeros(len(modes[0]))
        self.noise_decay = math.exp(-dt_s / params.noise_correlation_s)
        self.holding = False
        self.turns = any(i >= 3 for mode in modes for i in mode)
        self.effort = np.zeros(len(modes[0]))
        self.effort_mode = -1
        self.near_s = 0.0

    def time_to_go(self, view: OperatorView) -> NDArray[np.float64]:
        """Per twist component, the time (s) full deflection needs to reach the perceived target (6,)."""
        offsets = self.target_positions - view.position_m
        traces = np.einsum("kij,ij->k", self.target_rotations, view.rotation)
        angles = np.arccos(np.clip(0.5 * (traces - 1.0), -1.0, 1.0))
        # The user aims for the target they can reach soonest (largest per-axis time).
        times = np.maximum(np.abs(offsets).max(axis=1) / self.speeds[0], angles / self.speeds[3])
        k = int(times.argmin())
        turn = turn_vectors(view.rotation, self.target_rotations[k:k + 1])[0]
        return np.concatenate((offsets[k], turn)) / self.speeds

    def decide(self, view: OperatorView) -> OperatorAction:
        """The user's action this tick, from the view ``reaction_time_s`` ago."""
        self.views.append(view)
        seen = self.views[0]
        p = self.params
        n_axes = len(self.modes[0])
        if view.busy:
            return OperatorAction(np.zeros(n_axes))
        tau = self.time_to_go(seen)
        self.near_s = self.near_s + self.dt_s if self._aligned(tau, 2.0) else 0.0
        # Acting needs the hand (as seen) about still: nobody closes on a target flying past.
        still = len(self.views) < 2 or float(np.linalg.norm(self.views[1].position_m - seen.position_m)) \
            < 0.2 * self.speeds[0] * self.dt_s
        if self.holding or still and (self._aligned(tau) or self.near_s >= p.patience_s):
            if self.input_counts:
                self.holding = self.trigger == "hold"
                return OperatorAction(np.zeros(n_axes), hold=self.trigger == "hold", close=self.trigger == "close")
            return OperatorAction(np.zeros(n_axes))
        help_ = seen.assistance / self.speeds
        mode = view.mode   # the user knows their mode now; the world they see late
        if self.input_counts and len(self.modes) > 1:
            remaining = np.array([self._remaining(tau, help_, m) for m in range(len(self.modes))])
            # A switch costs presses, so the user switches only to a mode whose error is
            # beyond what they would accept at the end (their tolerance), while they finish
            # the active mode more finely (half the tolerance): a hysteresis, so an error
            # they would acquire with never pulls them into another mode.
            others = [m for m in range(len(self.modes)) if m != mode and not self._mode_done(tau, m, 1.0)]
            if others:
                best = others[int(remaining[others].argmax())]
                if self._mode_done(tau, mode) or remaining[mode] < p.switch_ratio * remaining[best]:
                    return OperatorAction(np.zeros(n_axes), switch=True)
        components = list(self.modes[view.mode])
        wanted = tau[components]
        size = math.sqrt(float(wanted @ wanted))
        wanted = wanted / max(p.slowdown_time_s, size)
        robot = help_[components]
        helping = robot * wanted > 0.0
        axes = np.where(helping, np.sign(wanted) * np.maximum(0.0, np.abs(wanted) - p.reliance * np.abs(robot)),
                        wanted - p.correction_gain * robot)
        # Integral effort: a push that grows while the (perceived) target is not reached,
        # so a steady pull of the robot elsewhere is eventually overcome; it restarts in a new mode.
        if view.mode != self.effort_mode:
            self.effort, self.effort_mode = np.zeros(n_axes), view.mode
        # The push builds up only while the hand (as seen) is stuck, far slower than the stick
        # asks, and fades otherwise; an axis whose target now lies the other way drops it.
        seen_speed = 0.0 if len(self.views) < 2 else \
            float(np.linalg.norm(self.views[1].position_m - seen.position_m)) / self.dt_s
        asked = float(np.linalg.norm(wanted)) * self.speeds[0]
        self.effort = np.where(self.effort * wanted < 0.0, 0.0, self.effort)
        if seen_speed < 0.3 * asked:
            self.effort = saturate(self.effort + p.persistence_per_s * self.dt_s * wanted)
        else:
            self.effort = self.effort * max(0.0, 1.0 - 2.0 * self.dt_s)
        axes = axes + self.effort
        self.noise = self.noise_decay * self.noise + math.sqrt(1.0 - self.noise_decay ** 2) * p.input_noise * \
            self.rng.standard_normal(n_axes)
        magnitude = math.sqrt(float(axes @ axes))
        if magnitude < p.deadzone:
            return OperatorAction(np.zeros(n_axes))
        axes = axes + self.noise
        magnitude = math.sqrt(float(axes @ axes))
        return OperatorAction(axes / magnitude if magnitude > 1.0 else axes)

    def _aligned(self, tau: NDArray[np.float64], factor: float = 1.0) -> bool:
        translation = float(np.linalg.norm(tau[:3] * self.speeds[:3]))
        rotation = float(np.linalg.norm(tau[3:] * self.speeds[3:]))
        # An orientation the user cannot change themselves (grasping) is judged twice as loosely.
        turn_factor = factor if self.turns else 2.0 * factor
        return (translation < factor * self.params.align_tolerance_m
                and rotation < turn_factor * self.params.align_tolerance_rad)

    def _mode_done(self, tau: NDArray[np.float64], mode: int, factor: float = 0.5) -> bool:
        """Mode ``mode``'s components are within ``factor`` times the user's tolerances
        (0.5: finished in the active mode; 1: not worth switching to)."""
        linear = [i for i in self.modes[mode] if i < 3]
        angular = [i for i in self.modes[mode] if i >= 3]
        translation = float(np.linalg.norm(tau[linear] * self.speeds[linear])) if linear else 0.0
        rotation = float(np.linalg.norm(tau[angular] * self.speeds[angular])) if angular else 0.0
        return (translation < factor * self.params.align_tolerance_m
                and rotation < factor * self.params.align_tolerance_rad)

    def _remaining(self, tau: NDArray[np.float64], help_: NDArray[np.float64], mode: int) -> float:
        """Mode ``mode``'s remaining time-to-go, discounted when the robot visibly handles it."""
        part = tau[list(self.modes[mode])]
        size = math.sqrt(float(part @ part))
        if size == 0.0:
            return 0.0
        progress = float(help_[list(self.modes[mode])] @ part) / size
        return size * (1.0 - self.params.reliance) if progress > 0.2 else size
