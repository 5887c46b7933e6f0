"""The results folder: its layout, the manifest, atomic writes, and what ``--resume`` finds finished."""

from __future__ import annotations

import importlib.util
import json
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import pandas as pd

import teaming
from teaming.schema import key_label
from teaming.study.design import PlannedTrial

MANIFEST_FILE = "manifest.json"
"""What ran and how it went: the config, the package, the trials, ``status``."""
EPISODES_CSV = "episodes.csv"
"""One row per finished trial (``episode_columns``), written when the study ends."""
EPISODES_PARQUET = "episodes.parquet"
"""The same table as Parquet, where pyarrow is installed."""
TRIALS_DIR = "trials"
"""Per trial, ``<participant>-<condition>.json``: its row and metrics, written last (the mark it is whole)."""
STEPS_DIR = "steps"
"""Per trial, its per-tick log, ``<participant>-<condition>`` with the suffix of its format."""
STEPS_SUFFIX_BY_FORMAT = {"parquet": ".parquet", "csv.gz": ".csv.gz"}
"""The per-tick log's file suffix by format (``steps_format``)."""
STATUS_RUNNING = "running"
"""The manifest ``status`` while trials run (or of a study killed before it could say otherwise)."""
STATUS_COMPLETE = "complete"
"""The manifest ``status`` of a study whose every planned trial ran."""
STATUS_INTERRUPTED = "interrupted"
"""The manifest ``status`` of a study stopped by the user (Ctrl-C, SIGTERM) with trials left."""
STATUS_INCOMPLETE = "incomplete"
"""The manifest ``status`` of a study some of whose trials failed (the rest are saved)."""


class ResultsFolderError(RuntimeError):
    """The results folder cannot be used as asked (not empty, or from another config)."""


def now_utc() -> str:
    """The current UTC time, ISO 8601 to the second (the manifest's timestamps)."""
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Write a file under a temporary name with ``write(tmp)``, then rename it into place."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(path: Path, data: Any) -> None:
    """Write ``data`` as indented JSON, atomically."""
    write_atomic(path, lambda tmp: tmp.write_text(json.dumps(data, indent=2) + "\n"))


def first_difference(folder: Any, now: Any, path: tuple[str, ...] = (),
                     labels: tuple[str, str] = ("in the folder", "now")) -> str | None:
    """Where the folder's config first differs from the current one, e.g.
    ``"[study] participants: 6 in the folder, 2 now"`` (``labels`` name the two sides);
    None if they are equal."""
    if isinstance(folder, dict) and isinstance(now, dict):
        for key in sorted(set(folder) | set(now), key=str):
            sub = (*path, str(key))
            if key not in folder or key not in now:
                old = json.dumps(folder[key]) if key in folder else "missing"
                new = json.dumps(now[key]) if key in now else "missing"
                return f"{key_label(sub)}: {old} {labels[0]}, {new} {labels[1]}"
            found = first_difference(folder[key], now[key], sub, labels)
            if found:
                return found
        return None
    if folder != now:
        where = key_label(path) if path else "the config"
        return f"{where}: {json.dumps(folder)} {labels[0]}, {json.dumps(now)} {labels[1]}"
    return None


@dataclass
class ResultsFolder:
    """The layout of one results folder (see docs/interfaces.md, "Results folder")."""

    root: Path

    @property
    def manifest(self) -> Path:
        """The folder's ``manifest.json``."""
        return self.root / MANIFEST_FILE

    def trial_json(self, trial: PlannedTrial) -> Path:
        """The trial's ``trials/<participant>-<condition>.json``, written last: the mark that it is whole."""
        return self.root / TRIALS_DIR / f"{trial.key}.json"

    def steps(self, trial: PlannedTrial, steps_format: str) -> Path:
        """The trial's per-tick log, ``steps/<participant>-<condition>.parquet`` (or ``.csv.gz``)."""
        suffix = STEPS_SUFFIX_BY_FORMAT["parquet" if steps_format == "parquet" else "csv.gz"]
        return self.root / STEPS_DIR / f"{trial.key}{suffix}"

    def make(self) -> None:
        """Create the folder's subfolders and remove temporary files a killed run left."""
        for sub in (TRIALS_DIR, STEPS_DIR):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
            for stale in (self.root / sub).glob(".*.tmp-*"):  # left by a killed run
                stale.unlink(missing_ok=True)


