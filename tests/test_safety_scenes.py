"""The safety evaluation's scene set: every scene and arm loads, the layout scenes stand at the edges
of what validation accepts, the tracker scenes are the corners and a Latin hypercube of their axes."""

from __future__ import annotations

import itertools

import pytest

from teaming.config import ConfigError, load_experiment
from teaming.human.population import POPULATIONS
from teaming.study.scenes import (
    ARMS,
    DEFAULT_SCENE,
    LATIN_LEVELS,
    TRACKER_AXES,
    safety_scenes,
    study_overrides,
    tracker_overrides,
)

SCENES = safety_scenes()


@pytest.mark.parametrize("arm", sorted(ARMS))
@pytest.mark.parametrize("name", list(SCENES))
def test_every_scene_and_arm_loads_with_its_overrides(name: str, arm: str) -> None:
    scene = SCENES[name]
    config = load_experiment(None, study_overrides(scene, ARMS[arm], participants=3, seed=5))
    assert config.study.conditions == ARMS[arm].conditions
    assert (config.study.participants, config.study.seed) == (3, 5)
    for section, keys in {**scene.overrides, **ARMS[arm].overrides}.items():
        for key, value in keys.items():
            if section == "study":
                assert getattr(config.study, key) == value
            else:
                assert getattr(config.section(section), key) == value, (section, key)
    assert config.safety.mode == ("off" if arm == "off" else "ssm")
    assert config.policy_fast.distance_restriction is (arm == "safe")
    assert config.policy_fast.evade_within_m == (0.25 if arm == "safe" else 0.0)  # the comparisons never evade


def test_every_arm_of_a_scene_shares_the_seed_and_the_participants() -> None:
    scene = SCENES["boxes_2_far"]
    studies = [study_overrides(scene, ARMS[a], 4, 9)["study"] for a in ARMS]
    assert {(study["seed"], study["participants"]) for study in studies} == {(9, 4)}
    assert [a.name for a in ARMS.values() if a.goal] == ["safe"] and ARMS["safe"].conditions == ("policy_fast",)
    assert "participants" not in study_overrides(scene, ARMS["off"], None, 9)["study"]


def test_scene_names_are_unique_and_each_says_why_it_is_there() -> None:
    assert next(iter(SCENES)) == DEFAULT_SCENE and SCENES[DEFAULT_SCENE].overrides == {}
    assert all(scene.why.strip() and scene.name == name for name, scene in SCENES.items())


def test_every_named_population_but_the_default_is_a_scene() -> None:
    shown = {scene.overrides["study"]["population"] for scene in SCENES.values() if "study" in scene.overrides}
    assert shown == set(POPULATIONS) - {"default"}


def _refused(scene_keys: dict) -> bool:
    try:
        load_experiment(None, {"scene": scene_keys})
    except ConfigError:
        return True
    return False


@pytest.mark.parametrize(("name", "past"), [
    ("boxes_8_tight", {"n_boxes": 9}),                  # one more box at the tightest spacing
    ("boxes_8_tight", {"box_spacing_m": 0.15}),         # tighter than the box width
    ("boxes_2_far", {"box_spacing_m": 1.27}),           # two boxes farther apart
    ("row_near", {"row_x_m": 0.86}),                    # the row nearer the robot
    ("row_far", {"row_x_m": 1.11}),                     # the row nearer the person
])
def test_each_edge_scene_loads_and_one_step_past_it_is_refused(name: str, past: dict) -> None:
    keys = dict(SCENES[name].overrides["scene"])
    assert not _refused(keys)
    assert _refused({**keys, **past})


def test_the_middle_layout_is_inside_both_axes() -> None:
    keys = SCENES["boxes_5_middle"].overrides["scene"]
    assert 2 < keys["n_boxes"] < 8
    assert not _refused({"n_boxes": keys["n_boxes"], "box_spacing_m": 0.31})
    assert 0.16 < keys["box_spacing_m"] < 0.31


def _fractions(name: str) -> list[float]:
    values = SCENES[name].overrides["tracker"]
    return [(values[key] - good) / (bad - good) for key, (good, bad) in TRACKER_AXES.items()]


def test_the_tracker_corners_are_the_ends_of_every_axis() -> None:
    assert _fractions("tracker_best") == pytest.approx([0.0] * len(TRACKER_AXES))
    assert _fractions("tracker_worst") == pytest.approx([1.0] * len(TRACKER_AXES))


def test_the_interior_tracker_points_are_a_latin_hypercube_with_every_order_of_levels() -> None:
    points = [_fractions(f"tracker_lhs_{i}") for i in (1, 2, 3)]
    thirds = [[min(int(u * 3), 2) for u in point] for point in points]
    columns = {tuple(column) for column in zip(*thirds)}
    assert columns == set(itertools.permutations(range(3)))   # each axis meets each third once
    assert all(sum(point) / len(point) == pytest.approx(0.5, abs=0.02) for point in points)
    assert [list(levels) for levels in LATIN_LEVELS] == [pytest.approx(p, abs=0.02) for p in points]


def test_tracker_overrides_refuses_the_wrong_number_of_axes() -> None:
    with pytest.raises(ValueError, match="one per tracker axis"):
        tracker_overrides((0.5,))


def test_every_study_of_the_evaluation_runs_the_same_robot_whose_null_space_leaves_the_heading_free_in_the_ramp():
    for scene in SCENES.values():
        assert "robot" not in scene.overrides          # a scene never changes the robot
        for arm in ARMS.values():
            assert study_overrides(scene, arm, 2, 7)["robot"] == {"heading_null_space": "free_in_ramp"}
    default = SCENES[DEFAULT_SCENE]
    for arm in ARMS.values():
        assert load_experiment(None, study_overrides(default, arm, 2, 7)).robot.heading_null_space == "free_in_ramp"
