"""The named scenes of the replicated safety evaluation (issue 20): each a set of config overrides.

A scene is what a user changes about the lab, the sensor or the people, not the robot:
the row of boxes, the hand tracker, the population. Every scene runs the same three study
arms (``ARMS``): the paper's robots and ``policy_fast`` with ``[safety] mode = "off"``,
``policy`` under speed and separation monitoring, and the fast safe scheduler. How the set
was chosen (the ends and middle of what validation accepts, a Latin hypercube of the
tracker's axes): docs/safety.md, "The replicated evaluation".
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

Overrides = Mapping[str, Mapping[str, Any]]
"""``{section: {key: value}}``, applied on top of the paper's study (``load_experiment``'s overrides)."""


@dataclass(frozen=True)
class Scene:
    """One scene: its ``name``, its config ``overrides`` and ``why`` it is in the set (one line)."""

    name: str
    overrides: Overrides
    why: str


@dataclass(frozen=True)
class Arm:
    """One study per replicate and scene: the ``conditions`` it runs, the ``overrides`` it adds,
    the ``suffix`` its conditions carry in the table (``policy`` -> ``policy+ssm``), and whether it
    is the ``goal`` arm, the one issue 20's goals are judged on (it gets the larger replicate counts)."""

    name: str
    conditions: tuple[str, ...]
    overrides: Overrides
    suffix: str
    goal: bool = False


ARMS: Mapping[str, Arm] = MappingProxyType({
    "off": Arm("off", ("fixed", "plan", "policy", "policy_fast"), {}, ""),
    # [safety] is study-wide, so the monitored schedulers are other studies with the same seeds (the
    # same participants). The paper's policy runs under the monitor as it is; the fast safe scheduler
    # of issue 20 is policy_fast under the monitor with its restriction by distance and the paper's
    # return home between stamps (docs/calibration.md: straight on, the wrist wound on the row's ends),
    # an arm of its own so that its many replicates do not need as many of the comparisons. It leaves
    # a hand that comes within 0.25 m of its tool, straight away from it, which the monitor lets
    # through (docs/calibration.md: the fourth run's contacts were hands closing on a robot held still).
    "ssm": Arm("ssm", ("policy",), {"safety": {"mode": "ssm"}}, "+ssm"),
    "safe": Arm("safe", ("policy_fast",),
                {"safety": {"mode": "ssm"},
                 "policy_fast": {"distance_restriction": True, "return_home_between_stamps": True,
                                 "evade_within_m": 0.25}},
                "+ssm", goal=True),
})
"""The study arms every scene runs, by name."""

FAST_SAFE = "policy_fast+ssm"
"""The table's name of the fast safe scheduler, the one issue 20's goals are for."""


# --- the accepted layout range (SceneConfig and check_scene, with the default body and robot) ------
# Probed with load_experiment at 0.16 m steps of count and bisection of spacing (tests/test_safety_scenes.py
# checks that each edge scene loads and that one step past it is refused):
# boxes 0.16 m wide may stand 0.16 m apart at the least; 8 boxes is the most the person and the right
# arm both reach (9 at 0.16 m is refused); 2 boxes may stand up to 1.263 m apart, 5 boxes up to
# 0.316 m; the paper's row may stand at x = 0.862 to 1.104 m.
MIN_SPACING_M = 0.16
MOST_BOXES = 8
FEWEST_BOXES = 2
"""The fewest boxes that still give the person and the robot a choice (one box is no teaming)."""

LAYOUTS: tuple[Scene, ...] = (
    Scene("boxes_8_tight", {"scene": {"n_boxes": MOST_BOXES, "box_spacing_m": MIN_SPACING_M}},
          "the most boxes validation accepts, at the tightest spacing (neighbouring boxes touch)"),
    Scene("boxes_2_far", {"scene": {"n_boxes": FEWEST_BOXES, "box_spacing_m": 1.26}},
          "the fewest boxes with a choice, as far apart as both reach (1.263 m accepted)"),
    Scene("boxes_5_middle", {"scene": {"n_boxes": 5, "box_spacing_m": 0.24}},
          "the middle of both axes: 5 boxes (of 2-8) at 0.24 m (of 0.16-0.316 m for 5)"),
    Scene("row_near", {"scene": {"row_x_m": 0.87}},
          "the paper's row at the robot's end of the accepted x (0.862 m): the person leans furthest"),
    Scene("row_far", {"scene": {"row_x_m": 1.10}},
          "the paper's row at the person's end of the accepted x (1.104 m): the arm near full stretch"),
)


