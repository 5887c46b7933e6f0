"""``run_study`` and ``run_studies``: every planned trial not yet in its results folder, run and
written as it finishes.

Several studies (the replicates of one design) share one executor, so the
workers stay busy across study boundaries. An interruption (Ctrl-C, or SIGTERM
turned into one by the command line) ends the workers, writes what finished and
marks each unfinished manifest ``interrupted``, so that ``--resume`` finishes the
work with the same results as an uninterrupted run.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import pandas as pd
from tqdm import tqdm

from teaming.study.design import PlannedTrial, plan_trials
from teaming.study.executors import TrialFn, TrialOutcome, trial_outcomes
from teaming.study.results import (
    STATUS_COMPLETE,
    STATUS_INCOMPLETE,
    STATUS_INTERRUPTED,
    STATUS_RUNNING,
    ResultsFolder,
    check_writable,
    completed_rows,
    now_utc,
    open_folder,
    write_json,
    write_table,
    write_trial,
)
from teaming.study.summary import is_summary, summary_table

RECORD_KEYS = ("participant", "condition", "order", "seed", "wall_time_s", "sim_steps")
"""What the manifest records of every finished trial (beside its error, None)."""


@dataclass(frozen=True)
class StudyOutcome:
    """The end of ``run_study``: where the results are, the table of trials, and the errors."""

    results_dir: Path
    episodes: pd.DataFrame
    """One row per completed trial (the content of ``episodes.csv``)."""
    errors: list[dict[str, Any]]
    """One entry per trial that failed in this call: participant, condition, order,
    wall_time_s, sim_steps, error (one line), traceback."""
    trials_run: int
    """Trials run by this call (the others were already in the folder)."""

    @property
    def ok(self) -> bool:
        """True when no trial failed."""
        return not self.errors


def _stderr_line(text: str) -> None:
    print(text, file=sys.stderr)


@dataclass
class _StudyRun:
    """One study's folder, manifest and finished rows while its trials run."""

    config: Any
    folder: ResultsFolder
    names: tuple[str, ...]
    trials: list[PlannedTrial]
    manifest: dict[str, Any]
    rows: dict[str, dict[str, Any]]
    todo: list[PlannedTrial]
    run_record: dict[str, Any]
    errors: list[dict[str, Any]] = field(default_factory=list)
    last_table: float = 0.0
    kept_table: pd.DataFrame | None = None
    """The episode table of a study kept as its summary (``teaming.study.summary``): final, never rewritten."""

    def __post_init__(self) -> None:
        self.already = len(self.rows)  # trials finished before this call

    @property
    def steps_format(self) -> str:
        return self.manifest["steps_format"]

    def take(self, outcome: TrialOutcome) -> None:
        """Record one trial's outcome: its files and row, or its error."""
        outcome = _check_metrics(outcome, self.names)
        if outcome.error is not None:
            self.errors.append(_error_entry(outcome))
            return
        row = _row(outcome, self.config.study.seed, self.names)
        write_trial(self.folder, outcome.trial, outcome.metrics, outcome.log, row, self.steps_format)
        self.rows[outcome.trial.key] = row
        if time.monotonic() - self.last_table > 1.0:
            write_table(self.folder, self.rows, self.names, parquet=False)
            self.last_table = time.monotonic()

    def finish(self, interrupted: bool) -> StudyOutcome:
        """Write ``episodes.csv`` and the manifest: ``complete``, ``incomplete`` (failed trials) or ``interrupted``.

        A study kept as its summary is left as it is.
        """
        if self.kept_table is not None:
            return StudyOutcome(self.folder.root, self.kept_table, [], 0)
        table = write_table(self.folder, self.rows, self.names, parquet=self.steps_format == "parquet")
        whole = len(self.rows) == len(self.trials)
        status = STATUS_COMPLETE if whole else STATUS_INTERRUPTED if interrupted else STATUS_INCOMPLETE
        ran = len(self.rows) - self.already + len(self.errors)
        self.run_record.update(finished_at=now_utc(), trials_run=ran, failed=len(self.errors), status=status)
        seed = self.config.study.seed
        records = [{**{k: row[k] for k in RECORD_KEYS}, "error": None,
                    **({"end_reason": row["end_reason"]} if "end_reason" in row else {})}
                   for row in self.rows.values()]
        records += [{**e, "seed": seed} for e in self.errors]
        self.manifest.update(finished_at=self.run_record["finished_at"], status=status,
                             trials=sorted(records, key=lambda r: (r["participant"], r["condition"])))
        write_json(self.folder.manifest, self.manifest)
        return StudyOutcome(self.folder.root, table, self.errors, ran)


def _open_run(config: Any, out_dir: Path, names: tuple[str, ...], resume: bool, executor: str, jobs: int,
              warn: Callable[[str], None]) -> _StudyRun:
    from teaming.config import experiment_to_dict

    # The manifest compares the config as JSON will read it back (tuples -> lists).
    config_json = json.loads(json.dumps(experiment_to_dict(config)))
    folder = ResultsFolder(Path(out_dir))
    check_writable(folder.root)
    trials = plan_trials(config.study)
    if resume and is_summary(folder.root):
        # finished and kept as its summary (no per-tick logs): checked against the config, never re-run
        manifest = open_folder(folder, config_json, names, resume, make=False)
        table = summary_table(folder.root, trials)  # holds every planned trial, or raises
        return _StudyRun(config, folder, names, trials, manifest, {t.key: {} for t in trials}, [], {}, kept_table=table)
    manifest = open_folder(folder, config_json, names, resume)
    rows = completed_rows(folder, trials, manifest["steps_format"], warn)
    todo = [t for t in trials if t.key not in rows]
    run_record: dict[str, Any] = {"started_at": now_utc(), "executor": executor, "jobs": jobs,
                                  "trials_to_run": len(todo)}
    manifest["runs"].append(run_record)
    manifest["status"] = STATUS_RUNNING
    write_json(folder.manifest, manifest)
    return _StudyRun(config, folder, names, trials, manifest, rows, todo, run_record)


