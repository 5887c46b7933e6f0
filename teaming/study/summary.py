"""A results folder kept as its summary: the manifest and the episode table, without per-tick logs.

A finished study's per-tick logs (``steps/``) are most of its size: 25 MB for the
paper's 78 trials, against about 60 kB for ``manifest.json`` and ``episodes.csv``.
``keep_summaries`` copies the summaries of every complete study under a folder (a
study, a ``--replicates`` parent, or a tree of them) to another folder, with the
parents' index files, so that a long campaign can be archived, moved between
machines or committed, and then finished there: a study kept this way (manifest
``complete``, ``episodes.csv`` with one row per planned trial, no ``trials/``
folder) counts as finished on ``--resume``, and its table is read back as it is.
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from teaming.study.design import PlannedTrial
from teaming.study.results import (
    EPISODES_CSV,
    MANIFEST_FILE,
    STATUS_COMPLETE,
    STEPS_DIR,
    TRIALS_DIR,
    ResultsFolderError,
    study_status,
)

SUMMARY_FILES = (MANIFEST_FILE, EPISODES_CSV)
"""What is kept of a complete study."""
INDEX_SUFFIXES = (".json", ".csv", ".md")
"""Files beside the study folders (``replicates.json``, a campaign's tables) that are kept too."""


def is_summary(root: Path) -> bool:
    """Whether ``root`` is a study kept as its summary: a ``complete`` manifest, ``episodes.csv``, no ``trials/``."""
    root = Path(root)
    if (root / TRIALS_DIR).exists() or not (root / EPISODES_CSV).is_file():
        return False
    return study_status(root) == STATUS_COMPLETE


def summary_table(root: Path, trials: Sequence[PlannedTrial]) -> pd.DataFrame:
    """The episode table of a study kept as its summary; ResultsFolderError unless it holds every planned trial."""
    root = Path(root)
    try:
        table = pd.read_csv(root / EPISODES_CSV)
        keys = {f"{p}-{c}" for p, c in zip(table["participant"], table["condition"])}
    except (OSError, ValueError, KeyError, pd.errors.ParserError) as error:
        raise ResultsFolderError(f"{root}: cannot --resume, episodes.csv is unreadable ({error}); expected "
                                 "the table of a complete study") from None
    missing = sorted({t.key for t in trials} - keys)
    if missing or len(table) != len(trials):
        raise ResultsFolderError(f"{root}: cannot --resume, its manifest says complete but episodes.csv has "
                                 f"{len(table)} rows for {len(trials)} planned trials (missing: "
                                 f"{', '.join(missing[:3]) or 'none'}); expected one row per planned trial")
    return table


@dataclass(frozen=True)
class KeptSummaries:
    """What ``keep_summaries`` did: the studies copied, those left out (not complete), and those
    already whole in the destination, which are never replaced."""

    kept: tuple[Path, ...]
    """The complete studies' folders, relative to the source."""
    skipped: tuple[tuple[Path, str], ...]
    """The other studies' folders (relative) with their manifest status."""
    index_files: tuple[Path, ...]
    """The parents' index files copied (relative)."""
    not_replaced: tuple[Path, ...] = ()
    """Complete studies of the source whose destination is a full results folder (it has
    ``trials/`` or ``steps/``): left as they are, so that restoring an archive over a running
    campaign never touches its own records."""


def keep_summaries(source: Path, dest: Path) -> KeptSummaries:
    """Copy the summary of every complete study under ``source`` to the same place under ``dest``.

    Studies that are not complete are left out (they would run again, whole, on
    ``--resume`` from ``dest``); the index files of the folders above the studies
    (``replicates.json``, ``*.csv``, ``*.md``) are copied. Summaries already in
    ``dest`` are replaced; a full results folder there (with ``trials/`` or
    ``steps/``) is left alone. ResultsFolderError when ``source`` holds no study,
    or ``dest`` is a file, lies inside ``source`` or holds it. OSError when a file
    cannot be written.
    """
    source, dest = Path(source).resolve(), Path(dest).resolve()
    if not source.is_dir():
        raise ResultsFolderError(f"{source}: not a folder; expected a results folder or a parent of several")
    if dest.exists() and not dest.is_dir():
        raise ResultsFolderError(f"{dest}: is a file; expected a folder to write the summaries in")
    if dest == source or source in dest.parents:
        raise ResultsFolderError(f"{dest}: inside the source {source}; expected a folder outside it")
    if dest in source.parents:
        raise ResultsFolderError(f"{dest}: holds the source {source}; expected a folder outside it")
    studies = sorted(p.parent for p in source.rglob(MANIFEST_FILE))
    if not studies:
        raise ResultsFolderError(f"{source}: holds no manifest.json; expected a results folder or a parent of several")
    kept: list[Path] = []
    skipped: list[tuple[Path, str]] = []
    not_replaced: list[Path] = []
    for study in studies:
        relative = study.relative_to(source)
        status = study_status(study)
        if status != STATUS_COMPLETE or not (study / EPISODES_CSV).is_file():
            skipped.append((relative, status))
            continue
        target = dest / relative
        if (target / TRIALS_DIR).exists() or (target / STEPS_DIR).exists():
            not_replaced.append(relative)
            continue
        target.mkdir(parents=True, exist_ok=True)
        for name in SUMMARY_FILES:
            shutil.copy2(study / name, target / name)
        kept.append(relative)
    study_set = set(studies)
    index_files: list[Path] = []
    parents = {parent for study in studies for parent in study.parents if source in (parent, *parent.parents)}
    for parent in sorted(parents - study_set):
        for path in sorted(parent.iterdir()):
            if path.is_file() and path.suffix in INDEX_SUFFIXES:
                relative = path.relative_to(source)
                (dest / relative).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(path, dest / relative)
                index_files.append(relative)
    return KeptSummaries(tuple(kept), tuple(skipped), tuple(index_files), tuple(not_replaced))
