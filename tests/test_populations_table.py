"""python -m analysis.populations: one replicates parent per population, judged alike and set side by side."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.populations import population_table
from analysis.replicate import read_records
from analysis.replication import replication_table
from analysis_synthetic import assert_one_line_error, episodes_frame, run, with_paper_measures, write_replicates
from teaming import paper


def parent(folder: Path, population: str, scale: float, seeds: range) -> Path:
    frames = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        frames.append(with_paper_measures(episodes_frame(rng, 6), rng, untracked_high_pct=10.0))
    write_replicates(folder, frames)
    for manifest_path in folder.glob("replicate-*/manifest.json"):
        manifest = json.loads(manifest_path.read_text())
        manifest["config"]["study"]["population"] = population
        manifest["config"]["predictor"]["prediction_scale"] = scale
        manifest_path.write_text(json.dumps(manifest))
    return folder


@pytest.fixture(scope="module")
def parents(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    root = tmp_path_factory.mktemp("populations")
    return [parent(root / "a", "careful", 8.0, range(0, 3)), parent(root / "b", "hurried", 3.0, range(10, 12))]


def test_each_population_is_its_own_replication(parents: list[Path]) -> None:
    table, left_out = population_table(parents, progress=False)
    assert list(dict.fromkeys(table["population"])) == ["careful", "hurried"]
    assert left_out == {"careful": {}, "hurried": {}}
    for folder, name, scale in zip(parents, ("careful", "hurried"), (8.0, 3.0)):
        alone = replication_table(read_records(folder, paper.ALPHA, progress=False)[0])
        mine = table[table["population"] == name].reset_index(drop=True)
        assert (mine["prediction_scale"] == scale).all()
        for column in ("outcome", "measures", "studies", "reproduced", "probability", "ci_low", "ci_high"):
            pd.testing.assert_series_equal(mine[column], alone[column], check_names=False)


def test_the_cli_writes_the_three_files(parents: list[Path], tmp_path: Path) -> None:
    result = run("analysis.populations", *map(str, parents), "--out", str(tmp_path), "--quiet")
    assert result.returncode == 0, result.stderr
    assert "2 populations" in result.stdout
    assert (tmp_path / "populations.png").read_bytes()[:4] == b"\x89PNG"
    page = (tmp_path / "populations.md").read_text()
    assert "| careful" in page and "| hurried" in page and "predictor scale" in page
    table = pd.read_csv(tmp_path / "populations.csv")
    assert len(table) == 2 * len(paper.OUTCOMES) * len(paper.MEASURE_SETS)


def test_two_parents_of_one_population_are_refused_in_one_line(parents: list[Path], tmp_path: Path) -> None:
    result = run("analysis.populations", str(parents[0]), str(parents[0]), "--out", str(tmp_path))
    assert_one_line_error(result, "careful", "one parent per population")


def test_a_folder_that_is_not_a_parent_is_refused_in_one_line(tmp_path: Path) -> None:
    result = run("analysis.populations", str(tmp_path), "--out", str(tmp_path / "out"))
    assert_one_line_error(result, "not a replicates parent")
