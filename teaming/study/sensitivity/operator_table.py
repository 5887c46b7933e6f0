"""The operator factor tables of the teleoperation studies: the assumptions about the simulated
teleoperator, the mixture of operator kinds, the robot's bite detection and its assistance speeds,
each with its range, unit and source.

The ``[operator]`` factors move a population mean (``<parameter>_mean``; the SD is kept
and an operator kind's scale multiplies both, teaming/teleop/operator_population.py), so
every kind moves with it. Ranges come from docs/teleop.md (the default means and SDs, the
visuomotor reaction times, the operator kinds' scales, the bite-detection ranges, the
authors' speed caps) or are ``[prior]``: the default halved and doubled, or the default
+- two of its population SDs. None was chosen by looking at an outcome. A factor that the
task never reads is left out of its table (grasping has no modes and no bites), so its
screen spends no study on it. To add a factor, append a :class:`Factor` here: the tests
run ``check_factors`` over both teleop experiments.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from teaming.study.sensitivity.factors import Factor
from teaming.teleop.methods import SPEED_CAPS

_HALVED_DOUBLED = "[prior]; the default {default} halved and doubled"
_TWO_SD = "[prior]; the default {default} +- two population SDs ({sd})"
_WEIGHT = ("[prior]; the kind's mixture weight from none to three times the default 0.15, the other weights kept "
           "(shares are the weights over their sum)")

COMMON_FACTORS: tuple[Factor, ...] = (
    # [operator] population means of the decision model (docs/teleop.md, "The simulated user")
    Factor("reaction_time_s", "operator.reaction_time_s_mean", 0.2, 0.6, "s",
           "[prior]; from the low end of visuomotor reaction times (0.2-0.4 s, docs/teleop.md) to the laggy "
           "kind's 2 x 0.3 s"),
    Factor("slowdown_time_s", "operator.slowdown_time_s_mean", 0.3, 1.2, "s",
           _HALVED_DOUBLED.format(default="0.6 s")),
    Factor("input_noise", "operator.input_noise_mean", 0.05, 0.2, "deflection",
           "[prior]; from half the default 0.1 to the noisy kind's 2 x 0.1 (Reddy et al. 2018's noisy pilot)"),
    Factor("reliance", "operator.reliance_mean", 0.0, 0.95, "share of the robot's help",
           "the kinds' own means: from fights_it's 0 to lets_robot_work's 0.95 (docs/teleop.md, 'Operator kinds')"),
    Factor("correction_gain", "operator.correction_gain_mean", 0.5, 2.0, "-",
           _HALVED_DOUBLED.format(default="1.0")),
    Factor("perception_error_m", "operator.perception_error_m_mean", 0.0015, 0.0045, "m",
           "[prior]; from half the default 3 mm to the noisy kind's 1.5 x 3 mm"),
    Factor("perception_error_rad", "operator.perception_error_rad_mean", 0.025, 0.075, "rad",
           "[prior]; from half the default 0.05 rad to the noisy kind's 1.5 x 0.05 rad"),
    Factor("align_tolerance_m", "operator.align_tolerance_m_mean", 0.003, 0.011, "m",
           _TWO_SD.format(default="7 mm", sd="2 mm")),
    Factor("align_tolerance_rad", "operator.align_tolerance_rad_mean", 0.06, 0.18, "rad",
           _TWO_SD.format(default="0.12 rad", sd="0.03 rad")),
    Factor("persistence_per_s", "operator.persistence_per_s_mean", 0.5, 2.0, "1/s",
           _HALVED_DOUBLED.format(default="1.0 /s")),
    Factor("patience_s", "operator.patience_s_mean", 2.0, 8.0, "s", _HALVED_DOUBLED.format(default="4 s")),
    Factor("lag_repeat_probability", "operator.lag_repeat_probability", 0.25, 0.75, "per tick",
           "[prior]; the laggy kind's default 0.5 +- 0.25 (Schaff & Walter 2020's laggy pilot repeats its "
           "previous action)"),
    # [operator] who the users are: one kind or the mixture, and the mixture's weights
    Factor("population", "operator.population", 0.0, 1.0, "-",
           "issue 21: the first model's one kind of operator (near_optimal) against the default mixture of kinds",
           choices=("mixture", "near_optimal")),
    Factor("weight_noisy", "operator.weight_noisy", 0.0, 0.45, "weight", _WEIGHT),
    Factor("weight_laggy", "operator.weight_laggy", 0.0, 0.45, "weight", _WEIGHT),
    Factor("weight_lets_robot_work", "operator.weight_lets_robot_work", 0.0, 0.45, "weight", _WEIGHT),
    Factor("weight_fights_it", "operator.weight_fights_it", 0.0, 0.45, "weight", _WEIGHT),
    # [assist] the robot's prediction and speeds
    Factor("prediction_scale", "assist.prediction_scale", 1.0, 32.0, "-",
           "[prior]; from the scenario's 1.0 (grasping's) to about three times feeding's maximum-likelihood "
           "10.2 (docs/teleop.md, 'The predictor's temperature'; grasping's fit has no finite optimum)"),
    Factor("speed_caps", "assist.speed_caps", 0.0, 1.0, "-",
           "docs/teleop.md, 'Assistance speed caps': the user's full deflection, or the authors' released code's",
           choices=SPEED_CAPS),
)
"""The factors both teleop tasks read, in the order ``--list-factors`` prints them."""

FEEDING_ONLY_FACTORS: tuple[Factor, ...] = (
    # modal control: only the feeding device has modes
    Factor("switch_ratio", "operator.switch_ratio_mean", 0.2, 0.6, "-", _TWO_SD.format(default="0.4", sd="0.1")),
    Factor("switch_effort_s", "operator.switch_effort_s_mean", 0.0, 4.0, "s",
           "[prior]; from free presses (the first release's operator) to the rarely_switching kind's 4 x 1 s"),
    Factor("weight_rarely_switching", "operator.weight_rarely_switching", 0.0, 0.45, "weight", _WEIGHT),
    # [teleop] autonomy's failures: the robot's bite detection
    Factor("bite_localisation_error_m", "teleop.bite_localisation_error_m", 0.002, 0.010, "m",
           "[prior]; docs/teleop.md, 'Autonomy's failures': 2-10 mm against the fork's 12 mm spear radius"),
    Factor("bite_calibration_error_m", "teleop.bite_calibration_error_m", 0.0, 0.008, "m",
           "[prior]; docs/teleop.md, 'Autonomy's failures': 0-8 mm, one camera-to-arm calibration per session"),
)
"""The factors only the feeding task reads (modes, switch effort, bites)."""

OPERATOR_FACTORS: Mapping[str, tuple[Factor, ...]] = MappingProxyType({
    "teleop_grasping": COMMON_FACTORS,
    "teleop_feeding": COMMON_FACTORS + FEEDING_ONLY_FACTORS,
})
"""The factor table of each teleop scenario (``[study] scenario``)."""
