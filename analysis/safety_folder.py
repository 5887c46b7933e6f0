"""Reading a safety evaluation folder (``tools/safety_study.py --out DIR``): its complete studies, scene by
scene and arm by arm, and the order its tables list schedulers in. Shared by the command lines that read
one (``analysis.safety_table``, ``analysis.closest_approach``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from analysis.load import ResultsError
from analysis.replicates_folder import complete_studies
from teaming.study.scenes import ARMS
from teaming.study.scenes import EVALUATION_INDEX_FILE as INDEX_FILE


def evaluation_studies(root: Path) -> tuple[list[tuple[str, str, int, Path]], list[str], int]:
    """(scene, arm name, replicate, folder) of every complete study under ``root``, in the index's scene
    order then ``ARMS`` order; the scenes; and how many studies were left out as not complete."""
    index_path = root / INDEX_FILE
    if not index_path.exists():
        raise ResultsError(f"{root}: no {INDEX_FILE} (expected a folder written by tools/safety_study.py --out DIR)")
    try:
        scenes = [str(s) for s in json.loads(index_path.read_text())["scenes"]]
    except (OSError, ValueError, KeyError, TypeError):
        raise ResultsError(f"{index_path}: unreadable (expected the JSON tools/safety_study.py writes)") from None
    studies, left_out = [], 0
    for scene in scenes:
        for arm in ARMS.values():
            parent = root / scene / arm.name
            if not parent.is_dir():
                continue
            complete, not_complete = complete_studies(parent)
            left_out += sum(not_complete.values())
            studies.extend((scene, arm.name, replicate, folder) for replicate, folder in complete)
    return studies, scenes, left_out


def scheduler_order() -> list[str]:
    """Every scheduler an evaluation runs, as its tables name them (condition plus the arm's suffix),
    in ``ARMS`` order."""
    return [f"{c}{arm.suffix}" for arm in ARMS.values() for c in arm.conditions]


def ordered(table: pd.DataFrame, scenes: Sequence[str] | None = None) -> pd.DataFrame:
    """``table``'s rows by scene (``scenes``' order, else first appearance; a table may have no scene
    column), then scheduler in ``ARMS`` order (others after, by name)."""
    rank = {s: i for i, s in enumerate(scheduler_order())}
    keyed = table.assign(_c=table["scheduler"].map(rank).fillna(len(rank)))
    keys = ["_c", "scheduler"]
    if "scene" in table.columns:
        scene_order = list(scenes) if scenes is not None else list(dict.fromkeys(table["scene"]))
        rank_scene = {s: i for i, s in enumerate(scene_order)}
        keyed, keys = keyed.assign(_s=table["scene"].map(rank_scene).fillna(len(rank_scene))), ["_s", *keys]
    return keyed.sort_values(keys, kind="stable").drop(columns=[k for k in keys if k.startswith("_")]).reset_index(drop=True)
