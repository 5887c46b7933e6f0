"""``analysis.teleop_kinds``: a participant's operator kind found again from the manifest is the one
their trial ran with, the per-kind table against a hand count, and the CLI as a user runs it."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.load import ResultsError
from analysis.teleop_kinds import kind_table, participant_kinds
from teaming.assets import bundled_experiments
from teaming.config import experiment_to_dict, load_experiment
from analysis_synthetic import assert_one_line_error, episodes_frame, run, write_replicates

SEED = 3773424721  # participants 0-2 are three different kinds under the default mixture


def _manifest(participants: int, seed: int = SEED) -> dict:
    # One short episode per trial: the kind is drawn from the participant's stream, not from [teleop].
    config = load_experiment(bundled_experiments()["teleop_grasping"],
                             {"study": {"participants": participants, "seed": seed},
                              "teleop": {"repetitions_grasping": 1, "time_limit_s": 2.0}})
    return {"config": experiment_to_dict(config)}


def test_the_kind_found_again_is_the_one_the_trial_ran_with() -> None:
    from teaming.config import experiment_from_dict
    from teaming.teleop.trial import run_teleop_trial

    manifest = _manifest(3)
    kinds = participant_kinds(manifest)
    config = experiment_from_dict(manifest["config"])
    ran = {p: run_teleop_trial(config, p, "policy").info["operator_kind"] for p in range(3)}
    assert kinds == ran
    assert len(set(kinds.values())) == 3


def test_a_single_kind_population_gives_that_kind_to_everyone() -> None:
    manifest = _manifest(5)
    manifest["config"]["operator"]["population"] = "laggy"
    assert set(participant_kinds(manifest).values()) == {"laggy"}


def test_a_manifest_from_before_the_operator_kinds_is_refused() -> None:
    manifest = _manifest(3)
    del manifest["config"]["operator"]["population"]
    with pytest.raises(ResultsError, match="written before operator kinds"):
        participant_kinds(manifest)


def test_a_gift_wrap_manifest_is_refused() -> None:
    with pytest.raises(ResultsError, match="expected a teleop one"):
        participant_kinds({"config": experiment_to_dict(load_experiment(None))})


def test_the_kind_table_against_a_hand_count() -> None:
    # Two studies; kind a: (study 0, p 0) and (study 1, p 0); kind b: (study 0, p 1).
    rows = [(0, 0, "a", "policy", 4.0), (0, 0, "a", "blend", 6.0), (1, 0, "a", "policy", 9.0),
            (1, 0, "a", "blend", 7.0), (0, 1, "b", "policy", 5.0), (0, 1, "b", "blend", 8.0)]
    episodes = pd.DataFrame(rows, columns=["study", "participant", "kind", "condition", "total_time_s"])
    episodes["success_rate"] = 1.0
    episodes["mode_switches"] = 0.0  # zero in every trial: left out
    table = kind_table(episodes).set_index(["kind", "measure", "method"])
    assert "mode_switches" not in set(table.index.get_level_values("measure"))
    a_blend = table.loc[("a", "total_time_s", "blend")]
    assert a_blend["participants"] == 2 and a_blend["mean"] == 6.5
    assert a_blend["policy_minus_method"] == 0.0 and a_blend["policy_minus_method_median"] == 0.0  # -2 and +2
    assert a_blend["share_policy_lower"] == 0.5
    everyone = table.loc[("all", "total_time_s", "blend")]
    assert everyone["participants"] == 3 and everyone["policy_minus_method"] == pytest.approx(-1.0)
    assert everyone["share_policy_lower"] == pytest.approx(2 / 3)
    assert math.isnan(table.loc[("b", "total_time_s", "policy")]["policy_minus_method"])
    # success is 1 everywhere: kept (not all zero), with no difference
    assert table.loc[("all", "success_rate", "blend")]["policy_minus_method"] == 0.0


def _teleop_parent(tmp_path: Path, participants: int = 4) -> Path:
    rng = np.random.default_rng(5)
    frames = []
    for _ in range(2):
        frame = episodes_frame(rng, participants, ("policy", "blend"))
        frame["total_time_s"] = rng.uniform(5.0, 9.0, len(frame))
        frames.append(frame)
    parent = write_replicates(tmp_path / "reps", frames)
    for r, folder in enumerate(sorted(parent.glob("replicate-*"))):
        manifest = json.loads((folder / "manifest.json").read_text())
        manifest["config"] = _manifest(participants, seed=100 + r)["config"]
        (folder / "manifest.json").write_text(json.dumps(manifest))
    return parent


def test_the_cli_writes_the_tables(tmp_path: Path) -> None:
    parent = _teleop_parent(tmp_path)
    done = run("analysis.teleop_kinds", str(parent), "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    table = pd.read_csv(tmp_path / "out" / "kinds.csv")
    everyone = table[(table.kind == "all") & (table.measure == "total_time_s")].set_index("method")
    assert everyone.loc["policy", "participants"] == 8  # 2 studies x 4 participants
    kinds = set(participant_kinds(_manifest(4, 100)).values()) | set(participant_kinds(_manifest(4, 101)).values())
    assert set(table.kind) == kinds | {"all"}
    page = (tmp_path / "out" / "kinds.md").read_text()
    assert "## total_time_s" in page and "policy - blend: mean / median (share lower)" in page


def test_the_cli_refuses_a_folder_it_cannot_read(tmp_path: Path) -> None:
    assert_one_line_error(run("analysis.teleop_kinds", str(tmp_path / "nowhere")), "no such folder")
    gift = write_replicates(tmp_path / "gift", [episodes_frame(np.random.default_rng(1), 3)])
    assert_one_line_error(run("analysis.teleop_kinds", str(gift)), "replicate-000", "expected a teleop one")


def test_the_cli_has_help() -> None:
    done = run("analysis.teleop_kinds", "--help")
    assert done.returncode == 0 and "PARENT" in done.stdout and "--out" in done.stdout
