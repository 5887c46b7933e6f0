"""The switches that restore the model as it was before a change made after seeing a validation.

docs/calibration.md, "Changes made after seeing a validation": ``[robot]
hold_stamp_heading`` (commit 2a713b1) and ``[human] reach_clearance_is_gap`` (commit
6029179). Each switch changes what it should in a given situation, its default is
today's model (the log fingerprints check that nothing else moved), and a bad value
stops the run with one line and exit status 2. Also the summary of
``tools/calibration_history.py`` on hand-made results.
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teaming.human import GAP_OFFSET_M, Participant, ParticipantParams
from teaming.human.population import Population, PopulationConfig
from teaming.human.reach import ReachPath
from teaming.human.routing import ReachRouter
from teaming.human.solo import HERB_HOME_TOOLS, piecewise_linear, run_solo
from teaming.run import main as run_main
from teaming.sim.heading import hand_heading_rad, heading_error_rad, wanted_heading_rad
from teaming.sim.herb_geometry import (
    FREE_HEADING_JOINT_POSITIONS_RAD,
    HOME_JOINT_POSITIONS_RAD,
    POSTURE_JOINT_POSITIONS_RAD,
    WAM_JOINT_LIMITS_RAD,
    RobotConfig,
)
from teaming.sim.velocity_control import posture_velocity
from teaming.sim.world import SceneConfig, World

REPO = Path(__file__).resolve().parents[1]
BOXES = np.array([[0.90, y, 0.815] for y in (-0.45, -0.15, 0.15, 0.45)])  # docs/interfaces.md row
REST = np.array([1.30, 0.20, 0.76])
CALM = dict(order_habit="left_to_right", order_noise_prob=0.0, mind_change_prob=0.0)


# --- [robot] hold_stamp_heading ------------------------------------------------------------------


def test_the_heading_is_held_by_default_from_todays_home_and_posture():
    config = RobotConfig()
    assert config.hold_stamp_heading is True
    with World(SceneConfig(), config, control_hz=50.0) as world:
        for side in ("right", "left"):
            arm = getattr(world.robot, side)
            np.testing.assert_array_equal(arm.home_joint_positions, HOME_JOINT_POSITIONS_RAD[side])
            np.testing.assert_array_equal(arm.posture_joint_positions, POSTURE_JOINT_POSITIONS_RAD[side])


def test_a_free_heading_starts_the_right_arm_from_its_old_home_and_leaves_the_left_alone():
    with World(SceneConfig(), RobotConfig(hold_stamp_heading=False), control_hz=50.0) as world:
        np.testing.assert_array_equal(world.robot.right.joint_positions(), FREE_HEADING_JOINT_POSITIONS_RAD["home"])
        np.testing.assert_array_equal(world.robot.right.posture_joint_positions,
                                      FREE_HEADING_JOINT_POSITIONS_RAD["posture"])
        np.testing.assert_array_equal(world.robot.left.home_joint_positions, HOME_JOINT_POSITIONS_RAD["left"])


@given(st.lists(st.floats(0.0, 1.0), min_size=7, max_size=7))
@settings(max_examples=40, deadline=None, derandomize=True)
def test_the_posture_pull_goes_to_the_free_heading_posture_only_when_the_heading_is_free(fractions):
    low, high = WAM_JOINT_LIMITS_RAD[:, 0], WAM_JOINT_LIMITS_RAD[:, 1]
    q = low + np.asarray(fractions) * (high - low)
    held, free = RobotConfig(), RobotConfig(hold_stamp_heading=False)
    # the limit push is the same; the pull differs by the gain times the two postures' difference
    difference = posture_velocity("right", q, free) - posture_velocity("right", q, held)
    expected = held.posture_gain_per_s * (FREE_HEADING_JOINT_POSITIONS_RAD["posture"] - POSTURE_JOINT_POSITIONS_RAD["right"])
    np.testing.assert_allclose(difference, expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(posture_velocity("left", q, free), posture_velocity("left", q, held))


def _hand_heading_errors_deg(hold: bool) -> list[float]:
    """|wanted - actual| hand heading (deg) with the stamp down on each box of the default row."""
    errors = []
    with World(SceneConfig(), RobotConfig(hold_stamp_heading=hold), control_hz=50.0) as world:
        arm, scene = world.robot.right, world.scene
        for k in range(scene.n_boxes):
            world.robot.reset_to_home()
            for goal in (scene.transit(k), scene.above_box(k), scene.stamp_down(k)):
                for _ in range(300):
                    arm.command_tool_velocity(2.0 * (goal - arm.tool_position()))
                    world.step_control_period()
            assert np.linalg.norm(arm.tool_position() - scene.stamp_down(k)) < 1e-3
            error = heading_error_rad(wanted_heading_rad("right", arm.tool_position()),
                                      hand_heading_rad(arm.tool_rotation()))
            errors.append(abs(math.degrees(error)))
    return errors


def test_held_the_hand_meets_every_box_at_its_heading_and_free_it_does_not():
    # Free, the hand settles pointing roughly along the row (+y), as before commit 2a713b1
    # (seen: 49-96 deg of yaw where the held heading is -25..49 deg).
    assert max(_hand_heading_errors_deg(hold=True)) < 2.0
    assert min(_hand_heading_errors_deg(hold=False)) > 30.0


# --- [human] reach_clearance_is_gap --------------------------------------------------------------


def _routed_centre_distance_m(gap: bool, clearance_m: float = 0.12) -> float:
    """The closest centre distance (m) of a 0.6 m reach, routed past a robot hand point 4 cm off its middle."""
    router = ReachRouter(clearance_m, gap=gap)
    start, end = np.array([0.9, -0.3, 0.85]), np.array([0.9, 0.3, 0.85])
    point = np.array([0.86, 0.0, 0.85])
    router.see(point[None, :])
    path = router.route(ReachPath(0.0, start, np.zeros(3), np.zeros(3), end, 1.2), 0.0)
    positions = np.array([path.position(t) for t in np.linspace(0.0, 1.2, 601)])
    return float(np.linalg.norm(positions - point, axis=1).min())


def test_a_routed_reach_keeps_the_clearance_as_a_gap_or_centre_to_centre():
    as_gap, centres = _routed_centre_distance_m(gap=True), _routed_centre_distance_m(gap=False)
    assert as_gap == pytest.approx(0.12 + GAP_OFFSET_M, abs=0.01)
    assert centres == pytest.approx(0.12, abs=0.01)


def test_a_reach_past_a_robot_parked_on_a_box_passes_wider_when_the_clearance_is_a_gap():
    # The robot stays on box 2 while the person goes from box 1 to box 3 (seed 0: 0.2525 m
    # as a gap, 0.1200 m centre to centre, the clearance plus or without GAP_OFFSET_M).
    robot = piecewise_linear([0.0, 80.0, 80.5], [BOXES[2], BOXES[2], HERB_HOME_TOOLS[0]])

    def closest_m(gap: bool) -> float:
        person = Participant(ParticipantParams(reach_clearance_is_gap=gap, **CALM), np.random.default_rng(0),
                             BOXES, REST)
        log = run_solo(person, robot, duration_s=120.0)
        crossing = (log.activity == "reach") & (log.goal_box != 2)
        return float(np.linalg.norm(log.hand_position[:-1] - log.tool_positions[:, 0], axis=1)[crossing].min())

    assert closest_m(True) == pytest.approx(0.12 + GAP_OFFSET_M, abs=0.005)
    assert closest_m(False) == pytest.approx(0.12, abs=0.005)


def test_the_gap_switch_is_a_trait_true_by_default_and_changing_it_leaves_the_person_alone():
    assert ParticipantParams().reach_clearance_is_gap is True
    default = Population(PopulationConfig()).sample(0, 7)
    switched = Population(PopulationConfig.from_mapping({"reach_clearance_is_gap": False})).sample(0, 7)
    assert default.reach_clearance_is_gap is True and switched.reach_clearance_is_gap is False
    assert switched == ParticipantParams(**{**default.__dict__, "reach_clearance_is_gap": False})


@pytest.mark.parametrize("value", ["yes", 1, 0.0])
def test_a_gap_switch_that_is_not_true_or_false_is_refused_naming_the_trait(value):
    with pytest.raises(ValueError, match=r"^ParticipantParams\.reach_clearance_is_gap = .*: expected true or false$"):
        ParticipantParams(reach_clearance_is_gap=value)
    with pytest.raises(ValueError, match=r"^PopulationConfig\.reach_clearance_is_gap = .*expected true or false"):
        PopulationConfig.from_mapping({"reach_clearance_is_gap": value})


# --- bad values through the command line ---------------------------------------------------------


@pytest.mark.parametrize("section, key, value", [
    ("robot", "hold_stamp_heading", '"no"'),
    ("robot", "hold_stamp_heading", "0"),
    ("human", "reach_clearance_is_gap", '"false"'),
    ("human", "reach_clearance_is_gap", "1"),
])
def test_a_bad_switch_value_exits_2_with_one_line_naming_it(tmp_path, capsys, section, key, value):
    config = tmp_path / "bad.toml"
    config.write_text(f"[study]\nparticipants = 1\nconditions = [\"fixed\"]\n\n[{section}]\n{key} = {value}\n")
    status = run_main([str(config), "--out", str(tmp_path / "out"), "--quiet"])
    lines = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(lines) == 1 and key in lines[0] and "true or false" in lines[0], lines
    assert not (tmp_path / "out").exists()


# --- tools/calibration_history.py ----------------------------------------------------------------


@pytest.fixture(scope="module")
def history_tool():
    spec = importlib.util.spec_from_file_location("calibration_history_under_test",
                                                  REPO / "tools" / "calibration_history.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _fake_replicates(parent: Path, studies: list[pd.DataFrame], status: list[str] | None = None) -> None:
    parent.mkdir(parents=True)
    index = {"studies": [{"replicate": r, "seed": r, "folder": f"replicate-{r:03d}"} for r in range(len(studies))]}
    (parent / "replicates.json").write_text(json.dumps(index))
    for r, episodes in enumerate(studies):
        (parent / f"replicate-{r:03d}").mkdir()
        episodes.to_csv(parent / f"replicate-{r:03d}" / "episodes.csv", index=False)
        manifest = {"status": status[r] if status else "complete"}
        (parent / f"replicate-{r:03d}" / "manifest.json").write_text(json.dumps(manifest))


def test_the_history_summary_is_the_mean_and_sd_of_the_study_means(history_tool, tmp_path):
    first = pd.DataFrame({"condition": ["fixed", "fixed", "policy", "policy"], "collided": [True, False, False, False],
                          "min_distance_m": [0.0, 0.1, 0.2, 0.3], "other": [1, 2, 3, 4]})
    second = pd.DataFrame({"condition": ["fixed", "fixed", "policy", "policy"], "collided": [True, True, False, True],
                           "min_distance_m": [0.1, 0.1, 0.1, 0.3], "other": [1, 2, 3, 4]})
    _fake_replicates(tmp_path / "default", [first, second])
    table = history_tool.summarise({"default": tmp_path / "default"}).set_index("condition")
    assert table.loc["fixed", "studies"] == 2 and table.loc["fixed", "trials"] == 4
    assert table.loc["fixed", "collided"] == pytest.approx(0.75)                    # (0.5 + 1.0) / 2
    assert table.loc["fixed", "collided_sd"] == pytest.approx(np.std([0.5, 1.0], ddof=1))
    assert table.loc["policy", "min_distance_m"] == pytest.approx(0.225)            # (0.25 + 0.2) / 2
    assert "other" not in table.columns and "contact" not in table.columns


def test_the_history_summary_takes_the_first_k_complete_studies_only(history_tool, tmp_path):
    studies = [pd.DataFrame({"condition": ["fixed"], "min_distance_m": [d]}) for d in (0.1, 0.2, 0.4, 0.8)]
    _fake_replicates(tmp_path / "default", studies, status=["complete", "running", "complete", "complete"])
    every = history_tool.summarise({"default": tmp_path / "default"}).set_index("condition")
    first = history_tool.summarise({"default": tmp_path / "default"}, 3).set_index("condition")
    assert every.loc["fixed", "studies"] == 3 and every.loc["fixed", "min_distance_m"] == pytest.approx(1.3 / 3)
    assert first.loc["fixed", "studies"] == 2 and first.loc["fixed", "min_distance_m"] == pytest.approx(0.25)


def test_the_history_tool_refuses_a_bad_option_in_one_line(history_tool, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        history_tool.main(["--out", str(tmp_path), "--settings", "default,nonsense"])
    assert stop.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "--settings" in lines[0]


def test_each_history_setting_is_a_valid_experiment_that_sets_its_switch(history_tool):
    default = history_tool.setting_config("default", 2, 0)
    heading = history_tool.setting_config("free_heading", 2, 0)
    gap = history_tool.setting_config("centre_clearance", 2, 0)
    assert list(default.study.conditions) == ["fixed", "plan", "policy"]
    assert default.robot.hold_stamp_heading and not heading.robot.hold_stamp_heading
    assert heading.motion.transit_speed_mps == 0.38 and heading.policy.max_speed_mps == 0.38
    assert gap.human.reach_clearance_is_gap.value is False and default.human.reach_clearance_is_gap.value is True
    ties = history_tool.setting_config("short_ties", 2, 0)
    assert ties.human.tie_duration_s.mean == 7.7 and default.human.tie_duration_s.mean == 12.8
    assert set(history_tool.DEFAULT_SETTINGS) == {"default", "free_heading", "centre_clearance"}
