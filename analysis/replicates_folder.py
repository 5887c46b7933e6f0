"""Reading a replicates parent: the studies ``python -m teaming.run --replicates K`` wrote, and their records.

A parent's ``replicates.json`` lists its K studies, each a results folder. :func:`read_records`
judges every complete one (:func:`analysis.replication.study_record`) and counts the rest by
status. Shared by the command lines that pool replicated studies (``analysis.replicate``,
``analysis.populations``).
"""

from __future__ import annotations

import json
from pathlib import Path

from analysis.load import FINISHED_STATUS, ResultsError, load_results, read_manifest
from analysis.replication import StudyRecord, study_record
from analysis.verdicts import judged_on_the_paper
from teaming.study.replicates import INDEX_FILE
from teaming.study.results import study_status


def study_folders(parent: Path) -> list[Path]:
    """The K study folders ``replicates.json`` lists, in replicate order; ResultsError (one line) if
    ``parent`` is missing or is not a replicates parent."""
    if not parent.is_dir():
        raise ResultsError(f"{parent}: no such folder (expected a replicates parent written by "
                           "python -m teaming.run --replicates K)")
    index = parent / INDEX_FILE
    if not index.exists():
        raise ResultsError(f"{parent}: not a replicates parent (no {INDEX_FILE}; expected a folder written by "
                           "python -m teaming.run --replicates K)")
    try:
        studies = json.loads(index.read_text())["studies"]
        return [parent / str(s["folder"]) for s in studies]
    except (OSError, ValueError, KeyError, TypeError):
        raise ResultsError(f"{index}: unreadable (expected the JSON that teaming.run --replicates writes, "
                           "with a 'studies' list of folders)") from None


def complete_studies(parent: Path) -> tuple[list[tuple[int, Path]], dict[str, int]]:
    """(replicate number, folder) of each complete study ``parent`` lists, in replicate order, and
    {status: count} of the studies left out (not complete, missing, unreadable)."""
    complete: list[tuple[int, Path]] = []
    left_out: dict[str, int] = {}
    for replicate, folder in enumerate(study_folders(parent)):
        status = study_status(folder)
        if status == FINISHED_STATUS:
            complete.append((replicate, folder))
        else:
            left_out[status] = left_out.get(status, 0) + 1
    return complete, left_out


def read_records(parent: Path, alpha: float, progress: bool = True) -> tuple[list[StudyRecord], dict[str, int]]:
    """The records of the complete studies under ``parent`` and {status: count} of the studies left out."""
    from tqdm import tqdm

    listed, left_out = complete_studies(parent)
    complete = [folder for _, folder in listed]
    if not complete:
        shown = ", ".join(f"{n} {s}" for s, n in left_out.items()) or "none listed"
        raise ResultsError(f"{parent}: no complete study ({shown}); expected at least one whose manifest "
                           f"status is {FINISHED_STATUS!r}")
    records = []
    for folder in tqdm(complete, desc="studies", unit="study", disable=not progress):
        results = load_results(folder)
        if not judged_on_the_paper(results):
            raise ResultsError(f"{folder}: scenario {results.scenario!r}: the paper's teaming outcomes do not "
                               "apply (expected a gift-wrap study)")
        records.append(study_record(results, alpha))
    return records, left_out