def run_studies(studies: Sequence[tuple[Any, Path]], trial_fn: TrialFn | None = None, *, jobs: int = 1,
                executor: Literal["local", "ray"] = "local", resume: bool = False, progress: bool = False,
                metric_names: Sequence[str] | None = None, desc: str | None = None,
                warn: Callable[[str], None] = _stderr_line) -> list[StudyOutcome]:
    """Run the studies ``[(config, out_dir), ...]`` through one executor; one outcome per study.

    Every folder is opened (and checked) before any trial runs. The studies
    must share a scenario (one trial function). See ``run_study`` for the rest.
    """
    if jobs < 1:
        raise ValueError(f"jobs = {jobs}: expected at least 1")
    if not studies:
        return []
    from teaming import scenarios

    record = scenarios.scenario(studies[0][0].study.scenario)
    trial_fn = trial_fn or record.trial_function()
    names = tuple(metric_names) if metric_names is not None else record.metric_names()
    runs = [_open_run(config, out_dir, names, resume, executor, jobs, warn) for config, out_dir in studies]
    work = [(run.config, trial) for run in runs for trial in run.todo]
    owner = [run for run in runs for _ in run.todo]
    bar = tqdm(total=sum(len(run.trials) for run in runs), initial=sum(len(run.rows) for run in runs),
               disable=not progress, unit="trial", desc=desc or runs[0].config.study.name, dynamic_ncols=True)
    outcomes = trial_outcomes(trial_fn, work, jobs, executor) if work else iter(())
    interrupted = True
    # a study with nothing left to run (finished before a --resume) is final at once
    finished: dict[int, StudyOutcome] = {id(run): run.finish(False) for run in runs if not run.todo}
    try:
        for index, outcome in outcomes:
            run = owner[index]
            run.take(outcome)
            if len(run.rows) - run.already + len(run.errors) == len(run.todo):
                # its last trial: the study's table and manifest are final now, not when every study is
                finished[id(run)] = run.finish(False)
            bar.update(1)
            bar.set_postfix(failed=sum(len(run.errors) for run in runs), refresh=False)
        interrupted = False
    finally:
        close = getattr(outcomes, "close", None)
        if close is not None:
            close()  # ends the workers at once if the loop was interrupted
        bar.close()
        for run in runs:
            if id(run) not in finished:
                finished[id(run)] = run.finish(interrupted)
    return [finished[id(run)] for run in runs]


def run_study(config: Any, trial_fn: TrialFn | None = None, *, out_dir: Path, jobs: int = 1,
              executor: Literal["local", "ray"] = "local", resume: bool = False,
              progress: bool = False, metric_names: Sequence[str] | None = None,
              warn: Callable[[str], None] = _stderr_line) -> StudyOutcome:
    """Run every trial of ``config.study`` not yet in ``out_dir`` and write the results folder.

    ``trial_fn(config, participant, condition)`` and ``metric_names`` default to the
    study scenario's (``teaming.scenarios``). The manifest records (and ``resume``
    compares) ``teaming.config.experiment_to_dict(config)``. ``progress`` shows a
    tqdm bar over the trials on stderr; ``warn`` gets one line per finished-looking
    trial file that is truncated or corrupt (that trial runs again).
    Raises ResultsFolderError if ``out_dir`` cannot be written, is not empty
    (without ``resume``) or holds another config's study, ExecutorUnavailable if
    the executor cannot run. A trial that raises is recorded in ``errors``; the
    others still run. KeyboardInterrupt (and SystemExit) propagate after the
    manifest is marked ``interrupted`` and the finished trials are written.
    """
    (outcome,) = run_studies([(config, Path(out_dir))], trial_fn, jobs=jobs, executor=executor, resume=resume,
                             progress=progress, metric_names=metric_names, warn=warn)
    return outcome


def _row(outcome: TrialOutcome, seed: int, names: Sequence[str]) -> dict[str, Any]:
    """The trial's row of ``episodes.csv``."""
    trial: PlannedTrial = outcome.trial
    return {"participant": trial.participant, "condition": trial.condition, "order": trial.order,
            "seed": seed, **{n: outcome.metrics[n] for n in names},
            "wall_time_s": outcome.wall_time_s, "sim_steps": outcome.sim_steps}


def _check_metrics(outcome: TrialOutcome, names: Sequence[str]) -> TrialOutcome:
    if outcome.error is not None:
        return outcome
    missing = [n for n in names if n not in outcome.metrics]
    if missing:
        return TrialOutcome(outcome.trial, outcome.wall_time_s,
                            error=f"the trial's metrics lack {', '.join(missing)}")
    return outcome


def _error_entry(outcome: TrialOutcome) -> dict[str, Any]:
    t = outcome.trial
    return {"participant": t.participant, "condition": t.condition, "order": t.order,
            "wall_time_s": outcome.wall_time_s, "sim_steps": outcome.sim_steps,
            "error": outcome.error, "traceback": outcome.traceback}
