"""Reading a results folder (``manifest.json`` + ``episodes.csv`` / ``.parquet``) into memory.

The folder's format is fixed in ``docs/interfaces.md``; this module checks what the
analysis relies on and turns every problem into one readable :class:`ResultsError`.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from teaming.study import results as study_results

BOOL_COLUMNS: tuple[str, ...] = ("collided", "completed", "contact", "tracking_excluded")
"""Columns of ``episodes.csv`` that hold True/False."""

TEXT_COLUMNS: tuple[str, ...] = ("end_reason",)
"""Metrics that are words, not numbers: how a trial ended (``completed``, ``time_limit``, ``stalled``)."""

BOOKKEEPING_COLUMNS: tuple[str, ...] = ("participant", "condition", "order", "seed", "wall_time_s", "sim_steps")
"""Columns of ``episodes.csv`` that describe a trial rather than measure it."""

_TRUE = {"true", "1", "yes"}
_FALSE = {"false", "0", "no"}


class ResultsError(ValueError):
    """A results folder the analysis cannot read; the message is one line for the user."""


@dataclass(frozen=True)
class Results:
    """A results folder in memory.

    ``episodes``: one row per successful trial, sorted by participant, then by
    condition in ``conditions`` order. ``conditions``: the conditions that have
    at least one trial, in the manifest's order; ``empty_conditions``: those the
    manifest names but no trial of which succeeded. ``failed_trials``: the
    manifest's trial records whose ``error`` is set.
    """

    path: Path
    manifest: dict[str, Any]
    episodes: pd.DataFrame
    conditions: tuple[str, ...]
    source: str
    empty_conditions: tuple[str, ...] = ()
    failed_trials: tuple[dict[str, Any], ...] = field(default_factory=tuple)

    @property
    def name(self) -> str:
        """The study's config name (the folder's name if the manifest has none)."""
        return str(self.manifest.get("name") or self.path.name)

    @property
    def scenario(self) -> str:
        """The study's ``[study] scenario`` (see :func:`scenario_of`)."""
        return scenario_of(self.manifest)

    @property
    def unfinished(self) -> str | None:
        """Why the study is not finished (see :func:`unfinished_reason`), None if it is."""
        return unfinished_reason(self.manifest, len(self.episodes))

    def unfinished_note(self) -> str | None:
        """One sentence for the top of a report (and stderr) when the study is not finished, else None."""
        reason = self.unfinished
        if reason is None:
            return None
        n = len(self.episodes)
        return (f"{self.path}: the study is not finished ({reason}); "
                f"the analysis covers the {n} trial{'s' if n != 1 else ''} with results only")


def read_manifest(results_dir: Path) -> dict[str, Any]:
    """``manifest.json`` of the folder as a dict, {} if the folder has none; ResultsError if unreadable
    (the study's own reader, ``teaming.study.results.read_manifest``)."""
    try:
        return study_results.read_manifest(results_dir)
    except study_results.ManifestError as error:
        raise ResultsError(str(error)) from None


DEFAULT_SCENARIO = "gift_wrap"
"""The scenario of a manifest whose config names none (folders written before ``[study] scenario``)."""


def config_section(manifest: dict[str, Any], section: str) -> dict[str, Any]:
    """Section ``section`` of the manifest's resolved config ({} when absent)."""
    config = manifest.get("config")
    body = config.get(section) if isinstance(config, dict) else None
    return body if isinstance(body, dict) else {}


def scenario_of(manifest: dict[str, Any]) -> str:
    """The manifest's ``[study] scenario``, :data:`DEFAULT_SCENARIO` when it names none."""
    return str(config_section(manifest, "study").get("scenario", DEFAULT_SCENARIO))


