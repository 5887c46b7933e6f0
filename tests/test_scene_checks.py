"""A scene the stamp arm cannot work in is refused at load, blaming the key that is wrong.

Every box's stamp-down, above-box and transit targets must lie STAMP_REACH_MARGIN_M inside
the right arm's reach with the stamp down at its held heading; the message names the
setting whose default would make the scene work (not always ``row_x_m``).
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from teaming.sim.world import STAMP_REACH_MARGIN_M, SceneConfig, stamp_joint_positions
from teaming.sim.kinematics import stamp_reach_shortfall_m


@pytest.mark.parametrize("changes, key", [
    ({"transit_height_m": 0.9}, "transit_height_m"),      # once reported as a row_x_m problem
    ({"row_x_m": 1.14}, "row_x_m"),                       # once passed; the policy stalled after three boxes
    ({"row_x_m": 1.12}, "row_x_m"),
    ({"n_boxes": 6}, "n_boxes"),                          # the sixth box, 0.3 m apart, at y = 0.75
    ({"box_spacing_m": 0.45}, "box_spacing_m"),
    ({"row_y_m": 0.3}, "row_y_m"),
    ({"above_box_m": 0.5, "transit_height_m": 0.6}, "above_box_m"),
], ids=lambda value: str(value))
def test_an_unreachable_scene_blames_the_wrong_key(changes, key):
    with pytest.raises(ValueError, match=rf"^SceneConfig\.{key} = .* beyond the right arm's reach .*expected a "
                                         rf"value of {key} at which the arm reaches every box"):
        SceneConfig(**changes)


@pytest.mark.parametrize("changes", [{}, {"row_x_m": 0.95}, {"row_x_m": 1.10}, {"n_boxes": 6, "box_spacing_m": 0.22}],
                         ids=lambda value: str(value))
def test_the_scenes_that_work_pass_with_every_target_inside_the_margin(changes):
    scene = SceneConfig(**changes)
    for k in range(scene.n_boxes):
        for target in (scene.transit(k), scene.above_box(k), scene.stamp_down(k)):
            assert stamp_reach_shortfall_m(target) <= -STAMP_REACH_MARGIN_M
    assert stamp_joint_positions(scene).shape == (scene.n_boxes, 3, 7)


@pytest.mark.slow
@pytest.mark.parametrize("line, key", [("transit_height_m = 0.9", "transit_height_m"), ("row_x_m = 1.14", "row_x_m")])
def test_the_command_line_exits_2_with_one_line_naming_the_key(tmp_path, line, key):
    config = tmp_path / "scene.toml"
    config.write_text(f"[scene]\n{line}\n")
    result = subprocess.run([sys.executable, "-m", "teaming.run", str(config), "--out", str(tmp_path / "out")],
                            capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert result.returncode == 2
    lines = [text for text in result.stderr.splitlines() if text.strip()]
    assert len(lines) == 1, result.stderr
    assert f"[scene] {line}: box " in lines[0] and f"expected a value of {key}" in lines[0]
    assert not (tmp_path / "out").exists()
