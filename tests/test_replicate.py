"""python -m analysis.replicate on a tiny synthetic replicates parent, as a user runs it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.load import load_results
from analysis.protocol import judge_measures
from analysis.replication import replication_table, study_record, wilson_interval
from analysis_synthetic import assert_one_line_error, episodes_frame, run, with_paper_measures, write_replicates
from teaming import paper

FOUR = ("fixed", "plan", "policy", "policy_fast")


def frames(k: int, n: int = 6) -> list[pd.DataFrame]:
    out = []
    for seed in range(k):
        rng = np.random.default_rng(seed)
        out.append(with_paper_measures(episodes_frame(rng, n, FOUR), rng, untracked_high_pct=24.0))
    return out


@pytest.fixture(scope="module")
def parent(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = write_replicates(tmp_path_factory.mktemp("replicates") / "parent", frames(4),
                              ["complete", "complete", "interrupted", "complete"])
    result = run("analysis.replicate", str(folder))
    assert result.returncode == 0, result.stderr
    assert "3 studies, 1 not complete left out" in result.stdout
    return folder


def test_writes_the_three_files(parent: Path) -> None:
    for name in ("replication.csv", "replication.md", "replication.png"):
        assert (parent / name).stat().st_size > 0
    assert (parent / "replication.png").read_bytes()[:4] == b"\x89PNG"


def test_one_row_per_outcome_and_measure_set(parent: Path) -> None:
    table = pd.read_csv(parent / "replication.csv")
    assert list(zip(table["outcome"], table["measures"])) == [(o.id, m) for o in paper.OUTCOMES for m in paper.MEASURE_SETS]
    for column in ("statement", "studies", "reproduced", "probability", "ci_low", "ci_high", "mean_fixed",
                   "mean_fixed_ci_low", "sd_policy", "median_F", "median_p", "share_p_below_alpha", "paper_mean_plan"):
        assert column in table.columns
    assert set(table["statement"]) == {o.sentence for o in paper.OUTCOMES}
    assert (table["studies"] + table["not_testable"] == 3).all()
    for r in table.itertuples():
        assert r.probability == pytest.approx(r.reproduced / r.studies)
        assert (r.ci_low, r.ci_high) == pytest.approx(wilson_interval(r.reproduced, r.studies))
    paper_robot = table[(table["outcome"] == 3) & (table["measures"] == "exact")].iloc[0]
    assert (paper_robot["paper_mean_fixed"], paper_robot["paper_sd_fixed"], paper_robot["paper_F"]) == (46.4, 3.5, 79.653)


def test_counts_are_the_studies_own_verdicts(parent: Path) -> None:
    complete = [f for f in sorted(parent.glob("replicate-*")) if json.loads((f / "manifest.json").read_text())["status"] == "complete"]
    table = pd.read_csv(parent / "replication.csv").set_index(["outcome", "measures"])
    for measures in paper.MEASURE_SETS:
        verdicts = [judge_measures(load_results(f).episodes, measures).verdicts for f in complete]
        for outcome in paper.OUTCOMES:
            agrees = sum(v[outcome.id - 1].verdict == "agrees" for v in verdicts)
            assert table.loc[(outcome.id, measures), "reproduced"] == agrees


def test_the_further_findings_count_each_studys_own_verdicts(parent: Path) -> None:
    complete = [f for f in sorted(parent.glob("replicate-*")) if json.loads((f / "manifest.json").read_text())["status"] == "complete"]
    table = pd.read_csv(parent / "replication_further.csv")
    assert list(zip(table["finding"], table["measures"])) == [(f.id, m) for f in paper.FURTHER_FINDINGS
                                                              for m in paper.MEASURE_SETS]
    for r in table.itertuples():
        judged = [next(v.verdict for v in judge_measures(load_results(f).episodes, r.measures).further
                       if v.outcome_id == r.finding) for f in complete]
        assert (r.reproduced, r.disagreed, r.not_testable) == (judged.count("agrees"), judged.count("disagrees"),
                                                              judged.count("not testable"))
        assert (r.ci_low, r.ci_high) == pytest.approx(wilson_interval(r.reproduced, r.studies))
    assert "## Two further findings of the paper" in (parent / "replication.md").read_text()


def test_the_nulls_carry_the_median_of_their_studies_power(parent: Path) -> None:
    complete = [f for f in sorted(parent.glob("replicate-*")) if json.loads((f / "manifest.json").read_text())["status"] == "complete"]
    table = pd.read_csv(parent / "replication.csv").set_index(["outcome", "measures"])
    for measures in paper.MEASURE_SETS:
        powers = [judge_measures(load_results(f).episodes, measures).summary.power for f in complete]
        for outcome in paper.OUTCOMES:
            column = outcome.column(measures)
            if outcome.id in (5, 6):
                assert table.loc[(outcome.id, measures), "median_power"] == pytest.approx(
                    np.median([p[column] for p in powers]))
            else:
                assert np.isnan(table.loc[(outcome.id, measures), "median_power"])


def test_pooled_means_are_means_of_study_means(parent: Path) -> None:
    complete = [f for f in sorted(parent.glob("replicate-*")) if json.loads((f / "manifest.json").read_text())["status"] == "complete"]
    study_means = [load_results(f).episodes.groupby("condition")["robot_duration_s"].mean() for f in complete]
    table = replication_table([study_record(load_results(f)) for f in complete])
    row = table[(table["outcome"] == 3) & (table["measures"] == "exact")].iloc[0]
    for c in paper.TEAMING_CONDITIONS:
        assert row[f"mean_{c}"] == pytest.approx(np.mean([m[c] for m in study_means]))
        assert row[f"mean_{c}_ci_low"] < row[f"mean_{c}"] < row[f"mean_{c}_ci_high"]


def test_the_page_counts_exclusions_left_out_studies_and_other_conditions(parent: Path) -> None:
    markdown = (parent / "replication.md").read_text()
    assert "1 with status 'interrupted'" in markdown
    assert "Fluency exclusion" in markdown and "per study on average (range" in markdown
    assert "## Other conditions against the paper's three" in markdown and "policy_fast" in markdown
    assert "On the paper's measures" in markdown and "On the exact measures" in markdown
    others = pd.read_csv(parent / "replication_others.csv")
    assert set(others["condition"]) == {"policy_fast"} and set(others["versus"]) == set(paper.TEAMING_CONDITIONS)


def test_out_writes_elsewhere(parent: Path, tmp_path: Path) -> None:
    result = run("analysis.replicate", str(parent), "--out", str(tmp_path / "elsewhere"), "--quiet")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "elsewhere" / "replication.csv").exists()


def test_help() -> None:
    result = run("analysis.replicate", "--help")
    assert result.returncode == 0 and "PARENT" in result.stdout and "--out" in result.stdout


def test_a_missing_parent_is_one_line(tmp_path: Path) -> None:
    assert_one_line_error(run("analysis.replicate", str(tmp_path / "nowhere")), "nowhere", "no such folder")


def test_a_folder_that_is_not_a_replicates_parent_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "plain").mkdir()
    assert_one_line_error(run("analysis.replicate", str(tmp_path / "plain")), "not a replicates parent", "replicates.json")


def test_a_parent_without_a_complete_study_is_one_line(tmp_path: Path) -> None:
    folder = write_replicates(tmp_path / "p", frames(2, n=4), ["interrupted", "running"])
    assert_one_line_error(run("analysis.replicate", str(folder)), "no complete study", "interrupted")


def test_a_damaged_index_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "p").mkdir()
    (tmp_path / "p" / "replicates.json").write_text("{not json")
    assert_one_line_error(run("analysis.replicate", str(tmp_path / "p")), "replicates.json", "unreadable")


def test_a_missing_trial_of_another_condition_drops_nobody_from_the_seven(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    episodes = with_paper_measures(episodes_frame(rng, 6, FOUR), rng, untracked_high_pct=10.0)
    gap = episodes[~((episodes["participant"] == 0) & (episodes["condition"] == "policy_fast"))]
    from analysis_synthetic import write_results

    record = study_record(load_results(write_results(tmp_path / "study", gap, FOUR)))
    assert record.participants == 6
    assert set(record.others["n"]) == {5}   # the comparison with policy_fast has the five who ran it
