"""Hand-built results folders for the analysis tests: a replicates parent's index and a safety
evaluation's, laid out as ``teaming.study.replicates`` and ``tools/safety_study.py`` write them."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from teaming.study.replicates import INDEX_FILE
from teaming.study.results import EPISODES_CSV, MANIFEST_FILE, STEPS_DIR
from teaming.study.scenes import EVALUATION_INDEX_FILE


def replicates_parent(parent: Path, count: int) -> list[Path]:
    """Write ``parent/replicates.json`` listing ``count`` replicates (seed = replicate number); their
    study folders, in replicate order, for the caller to fill."""
    parent.mkdir(parents=True)
    studies = [{"replicate": r, "seed": r, "folder": f"replicate-{r:03d}-seed-{r}"} for r in range(count)]
    (parent / INDEX_FILE).write_text(json.dumps({"studies": studies}))
    return [parent / s["folder"] for s in studies]


def evaluation(root: Path, counts: dict[str, int], scene: str = "default") -> dict[str, list[Path]]:
    """An evaluation folder of one scene with ``counts[arm]`` replicates of each arm; per arm, its study
    folders for the caller to fill."""
    root.mkdir(parents=True)
    (root / EVALUATION_INDEX_FILE).write_text(json.dumps({"scenes": [scene], "participants": 1, "seed": 0}))
    return {arm: replicates_parent(root / scene / arm, count) for arm, count in counts.items()}


def study(folder: Path, logs: dict[str, pd.DataFrame | None], config: dict[str, Any], *,
          status: str = "complete", episode: dict[str, Any] | None = None) -> Path:
    """A results folder with a manifest (``status``, the conditions, ``config``), ``episodes.csv`` (one
    row per key of ``logs``, '<participant>-<condition>', with the columns of ``episode``) and, for each
    log that is not None, its per-tick log in ``steps/``."""
    folder.mkdir(parents=True)
    if any(log is not None for log in logs.values()):
        (folder / STEPS_DIR).mkdir()
    conditions = sorted({key.split("-", 1)[1] for key in logs})
    (folder / MANIFEST_FILE).write_text(json.dumps({"status": status, "conditions": conditions, "config": config}))
    rows = []
    for key, log in logs.items():
        participant, condition = key.split("-", 1)
        rows.append({"participant": int(participant), "condition": condition, **(episode or {})})
        if log is not None:
            log.to_csv(folder / STEPS_DIR / f"{key}.csv.gz", index=False)
    pd.DataFrame(rows).to_csv(folder / EPISODES_CSV, index=False)
    return folder
