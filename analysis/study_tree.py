"""The complete studies a folder holds, whichever of the three kinds it is.

A folder is one study (``python -m teaming.run``: ``episodes.csv``), a replicates parent
(``--replicates K``: ``replicates.json``) or a safety evaluation (``tools/safety_study.py --out
DIR``: ``safety_study.json``). :func:`studies_under` lists its complete studies with the keys that
tell them apart (scene and replicate, as far as the folder has them) and the suffix its arm gives
the schedulers' names (``+ssm`` for a monitored arm of an evaluation). Shared by the command lines
that read every trial of such a folder (``analysis.closest_approach``, ``analysis.hand_speeds``),
which :func:`read_trial_logs` walks, study by study and trial by trial, through the per-tick logs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from analysis.load import ResultsError, load_results, read_manifest
from analysis.replicates_folder import complete_studies
from analysis.safety_folder import evaluation_studies
from analysis.steps import read_steps, steps_path
from teaming.study.replicates import INDEX_FILE as REPLICATES_INDEX
from teaming.study.results import EPISODES_CSV, EPISODES_PARQUET, STEPS_DIR
from teaming.study.scenes import ARMS
from teaming.study.scenes import EVALUATION_INDEX_FILE as EVALUATION_INDEX

StudyEntry = tuple[dict[str, Any], Path, str]
"""(keys: ``{"scene", "replicate"}`` as far as known, the study folder, the scheduler suffix)."""


def studies_under(root: Path) -> list[StudyEntry]:
    """Every complete study ``root`` holds: an evaluation's (scene, replicate), a parent's (replicate),
    or ``root`` itself; ResultsError (one line) if it is none of the three."""
    root = Path(root)
    if (root / EVALUATION_INDEX).exists():
        studies, _, _ = evaluation_studies(root)
        return [({"scene": scene, "replicate": replicate}, folder, ARMS[arm].suffix)
                for scene, arm, replicate, folder in studies]
    if (root / REPLICATES_INDEX).exists():
        complete, _ = complete_studies(root)
        return [({"replicate": replicate}, folder, "") for replicate, folder in complete]
    if (root / EPISODES_CSV).exists() or (root / EPISODES_PARQUET).exists():
        return [({}, root, "")]
    raise ResultsError(f"{root}: not a study folder, a replicates parent or a safety evaluation (expected "
                       f"{EPISODES_CSV}, {REPLICATES_INDEX} or {EVALUATION_INDEX})")


TrialReader = Callable[[pd.DataFrame, Any, Any], dict[str, Any]]
"""``(per-tick log, what ``prepare`` made of the study's manifest, the trial's episodes row as a named
tuple) -> its row``."""


def _all(episodes: pd.DataFrame, folder: Path) -> pd.DataFrame:
    return episodes


def _manifest(manifest: dict[str, Any]) -> Any:
    return manifest


KEY_COLUMNS: tuple[str, ...] = ("scene", "replicate", "participant", "scheduler")
"""The columns that say which trial a row is (``scene`` and ``replicate`` where the folder has them)."""


def read_trial_logs(root: Path, read: TrialReader, columns: Sequence[str],
                    select: Callable[[pd.DataFrame, Path], pd.DataFrame] = _all,
                    prepare: Callable[[dict[str, Any]], Any] = _manifest,
                    progress: bool = True, studies: list[StudyEntry] | None = None,
                    need_a_log: bool = False) -> tuple[pd.DataFrame, int]:
    """``read`` applied to the per-tick log of every trial that ``select(episodes, folder)`` keeps, in
    every complete study under ``root``: one row per trial, with the :data:`KEY_COLUMNS` the folder
    has and then ``columns``, what ``read`` returns (every column when no trial is kept); and how
    many kept trials had no log. ``prepare`` turns each study's manifest, once, into what ``read``
    needs of it (default: the manifest). ResultsError (one line, naming the file) if ``root`` holds no
    complete study, no per-tick logs at all, a manifest ``prepare`` cannot use or a log ``read``
    cannot use, and, with ``need_a_log``, if no kept trial has a log. ``studies``:
    :func:`studies_under` of ``root``, where the caller has it already."""
    from tqdm import tqdm

    studies = studies_under(root) if studies is None else studies
    if not studies:
        raise ResultsError(f"{root}: no complete study yet")
    if not any((folder / STEPS_DIR).is_dir() for _, folder, _ in studies):
        raise ResultsError(f"{root}: no per-tick logs ({STEPS_DIR}/) in its {len(studies)} complete stud"
                           f"{'y' if len(studies) == 1 else 'ies'}; kept summaries have none, so read the "
                           "studies' own results folders")
    rows, missing = [], 0
    for keys, folder, suffix in tqdm(studies, desc="studies", unit="study", disable=not progress or len(studies) < 2):
        chosen = select(load_results(folder, min_conditions=1).episodes, folder)
        if chosen.empty:
            continue
        try:
            study = prepare(read_manifest(folder))
        except ResultsError as error:
            raise ResultsError(f"{folder}: {error}") from None
        for trial in chosen.itertuples(index=False):
            try:
                path = steps_path(folder, int(trial.participant), str(trial.condition))
            except ResultsError:
                missing += 1
                continue
            log = read_steps(path)  # its own errors name the file
            try:
                row = read(log, study, trial)
            except ResultsError as error:
                raise ResultsError(f"{path}: {error}") from None
            rows.append({**keys, "participant": int(trial.participant), "scheduler": f"{trial.condition}{suffix}",
                         **row})
    if need_a_log and not rows:
        raise ResultsError(f"{root}: none of its {missing} trials has a per-tick log; expected the studies' "
                           "own results folders (kept summaries have none)")
    every = [*KEY_COLUMNS, *columns]
    present = {key for row in rows for key in row}
    return pd.DataFrame(rows).reindex(columns=[c for c in every if c in present] or every), missing
