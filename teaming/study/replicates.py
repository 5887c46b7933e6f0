"""Replicated studies: K independent studies of one design, each with its own derived seed and
results folder, under one parent folder that ``--resume`` finishes as a whole.

Replicate ``r`` of a study with seed ``s`` has the seed ``replicate_seeds(s, K)[r]``,
drawn from ``SeedSequence([s, REPLICATE_KEY])``, so the K studies are independent
of each other and of the original study's seed ``s`` itself, and the first K of a
larger K' are the same studies: ``--resume`` with a larger K grows a finished parent
folder (it runs only the new studies); a smaller K is refused. The parent's
``replicates.json`` records the design, K and every replicate's seed and folder.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np

from teaming.study.executors import ExecutorUnavailable, TrialFn
from teaming.study.results import ResultsFolderError, check_writable, now_utc, write_json
from teaming.study.runner import StudyOutcome, run_studies

REPLICATE_KEY = 0x5EED_2E9
"""Mixed into the study seed to derive the replicates' seeds (so replicate seeds are not 0, 1, 2...)."""
MAX_REPLICATES = 100_000
"""The largest K accepted (a sanity bound: 100,000 studies of 78 trials are years on one machine)."""
INDEX_FILE = "replicates.json"
"""The parent folder's record of the replicates."""


def replicate_seeds(seed: int, count: int) -> list[int]:
    """The study seeds of replicates ``0 .. count-1`` of a study with seed ``seed``: distinct, in [0, 2**32)."""
    if not 1 <= count <= MAX_REPLICATES:
        raise ValueError(f"--replicates {count}: expected an integer in [1, {MAX_REPLICATES}]")
    seeds: list[int] = []
    taken: set[int] = set()
    state = np.random.SeedSequence([seed, REPLICATE_KEY]).generate_state(count + 64, dtype=np.uint32)
    for value in state.tolist():
        if value not in taken:
            taken.add(value)
            seeds.append(int(value))
        if len(seeds) == count:
            break
    return seeds


def replicate_folder(parent: Path, index: int, seed: int) -> Path:
    """``<parent>/replicate-<index:03d>-seed-<seed>``."""
    return parent / f"replicate-{index:03d}-seed-{seed}"


def index_studies(parent: Path, seeds: Sequence[int]) -> list[dict[str, Any]]:
    """The ``studies`` list of ``replicates.json``: per replicate its number, seed and folder name."""
    return [{"replicate": r, "seed": s, "folder": replicate_folder(parent, r, s).name} for r, s in enumerate(seeds)]


def planned_index(config: Any, count: int, parent: Path) -> dict[str, Any]:
    """The ``replicates.json`` that ``count`` replicates of ``config``'s study under ``parent`` write."""
    return {"package": "teaming", "created_at": now_utc(), "name": config.study.name,
            "base_seed": config.study.seed, "replicates": count,
            "studies": index_studies(parent, replicate_seeds(config.study.seed, count))}


def check_parent(config: Any, count: int, parent: Path, *, resume: bool, flag: str = "--replicates",
                 action: str = "--resume") -> dict[str, Any] | None:
    """The index ``parent`` holds (None if none); ResultsFolderError (one line) if ``count`` replicates
    of ``config``'s study cannot finish or grow it: the one rule of what a replicates folder accepts.

    ``flag`` names the option that sets ``count`` and ``action`` what the caller does to the folder,
    in the message."""
    return _check_index(Path(parent), planned_index(config, count, Path(parent)), resume, flag, action)


def _check_index(parent: Path, index: dict[str, Any], resume: bool, flag: str = "--replicates",
                 action: str = "--resume") -> dict[str, Any] | None:
    """The parent's index as it is, None if it has none; ResultsFolderError if ``index`` cannot use the folder.

    On ``--resume`` the folder may grow (a larger K adds studies after the ones it has, whose seeds
    do not depend on K) but not shrink, and its base seed must be the same."""
    path = parent / INDEX_FILE
    if not path.exists():
        occupied = parent.is_dir() and any(p.name[:1] != "." for p in parent.iterdir())
        if occupied:
            raise ResultsFolderError(f"{parent}: the folder is not empty and holds no {INDEX_FILE}; "
                                     "use --out for a new parent folder")
        return None
    if not resume:
        raise ResultsFolderError(f"{parent}: the replicates folder is not empty; pass --resume to finish "
                                 "its studies or --out to write somewhere else")
    try:
        old = json.loads(path.read_text())
    except (OSError, ValueError):
        raise ResultsFolderError(f"{parent}: cannot {action}, {INDEX_FILE} is unreadable") from None
    if old.get("base_seed") != index["base_seed"]:
        raise ResultsFolderError(f"{parent}: cannot {action}, {INDEX_FILE} has base_seed = "
                                 f"{old.get('base_seed')!r}, now {index['base_seed']!r}; use --out for a new folder")
    if old.get("name") != index["name"]:
        raise ResultsFolderError(f"{parent}: cannot {action}, {INDEX_FILE} holds study {old.get('name')!r}, now "
                                 f"{index['name']!r}; use --out for a new folder")
    if not isinstance(old.get("replicates"), int) or isinstance(old["replicates"], bool):
        raise ResultsFolderError(f"{parent}: cannot {action}, {INDEX_FILE} has no whole number of replicates "
                                 f"({old.get('replicates')!r}); use --out for a new folder")
    if old["replicates"] > index["replicates"]:
        raise ResultsFolderError(f"{parent}: cannot {action}, {INDEX_FILE} has replicates = "
                                 f"{old['replicates']}, now {index['replicates']}; a replicates folder "
                                 f"grows but does not shrink: pass {flag} {old['replicates']} or more, "
                                 "or --out for a new folder")
    if old.get("studies") != index["studies"][:old["replicates"]]:
        raise ResultsFolderError(f"{parent}: cannot {action}, {INDEX_FILE} lists other studies than its "
                                 f"base seed gives; use --out for a new folder")
    return old


def run_replicates(config: Any, count: int, *, parent: Path, trial_fn: TrialFn | None = None, jobs: int = 1,
                   executor: Literal["local", "ray"] = "local", resume: bool = False, progress: bool = False,
                   warn: Callable[[str], None] | None = None) -> list[StudyOutcome]:
    """Run ``count`` replicates of ``config``'s study under ``parent``; one outcome per replicate.

    Raises ValueError for a bad ``count`` and ResultsFolderError for a parent
    folder that cannot be used, before any trial.
    """
    seeds = replicate_seeds(config.study.seed, count)
    parent = Path(parent)
    check_writable(parent)
    index = planned_index(config, count, parent)
    old = _check_index(parent, index, resume)
    studies: Sequence[tuple[Any, Path]] = [
        (dataclasses.replace(config, study=dataclasses.replace(config.study, seed=s)), replicate_folder(parent, r, s))
        for r, s in enumerate(seeds)]
    grown = old is not None and old["replicates"] < count
    if old is None:
        write_json(parent / INDEX_FILE, index)
    elif grown:  # the same studies first, then the new ones
        write_json(parent / INDEX_FILE, {**index, "created_at": old.get("created_at", index["created_at"]),
                                         "grown_at": index["created_at"]})
    extra = {"warn": warn} if warn is not None else {}
    # Each replicate folder resumes on its own; a new parent makes new folders.
    try:
        return run_studies(studies, trial_fn, jobs=jobs, executor=executor, resume=True, progress=progress,
                           desc=f"{config.study.name} x{count}", **extra)
    except (ResultsFolderError, ExecutorUnavailable):  # refused before any trial: the folder stays as it was
        if grown:
            write_json(parent / INDEX_FILE, old)
        raise
