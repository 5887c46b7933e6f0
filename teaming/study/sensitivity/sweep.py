"""Every sample point of a design run as a study, into ``<stage>/point-NNNN/``, resumably.

Each point is a normal results folder (``teaming.study.results``) written by
``teaming.study.runner.run_studies``, the same executors as ``teaming.run``
(worker processes or Ray). A rerun leaves a point whose manifest says
``complete`` alone and resumes the others (their finished trials are kept).
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from tqdm import tqdm

from teaming.study.executors import TrialFn
from teaming.study.results import STATUS_COMPLETE, study_status
from teaming.study.runner import StudyOutcome, run_studies
from teaming.study.sensitivity.factors import Factor, apply_factors

TRIALS_PER_WORKER = 8
"""Points are handed to the executor in batches of about this many trials per worker, so the
workers stay busy across points and the progress bar moves once per batch."""


def point_folder(stage_dir: Path, index: int) -> Path:
    """``<stage_dir>/point-<index:04d>``."""
    return Path(stage_dir) / f"point-{index:04d}"


def point_configs(config: Any, factors: Sequence[Factor], samples: NDArray[np.float64], study_seed: int) -> list[Any]:
    """The ExperimentConfig of every sample row: ``config`` with the factors set and the [study] seed
    ``study_seed`` (the same at every point: common random numbers)."""
    seeded = dataclasses.replace(config, study=dataclasses.replace(config.study, seed=int(study_seed)))
    return [apply_factors(seeded, factors, row) for row in np.asarray(samples, float)]


@dataclass(frozen=True)
class SweepOutcome:
    """Where a stage's points are, and how its run went."""

    folders: list[Path]
    ran: list[int]
    """Indices of the points this call ran (the others were complete already)."""
    failed: list[StudyOutcome]
    """The studies of this call with a failed trial."""


def run_points(config: Any, factors: Sequence[Factor], samples: NDArray[np.float64], stage_dir: Path, *,
               study_seed: int, trial_fn: TrialFn | None = None, jobs: int = 1,
               executor: Literal["local", "ray"] = "local", progress: bool = False, desc: str = "points",
               metric_names: Sequence[str] | None = None,
               warn: Callable[[str], None] | None = None) -> SweepOutcome:
    """Run every point of ``samples`` (rows, one column per factor) not yet complete in ``stage_dir``.

    ``trial_fn`` and ``metric_names`` default to the scenario's. The points' configs are
    built batch by batch (each through the config loader, about a second apiece, next to
    minutes of study); :func:`teaming.study.sensitivity.check_factors` has checked every
    range beforehand. Raises FactorError for a row the config refuses and
    ResultsFolderError for a point folder that holds another config.
    """
    stage_dir = Path(stage_dir)
    samples = np.asarray(samples, float)
    folders = [point_folder(stage_dir, i) for i in range(len(samples))]
    todo = [i for i, folder in enumerate(folders) if study_status(folder) != STATUS_COMPLETE]
    trials_per_point = max(1, config.study.participants * len(config.study.conditions))
    batch = max(1, math.ceil(TRIALS_PER_WORKER * jobs / trials_per_point))
    extra: dict[str, Any] = {"warn": warn} if warn is not None else {}
    failed: list[StudyOutcome] = []
    stage_dir.mkdir(parents=True, exist_ok=True)
    with tqdm(total=len(folders), initial=len(folders) - len(todo), unit="point", desc=desc,
              disable=not progress, dynamic_ncols=True, file=sys.stderr) as bar:
        for start in range(0, len(todo), batch):
            chosen = todo[start:start + batch]
            configs = point_configs(config, factors, samples[chosen], study_seed)
            outcomes = run_studies(list(zip(configs, (folders[i] for i in chosen))), trial_fn, jobs=jobs,
                                   executor=executor, resume=True, metric_names=metric_names, **extra)
            failed += [o for o in outcomes if not o.ok]
            bar.update(len(chosen))
    return SweepOutcome(folders, todo, failed)