def flat_config(manifest: dict[str, Any]) -> dict[tuple[str, str], Any]:
    """The manifest's resolved config as {(section, dotted key): value}, in the manifest's order.

    Nested tables become dotted keys (``"spread.speed"``); an empty table is one
    entry with its own value ({}), so that no section disappears.
    """
    flat: dict[tuple[str, str], Any] = {}

    def walk(section: str, prefix: tuple[str, ...], value: Any) -> None:
        if isinstance(value, dict) and value:
            for key, inner in value.items():
                walk(section, (*prefix, str(key)), inner)
        else:
            flat[(section, ".".join(prefix))] = value

    config = manifest.get("config")
    for section, body in (config.items() if isinstance(config, dict) else ()):
        walk(str(section), (), body)
    return flat


FINISHED_STATUS = study_results.STATUS_COMPLETE
"""The manifest ``status`` of a study whose every trial ran (``running``, ``interrupted``,
``incomplete`` are not)."""


def planned_trials(manifest: dict[str, Any]) -> int | None:
    """Trials the study planned: ``[study] participants`` x its conditions (None if the manifest does not say)."""
    study = config_section(manifest, "study")
    participants = manifest.get("participants", study.get("participants"))
    conditions = manifest.get("conditions", study.get("conditions"))
    if isinstance(participants, bool) or not isinstance(participants, int) or not isinstance(conditions, list):
        return None
    return participants * len(conditions)


def unfinished_reason(manifest: dict[str, Any], n_results: int) -> str | None:
    """Why the manifest's study is not finished, as a clause ("status 'running'; 4 of 6 planned
    trials have results; 1 trial failed"), or None when it is finished or there is no manifest.

    ``n_results``: the trials with a row in ``episodes.csv``.
    """
    if not manifest:
        return None
    reasons = []
    status = manifest.get("status")
    if status is not None and status != FINISHED_STATUS:
        reasons.append(f"status {status!r}")
    planned = planned_trials(manifest)
    if planned is not None and n_results < planned:
        reasons.append(f"{n_results} of {planned} planned trials have results")
    failed = sum(1 for t in manifest.get("trials") or () if isinstance(t, dict) and t.get("error"))
    if failed:
        reasons.append(f"{failed} trial{'s' if failed != 1 else ''} failed")
    return "; ".join(reasons) or None


def _read_episodes(path: Path) -> tuple[pd.DataFrame, str]:
    parquet, csv = path / study_results.EPISODES_PARQUET, path / study_results.EPISODES_CSV
    have_pyarrow = importlib.util.find_spec("pyarrow") is not None
    try:
        if parquet.exists() and have_pyarrow:
            return pd.read_parquet(parquet), parquet.name
        if csv.exists():
            return pd.read_csv(csv), csv.name
    except Exception as error:  # a damaged file: any reader error becomes one line
        raise ResultsError(f"{path}: cannot read episodes ({type(error).__name__}: {error})") from None
    if parquet.exists():
        raise ResultsError(f'{parquet}: reading it needs pyarrow (pip install "teaming[parquet]"), and there is no episodes.csv')
    raise ResultsError(f"{path}: no episodes.csv in this folder (is it a results folder written by python -m teaming.run?)")


def _as_bool(column: pd.Series, name: str, source: str) -> pd.Series:
    if pd.api.types.is_bool_dtype(column):
        return column
    text = column.astype("string").str.strip().str.lower()
    known = text.isin(_TRUE | _FALSE) | text.isna()
    if not known.all():
        bad = column[~known].iloc[0]
        raise ResultsError(f"{source}: column {name} holds {bad!r}: expected True or False")
    return text.isin(_TRUE).where(text.notna()).astype("boolean")


def flags(column: pd.Series) -> pd.Series:
    """A true/false column of a loaded table as plain bools, a missing value counting as False (a
    trial with no ``contact`` value counts as one without contact)."""
    return column.astype("boolean").fillna(False).astype(bool)