# --- the tracker's axes: validation bounds most of them only for sanity (a 60 s latency), so the set
# spans a stated plausible range from the good end (index 0) to the bad one (index 1).
TRACKER_AXES: Mapping[str, tuple[float, float]] = MappingProxyType({
    "rate_hz": (50.0, 10.0),        # the control rate (the most validation accepts) .. a third of the Kinect's
    "latency_s": (0.0, 0.3),        # none .. three times FACTS.md's upper prior (100 ms)
    "noise_m": (0.0, 0.04),         # none .. twice FACTS.md's upper prior (2 cm)
    "bias_sd_m": (0.0, 0.05),       # none .. per axis, FACTS.md's 5-10 cm off truth
    "dropout_prob": (0.0, 0.05),    # none .. ten times the default (a third of the samples lost)
    "dropout_max_s": (0.1, 2.0),    # bursts of 0.1 s (the shortest) .. twice FACTS.md's 1 s: lost hands
})
"""``[tracker]`` key -> (good end, bad end) of the range the tracker scenes span."""

LATIN_LEVELS: tuple[tuple[float, ...], ...] = (
    (1 / 6, 1 / 6, 1 / 2, 1 / 2, 5 / 6, 5 / 6),
    (1 / 2, 5 / 6, 1 / 6, 5 / 6, 1 / 6, 1 / 2),
    (5 / 6, 1 / 2, 5 / 6, 1 / 6, 1 / 2, 1 / 6),
)
"""Three interior tracker points, as the fraction of each axis from its good end: a Latin hypercube
(each axis meets each third once, at its middle) whose six columns are the six orders of the three
levels, so no two axes move together and every point is as bad on average (1/2)."""


def tracker_overrides(fractions: tuple[float, ...]) -> dict[str, float]:
    """The ``[tracker]`` keys at ``fractions`` (0: good end, 1: bad end) of each TRACKER_AXES range, to 3 digits."""
    if len(fractions) != len(TRACKER_AXES):
        raise ValueError(f"fractions = {fractions!r}: expected one per tracker axis ({len(TRACKER_AXES)})")
    return {key: float(f"{good + u * (bad - good):.3g}")
            for (key, (good, bad)), u in zip(TRACKER_AXES.items(), fractions)}


def _trackers() -> tuple[Scene, ...]:
    n = len(TRACKER_AXES)
    corners = (
        Scene("tracker_best", {"tracker": tracker_overrides((0.0,) * n)},
              "every tracker axis at its good end: a perfect, fast, immediate sensor (the control)"),
        Scene("tracker_worst", {"tracker": tracker_overrides((1.0,) * n)},
              "every tracker axis at its bad end: slowest, latest, noisiest, most and longest dropouts"),
    )
    return corners + tuple(
        Scene(f"tracker_lhs_{i + 1}", {"tracker": tracker_overrides(levels)},
              "an interior point of the tracker's Latin hypercube (" + ", ".join(
                  f"{key} {value:g}" for key, value in tracker_overrides(levels).items()) + ")")
        for i, levels in enumerate(LATIN_LEVELS))


POPULATIONS: tuple[str, ...] = ("hurried", "hesitant", "careful", "uninstructed", "distracted", "practised")
"""The named populations other than the default (teaming.human.population.POPULATIONS)."""


def _populations() -> tuple[Scene, ...]:
    return tuple(Scene(f"population_{name}", {"study": {"population": name}},
                       f"the {name!r} population (docs/participant.md), the robot and its predictor unchanged")
                 for name in POPULATIONS)


DEFAULT_SCENE = "default"
EVALUATION_INDEX_FILE = "safety_study.json"
"""An evaluation folder's record (written by tools/safety_study.py, read by ``analysis.safety_folder``):
the scenes, the replicates per scene and arm, the participants and the seed."""


@functools.lru_cache(maxsize=1)
def safety_scenes() -> Mapping[str, Scene]:
    """Every scene of the evaluation by name, the default first, then layouts, trackers, populations."""
    scenes = (Scene(DEFAULT_SCENE, {}, "the paper's lab: four boxes 0.30 m apart, the Kinect-like tracker"),
              *LAYOUTS, *_trackers(), *_populations())
    return MappingProxyType({scene.name: scene for scene in scenes})


EVALUATION_ROBOT: Overrides = MappingProxyType({"robot": MappingProxyType({"heading_null_space": "free_in_ramp"})})
"""The robot every study of the evaluation runs, every scene and arm alike: velocity control
whose null space leaves the hand's heading to the posture until the heading row is fully
weighted (``RobotConfig.heading_null_space``). With the default ``"held"`` the arm pinned by the boxes
on its own side after a far box, for every scheduler that went there in that order
(docs/calibration.md); the default stays so that the results kept before stand."""


def study_overrides(scene: Scene, arm: Arm, participants: int | None, seed: int) -> dict[str, dict[str, Any]]:
    """The overrides of one study: the evaluation's robot, the scene's, then the arm's, then [study]
    conditions, participants, seed."""
    merged: dict[str, dict[str, Any]] = {}
    for overrides in (EVALUATION_ROBOT, scene.overrides, arm.overrides):
        for section, keys in overrides.items():
            merged.setdefault(section, {}).update(keys)
    study = merged.setdefault("study", {})
    study.update({"conditions": list(arm.conditions), "seed": seed})
    if participants is not None:
        study["participants"] = participants
    return merged