def steps_format() -> str:
    """How per-tick logs are written here: Parquet where pyarrow is installed, else gzipped CSV."""
    return "parquet" if importlib.util.find_spec("pyarrow") is not None else "csv.gz"



def episode_columns(metric_names: Sequence[str]) -> list[str]:
    """Columns of ``episodes.csv``: participant, condition, order, seed, the metrics, wall_time_s, sim_steps."""
    return ["participant", "condition", "order", "seed", *metric_names, "wall_time_s", "sim_steps"]


def episodes_table(rows: Sequence[Mapping[str, Any]], metric_names: Sequence[str]) -> pd.DataFrame:
    """The ``episodes.csv`` table of ``rows``, sorted by participant then condition name."""
    table = pd.DataFrame(list(rows), columns=episode_columns(metric_names))
    return table.sort_values(["participant", "condition"], kind="stable").reset_index(drop=True)


def check_writable(root: Path) -> None:
    """ResultsFolderError unless ``root`` is (or can be made) a folder this process can write in.

    Run before any trial, so that a results folder that cannot be written is the
    user's one-line mistake, not a failure after minutes of simulation.
    """
    if root.exists() and not root.is_dir():
        raise ResultsFolderError(f"--out {root}: is a file; expected a results folder")
    try:
        root.mkdir(parents=True, exist_ok=True)
        probe = root / f".write-test-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ResultsFolderError(f"--out {root}: cannot write there ({reason}); expected a folder "
                                 "this user can create and write") from None


class ManifestError(ValueError):
    """A ``manifest.json`` that cannot be read as a JSON object; the message is one line."""