def metric_columns(episodes: pd.DataFrame, manifest: dict[str, Any]) -> list[str]:
    """The columns of ``episodes`` that must hold numbers: the manifest's ``metric_names``
    (every column but participant and condition without a manifest), true/false ones excepted."""
    names = manifest.get("metric_names")
    if not isinstance(names, list):
        names = [c for c in episodes.columns if c not in ("participant", "condition")]
    return [str(c) for c in names if c in episodes.columns and c not in BOOL_COLUMNS + TEXT_COLUMNS]


def check_numeric(episodes: pd.DataFrame, columns: list[str], source: str) -> None:
    """ResultsError naming the first cell of ``columns`` that is neither a number nor empty.

    The row counts the file's data rows from 1 (in a CSV it is on line row + 1).
    """
    for name in columns:
        column = episodes[name]
        if pd.api.types.is_numeric_dtype(column) or pd.api.types.is_bool_dtype(column):
            continue
        bad = pd.to_numeric(column, errors="coerce").isna() & column.notna()
        if bad.any():
            i = int(bad.to_numpy().argmax())
            who = f" (participant {episodes['participant'].iloc[i]}, condition {episodes['condition'].iloc[i]})"
            raise ResultsError(f"{source}: row {i + 1}{who}, column {name}: {column.iloc[i]!r} is not a number")


def load_results(path: str | Path, min_conditions: int = 2) -> Results:
    """The results folder at ``path`` (see :class:`Results`); raises :class:`ResultsError`.

    A folder with trials of fewer than ``min_conditions`` conditions is refused (comparing
    methods needs two; a table per scheduler, such as ``analysis.safety_table``'s, needs one).

    Reads ``episodes.parquet`` when present and pyarrow is installed, else
    ``episodes.csv``; a missing ``manifest.json`` is allowed (conditions then
    come from the data in order of appearance).
    """
    path = Path(path)
    if not path.exists():
        raise ResultsError(f"{path}: no such results folder")
    if not path.is_dir():
        raise ResultsError(f"{path}: not a folder (expected a results folder with episodes.csv)")
    manifest = read_manifest(path)
    episodes, source = _read_episodes(path)

    missing = [c for c in ("participant", "condition") if c not in episodes.columns]
    if missing:
        raise ResultsError(f"{path / source}: missing column(s) {', '.join(missing)}")
    if episodes.empty:
        raise ResultsError(f"{path / source}: no trials (every trial failed, or the study has not run)")
    check_numeric(episodes, metric_columns(episodes, manifest), str(path / source))
    participant = pd.to_numeric(episodes["participant"], errors="coerce")
    if participant.isna().any() or not (participant == participant.round()).all():
        raise ResultsError(f"{path / source}: column participant must hold whole numbers")
    episodes = episodes.assign(participant=participant.astype(int), condition=episodes["condition"].astype(str))
    for name in BOOL_COLUMNS:
        if name in episodes.columns:
            episodes[name] = _as_bool(episodes[name], name, str(path / source))

    duplicated = episodes.duplicated(["participant", "condition"])
    if duplicated.any():
        row = episodes[duplicated].iloc[0]
        raise ResultsError(
            f"{path / source}: participant {row['participant']} has more than one {row['condition']!r} trial"
        )

    seen = list(dict.fromkeys(episodes["condition"]))
    listed = [str(c) for c in manifest.get("conditions", [])]
    conditions = tuple([c for c in listed if c in seen] + [c for c in seen if c not in listed])
    empty = tuple(c for c in listed if c not in seen)
    if len(conditions) < min_conditions:
        raise ResultsError(
            f"{path / source}: trials of {len(conditions)} condition ({', '.join(conditions)}); comparing methods needs at least {min_conditions}"
        )
    rank = {c: i for i, c in enumerate(conditions)}
    episodes = (
        episodes.assign(_rank=episodes["condition"].map(rank))
        .sort_values(["participant", "_rank"])
        .drop(columns="_rank")
        .reset_index(drop=True)
    )
    trials = manifest.get("trials", [])
    failed = tuple(t for t in trials if isinstance(t, dict) and t.get("error"))
    return Results(path, manifest, episodes, conditions, source, empty, failed)
