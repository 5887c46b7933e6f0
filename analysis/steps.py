"""A trial's saved per-tick log and the study settings needed to read it, from a results folder.

``RESULTS_DIR/steps/<participant>-<condition>`` (``.parquet`` or ``.csv.gz``) with the
columns of docs/interfaces.md; the thresholds (``[metrics]``) and the control rate
(``[episode] control_hz``) from the folder's ``manifest.json``. Every problem is one
:class:`analysis.load.ResultsError` line.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.load import ResultsError, config_section
from teaming.metrics import MetricsConfig
from teaming.study.results import STEPS_DIR, STEPS_SUFFIX_BY_FORMAT

STEPS_SUFFIXES: tuple[str, ...] = tuple(STEPS_SUFFIX_BY_FORMAT.values())
"""Suffixes of a trial's steps file, in the order they are looked for (Parquet first)."""

REQUIRED_COLUMNS: tuple[str, ...] = (
    "t_s", "distance_m", "hand_speed_mps", "human_activity", "human_goal_box",
    "human_tying_box", "robot_goal_box", "n_tied", "n_stamped", "human_done", "robot_done",
)
"""Per-tick log columns the timeline reads (docs/interfaces.md lists them all)."""


def metrics_config(manifest: dict[str, Any]) -> MetricsConfig:
    """The study's ``[metrics]`` thresholds from the manifest's resolved config (defaults if absent)."""
    table = config_section(manifest, "metrics")
    known = {f.name for f in dataclasses.fields(MetricsConfig)}
    try:
        return MetricsConfig(**{k: v for k, v in table.items() if k in known})
    except (TypeError, ValueError) as error:
        raise ResultsError(f"manifest.json: [metrics]: {error}") from None


def control_dt_s(manifest: dict[str, Any], log: pd.DataFrame) -> float:
    """The control period, s: ``1 / [episode] control_hz`` of the manifest, else the log's tick spacing."""
    control_hz = config_section(manifest, "episode").get("control_hz")
    if control_hz:
        return 1.0 / float(control_hz)
    t_s = log["t_s"].to_numpy(dtype=float)
    if t_s.size >= 2:
        return float(np.median(np.diff(t_s)))
    if t_s.size == 1 and t_s[0] > 0:
        return float(t_s[0])
    raise ResultsError("cannot tell the control period: no [episode] control_hz in manifest.json and fewer than 2 ticks")


def _trial_keys(steps_dir: Path) -> list[str]:
    keys = set()
    for path in steps_dir.iterdir() if steps_dir.is_dir() else ():
        for suffix in STEPS_SUFFIXES:
            if path.name.endswith(suffix) and not path.name.startswith("."):
                keys.add(path.name[: -len(suffix)])
    return sorted(keys)


def steps_path(results_dir: Path, participant: int, condition: str) -> Path:
    """The steps file of trial ``<participant>-<condition>``; ResultsError naming the trials there if absent."""
    results_dir = Path(results_dir)
    if not results_dir.is_dir():
        raise ResultsError(f"{results_dir}: no such results folder")
    steps_dir = results_dir / STEPS_DIR
    key = f"{participant}-{condition}"
    for suffix in STEPS_SUFFIXES:
        path = steps_dir / f"{key}{suffix}"
        if path.is_file():
            return path
    keys = _trial_keys(steps_dir)
    shown = ", ".join(keys[:12]) + (", ..." if len(keys) > 12 else "")
    found = f"trials there: {shown}" if keys else "it holds no steps files"
    raise ResultsError(f"{steps_dir}: no per-tick log of participant {participant}, condition {condition!r} "
                       f"({key}.parquet or {key}.csv.gz); {found}")


def read_steps(path: Path) -> pd.DataFrame:
    """A trial's per-tick log (docs/interfaces.md columns); ResultsError if unreadable or incomplete."""
    path = Path(path)
    if path.name.endswith(".parquet") and importlib.util.find_spec("pyarrow") is None:
        raise ResultsError(f'{path}: reading it needs pyarrow (pip install "teaming[parquet]")')
    try:
        log = pd.read_parquet(path) if path.name.endswith(".parquet") else pd.read_csv(path)
    except Exception as error:  # a damaged file: any reader error becomes one line
        raise ResultsError(f"{path}: cannot read the per-tick log ({type(error).__name__}: {error})") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in log.columns]
    if missing:
        raise ResultsError(f"{path}: missing column(s) {', '.join(missing)}")
    if log.empty:
        raise ResultsError(f"{path}: the per-tick log has no rows")
    for name in ("human_done", "robot_done"):
        column = log[name]
        if not pd.api.types.is_bool_dtype(column):
            log[name] = column.astype("string").str.strip().str.lower().isin({"true", "1"})
    log["human_activity"] = log["human_activity"].astype(str)
    return log
