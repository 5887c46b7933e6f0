"""Task rules: stamps by touch, ties from the participant, completion of both."""

from __future__ import annotations

import numpy as np
import pytest

from teaming.task import GiftWrapTask, TaskConfig

TOPS = np.array([[0.9, y, 0.815] for y in (-0.45, -0.15, 0.15, 0.45)])
HOME = np.array([0.585, -0.44, 1.31])


def make_task() -> GiftWrapTask:
    return GiftWrapTask(TOPS, (0.16, 0.12, 0.08), HOME, TaskConfig())


def test_restriction_set_is_same_box():
    task = make_task()
    np.testing.assert_array_equal(task.restricted, np.eye(4, dtype=bool))


def test_stamp_counts_only_on_touch_inside_the_footprint():
    task = make_task()
    task.update(1.0, TOPS[1] + [0, 0, 0.04], None)  # above, not touching
    assert not task.stamped.any()
    task.update(1.1, TOPS[1] + [0.07, 0, 0.0], None)  # beside the box (half depth 0.06)
    assert not task.stamped.any()
    task.update(1.2, TOPS[1] + [0.02, 0.05, 0.004], None)
    assert task.stamped.tolist() == [False, True, False, False]
    assert task.stamp_times_s[1] == 1.2
    task.update(1.3, TOPS[1] + [0.0, 0.0, 0.0], 2)  # the same box again, and a tie
    assert (task.n_stamped, task.n_tied) == (1, 1) == (task.stamped.sum(), task.tied.sum())


def test_box_under_tool_needs_working_height():
    task = make_task()
    assert task.box_under_tool(TOPS[2] + [0, 0, 0.10]) == 2
    assert task.box_under_tool(TOPS[2] + [0, 0, 0.30]) is None


def test_ties_and_completion():
    task = make_task()
    for k in range(4):
        task.update(float(k + 1), HOME, k)
    assert task.human_done and task.human_done_s == 4.0
    assert not task.robot_done
    with pytest.raises(RuntimeError, match="tied twice"):
        task.update(5.0, HOME, 0)


def test_robot_done_needs_every_stamp_and_home():
    task = make_task()
    for k in range(4):
        task.update(float(k), TOPS[k], None)
    assert task.stamped.all() and not task.robot_done
    task.update(10.0, HOME + [0.1, 0, 0], None)
    assert not task.robot_done
    task.update(11.0, HOME + [0.01, 0, 0], None)
    assert task.robot_done and task.robot_done_s == 11.0