def read_manifest(results_dir: Path) -> dict[str, Any]:
    """``manifest.json`` of a results folder as a dict, {} if the folder has none; ManifestError if unreadable.

    The one reader of the file this module writes: the viewer, ``--resume`` and
    ``analysis`` all read it through here.
    """
    manifest_path = Path(results_dir) / MANIFEST_FILE
    if not manifest_path.is_file():
        return {}
    try:
        manifest = json.loads(manifest_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ManifestError(f"{manifest_path}: not readable JSON ({error})") from None
    if not isinstance(manifest, dict):
        raise ManifestError(f"{manifest_path}: expected a JSON object, got {type(manifest).__name__}")
    return manifest


def study_status(results_dir: Path) -> str:
    """A results folder's manifest ``status`` (``STATUS_*``); ``"missing"`` without a manifest,
    ``"unreadable"`` when it cannot be read, ``"unknown"`` when it names none."""
    if not (Path(results_dir) / MANIFEST_FILE).exists():
        return "missing"
    try:
        return str(read_manifest(results_dir).get("status", "unknown"))
    except ManifestError:
        return "unreadable"


def new_manifest(config_json: Mapping[str, Any], names: Sequence[str]) -> dict[str, Any]:
    """The manifest of a new results folder: package, version, the resolved config, no runs yet."""
    return {
        "package": "teaming",
        "version": teaming.__version__,
        "name": config_json["study"]["name"],
        "seed": config_json["study"]["seed"],
        "conditions": list(config_json["study"]["conditions"]),
        "created_at": now_utc(),
        "finished_at": None,
        "status": STATUS_RUNNING,
        "steps_format": steps_format(),
        "metric_names": list(names),
        "config": dict(config_json),
        "runs": [],
        "trials": [],
    }


def open_folder(folder: ResultsFolder, config_json: Any, names: tuple[str, ...],
                resume: bool, make: bool = True) -> dict[str, Any]:
    """The folder's manifest: a new one, or (resume) the existing one if it matches the config.

    ``make=False`` leaves the folder's subfolders alone (a study kept as its summary).
    """
    root = folder.root
    occupied = root.is_dir() and any(p.name[:1] != "." for p in root.iterdir())
    if occupied and not resume:
        raise ResultsFolderError(
            f"{root}: the results folder is not empty; pass --resume to finish its study "
            "or --out to write somewhere else"
        )
    if occupied:
        try:
            manifest = read_manifest(root)
        except ManifestError:
            manifest = {}
        if not manifest:
            raise ResultsFolderError(
                f"{root}: cannot --resume, no readable manifest.json (not a results folder?)"
            )
        difference = first_difference(manifest.get("config"), config_json)
        if difference is None and list(manifest.get("metric_names", [])) != list(names):
            difference = "metric names differ from this version's"
        if difference is not None:
            raise ResultsFolderError(
                f"{root}: cannot --resume, manifest.json disagrees with the config at "
                f"{difference}; use --out for a new folder"
            )
        if make:
            folder.make()
        return manifest
    folder.make()
    return new_manifest(config_json, names)


def _steps_readable(path: Path, steps_format: str) -> bool:
    """Whether a per-tick log file is whole: its Parquet footer reads, or its gzip stream ends."""
    try:
        if steps_format == "parquet":
            import pyarrow.parquet as pq

            pq.read_metadata(path)
        else:
            import gzip

            with gzip.open(path, "rb") as stream:
                while stream.read(1 << 20):
                    pass
    except Exception:  # any unreadable file is a trial to run again
        return False
    return True


def completed_rows(folder: ResultsFolder, trials: Sequence[PlannedTrial], steps_format: str,
                   warn: Callable[[str], None]) -> dict[str, dict[str, Any]]:
    """Rows of the trials already whole in the folder: a readable JSON and a readable steps file.

    A trial whose files are truncated or corrupt counts as not finished: ``warn``
    gets one line saying so, and the trial runs again.
    """
    rows = {}
    for trial in trials:
        path, steps = folder.trial_json(trial), folder.steps(trial, steps_format)
        if not path.exists():
            continue
        try:
            row = json.loads(path.read_text())["row"]
            if not isinstance(row, dict) or row.get("participant") != trial.participant:
                raise ValueError("not a trial record")
        except (OSError, ValueError, KeyError, TypeError):
            warn(f"resume: {path.relative_to(folder.root)} is truncated or corrupt; "
                 f"running trial {trial.key} again")
            continue
        if not steps.is_file() or not _steps_readable(steps, steps_format):
            warn(f"resume: {steps.relative_to(folder.root)} is missing, truncated or corrupt; "
                 f"running trial {trial.key} again")
            continue
        rows[trial.key] = row
    return rows


def write_trial(folder: ResultsFolder, trial: PlannedTrial, metrics: Mapping[str, Any], log: pd.DataFrame,
                row: Mapping[str, Any], steps_format: str) -> None:
    """Write a trial's per-tick log, then its JSON (the mark that it is whole)."""
    steps = folder.steps(trial, steps_format)
    if steps_format == "parquet":
        write_atomic(steps, lambda tmp: log.to_parquet(tmp, index=False))
    else:
        write_atomic(steps, lambda tmp: log.to_csv(tmp, index=False, compression="gzip"))
    write_json(folder.trial_json(trial), {"row": dict(row), "metrics": dict(metrics),
                                          "finished_at": now_utc()})


def write_table(folder: ResultsFolder, rows: Mapping[str, Mapping[str, Any]], names: Sequence[str],
                parquet: bool) -> pd.DataFrame:
    """Write ``episodes.csv`` (and ``.parquet``) from the finished trials' rows; return the table."""
    table = episodes_table(list(rows.values()), names)
    write_atomic(folder.root / EPISODES_CSV, lambda tmp: table.to_csv(tmp, index=False))
    if parquet:
        write_atomic(folder.root / EPISODES_PARQUET, lambda tmp: table.to_parquet(tmp, index=False))
    return table
