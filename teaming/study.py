"""The study: participants x conditions, counterbalanced orders, executors, a resumable results folder.

Paper, "Human-Robot Teaming Experiment", Procedure: a within-subjects study in
which every participant does one trial per condition, with the order of the
conditions counterbalanced. Simulated trials are independent (no learning or
fatigue is simulated), so the order is recorded in ``episodes.csv``, not acted
on. Each trial's randomness comes from ``teaming.seeds``, so results do not
depend on the executor or the number of workers.
"""

from __future__ import annotations

import importlib.util
import itertools
import json
import multiprocessing
import os
import re
import sys
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Literal, Protocol

import pandas as pd
from tqdm import tqdm

import teaming

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_MAX_FULL_PERMUTATION = 4
"""Up to this many conditions every permutation is used; beyond, a balanced Latin square."""


@dataclass(frozen=True)
class StudyConfig:
    """Who does what ([study] section): participants, seed, conditions, population."""

    name: str = "gift_wrap"
    """Name of the study, used in the default results folder (letters, digits, ``_.-``)."""
    participants: int = 26
    """Number of simulated participants (paper: N = 26 after exclusions)."""
    seed: int = 0
    """Study seed: every trial's SeedSequence is keyed by (seed, participant, condition)."""
    conditions: tuple[str, ...] = ("fixed", "plan", "policy")
    """Registered scheduler names, one trial per participant and condition."""
    population: str = "default"
    """Named participant population the [human] section starts from."""
    counterbalance: bool = True
    """Rotate condition orders over participants; if false every participant keeps the listed order."""
    scenario: Literal["gift_wrap", "teleop_grasping", "teleop_feeding"] = "gift_wrap"
    """What a trial is: the gift-wrap teaming task, or the shared-control grasping or feeding task."""

    def __post_init__(self) -> None:
        if not _NAME.match(self.name):
            raise ValueError(
                f"StudyConfig.name = {self.name!r}: expected letters, digits, '_', '.' or '-', "
                "starting with a letter or digit"
            )
        if not 1 <= self.participants < 2**32:
            raise ValueError(f"StudyConfig.participants = {self.participants!r}: expected an integer >= 1")
        if not 0 <= self.seed < 2**32:
            raise ValueError(f"StudyConfig.seed = {self.seed!r}: expected an integer in [0, 2**32)")
        if not self.conditions:
            raise ValueError("StudyConfig.conditions = []: expected at least one condition")
        for condition in self.conditions:
            if not _NAME.match(condition):
                raise ValueError(
                    f"StudyConfig.conditions = {list(self.conditions)!r}: expected scheduler names, "
                    f"got {condition!r}"
                )
        duplicates = sorted({c for c in self.conditions if self.conditions.count(c) > 1})
        if duplicates:
            raise ValueError(
                f"StudyConfig.conditions = {list(self.conditions)!r}: expected each condition once, "
                f"{duplicates[0]!r} repeats"
            )
        if not self.population:
            raise ValueError("StudyConfig.population = '': expected a population name")
        if self.scenario not in ("gift_wrap", "teleop_grasping", "teleop_feeding"):
            raise ValueError(f"StudyConfig.scenario = {self.scenario!r}: expected one of "
                             "'gift_wrap', 'teleop_grasping', 'teleop_feeding'")


# --- counterbalancing -------------------------------------------------------------------------


def balanced_latin_square(k: int) -> list[tuple[int, ...]]:
    """Rows of a Williams balanced Latin square over ``k`` conditions (indices 0..k-1).

    Every condition appears once per position, and every ordered pair of
    conditions is adjacent equally often: ``k`` rows for even ``k``, ``2k`` rows
    (the square and its mirror) for odd ``k`` > 1.
    """
    if k < 1:
        raise ValueError(f"k = {k}: expected at least one condition")
    first = [0]
    low, high = 1, k - 1
    while len(first) < k:
        first.append(low)
        low += 1
        if len(first) < k:
            first.append(high)
            high -= 1
    rows = [tuple((c + r) % k for c in first) for r in range(k)]
    if k % 2 == 1 and k > 1:
        rows += [row[::-1] for row in rows]
    return rows


def counterbalanced_orders(k: int) -> list[tuple[int, ...]]:
    """Orders of ``k`` conditions (indices) handed to participants in turn.

    Up to 4 conditions: all ``k!`` permutations, grouped so that every block of
    ``k`` consecutive orders is a Latin square (each condition once per
    position); the first block(s) are the Williams square, which also balances
    which condition follows which. A study whose size is not a multiple of
    ``k!`` thus stays as balanced over positions as it can be. Beyond 4
    conditions: the rows of the balanced Latin square alone.
    """
    rows = balanced_latin_square(k)
    if k > _MAX_FULL_PERMUTATION:
        return rows
    seen = set(rows)
    for permutation in itertools.permutations(range(k)):
        if permutation not in seen:
            # A permutation followed by every cyclic shift of the labels: a Latin square.
            block = [tuple((c + shift) % k for c in permutation) for shift in range(k)]
            rows += block
            seen.update(block)
    return rows


def condition_orders(conditions: Sequence[str], participants: int,
                     counterbalance: bool = True) -> list[tuple[str, ...]]:
    """The order of conditions of each participant: a list of ``participants`` tuples.

    With ``counterbalance``, participant ``i`` gets order ``i % n`` of the ``n``
    orders of ``counterbalanced_orders``; without, everyone keeps the listed order.
    """
    conditions = tuple(conditions)
    if not counterbalance:
        return [conditions] * participants
    orders = [tuple(conditions[i] for i in row) for row in counterbalanced_orders(len(conditions))]
    return [orders[i % len(orders)] for i in range(participants)]


@dataclass(frozen=True)
class Trial:
    """One participant doing one condition; ``order`` is its 0-based position in their sequence."""

    participant: int
    condition: str
    order: int

    @property
    def key(self) -> str:
        """``"<participant>-<condition>"``: the stem of the trial's files."""
        return f"{self.participant}-{self.condition}"


def plan_trials(study: StudyConfig) -> list[Trial]:
    """Every trial of the study, participant by participant, each in their counterbalanced order."""
    orders = condition_orders(study.conditions, study.participants, study.counterbalance)
    return [Trial(p, condition, position)
            for p, order in enumerate(orders) for position, condition in enumerate(order)]


# --- running one trial (in a worker) ------------------------------------------------------------


class TrialResultLike(Protocol):
    """What a trial function returns (``teaming.episode.TrialResult`` is one)."""

    metrics: Mapping[str, float | bool | int]
    log: pd.DataFrame
    sim_steps: int


TrialFn = Callable[[Any, int, str], TrialResultLike]
"""``trial_fn(config, participant, condition)``: a module-level function (it must pickle)."""


@dataclass(frozen=True)
class TrialOutcome:
    """What came back from one trial: its metrics and log, or the error it raised."""

    trial: Trial
    wall_time_s: float
    metrics: dict[str, float | bool | int] | None = None
    log: pd.DataFrame | None = None
    sim_steps: int = 0
    error: str | None = None
    traceback: str | None = None


def _plain(value: Any) -> Any:
    """A JSON-ready Python scalar for a metric value (numpy scalars included)."""
    return value.item() if hasattr(value, "item") else value


def execute_trial(trial_fn: TrialFn, config: Any, trial: Trial) -> TrialOutcome:
    """Run ``trial_fn(config, participant, condition)``, catching anything it raises."""
    start = time.perf_counter()
    try:
        result = trial_fn(config, trial.participant, trial.condition)
        metrics = {str(k): _plain(v) for k, v in dict(result.metrics).items()}
        log = result.log
        if not isinstance(log, pd.DataFrame):
            raise TypeError(f"trial log is a {type(log).__name__}, expected a pandas DataFrame")
        sim_steps = int(result.sim_steps)
    except Exception as exc:  # a failing trial is recorded, never fatal to the study
        return TrialOutcome(trial, time.perf_counter() - start,
                            error=f"{type(exc).__name__}: {exc}".splitlines()[0],
                            traceback=traceback.format_exc())
    return TrialOutcome(trial, time.perf_counter() - start, metrics, log, sim_steps)


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def _failed(trial: Trial, exc: BaseException) -> TrialOutcome:
    """The outcome of a trial that never ran to the end in its worker (a broken pool, a Ray error)."""
    text = _ANSI.sub("", f"{type(exc).__name__}: {exc}")
    return TrialOutcome(trial, 0.0, error=text.splitlines()[0],
                        traceback=_ANSI.sub("", "".join(traceback.format_exception(exc))))


class ExecutorUnavailable(RuntimeError):
    """The chosen executor cannot run here (e.g. Ray is not installed)."""


def import_pybullet_quietly() -> None:
    """Import pybullet without its build-time banner, which its C code writes straight to
    the process's standard streams on import (file descriptors 1 and 2 are muted meanwhile)."""
    if "pybullet" in sys.modules:
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = (os.dup(1), os.dup(2))
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        try:
            import pybullet  # noqa: F401
        except ImportError:
            pass  # the import that needs it will raise, with the streams back
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def _local_outcomes(trial_fn: TrialFn, config: Any, trials: Sequence[Trial],
                    jobs: int) -> Iterator[TrialOutcome]:
    if jobs == 1 or len(trials) == 1:
        for trial in trials:
            yield execute_trial(trial_fn, config, trial)
        return
    # PyBullet and fork do not mix: workers start fresh with "spawn".
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(trials)),
                               mp_context=multiprocessing.get_context("spawn"),
                               initializer=import_pybullet_quietly)
    try:
        pending = {pool.submit(execute_trial, trial_fn, config, t): t for t in trials}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                trial = pending.pop(future)
                try:
                    yield future.result()
                except Exception as exc:  # e.g. BrokenProcessPool, an unpicklable config
                    yield _failed(trial, exc)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _ray_outcomes(trial_fn: TrialFn, config: Any, trials: Sequence[Trial],
                  jobs: int) -> Iterator[TrialOutcome]:
    try:
        import ray
    except ImportError:
        raise ExecutorUnavailable('--executor ray needs Ray: pip install "teaming[ray]"') from None
    init: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
    if not os.environ.get("RAY_ADDRESS"):
        # A local instance: as many CPUs as jobs, and workers that import teaming
        # from where this process does (a checkout need not be installed).
        # On a cluster Ray knows its own size and its nodes have teaming installed.
        init["num_cpus"] = jobs
        package_root = str(Path(teaming.__file__).resolve().parent.parent)
        paths = [package_root, *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]
        init["runtime_env"] = {"env_vars": {"PYTHONPATH": os.pathsep.join(paths)}}
    ray.init(**init)
    try:
        remote = ray.remote(num_cpus=1)(execute_trial)
        config_ref = ray.put(config)
        pending = {remote.remote(trial_fn, config_ref, t): t for t in trials}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                trial = pending.pop(ref)
                try:
                    yield ray.get(ref)
                except Exception as exc:  # the task itself could not run
                    yield _failed(trial, exc)
    finally:
        ray.shutdown()


def _outcomes(trial_fn: TrialFn, config: Any, trials: Sequence[Trial], jobs: int,
              executor: str) -> Iterator[TrialOutcome]:
    if executor == "ray":
        return _ray_outcomes(trial_fn, config, trials, jobs)
    if executor == "local":
        return _local_outcomes(trial_fn, config, trials, jobs)
    raise ValueError(f"executor = {executor!r}: expected 'local' or 'ray'")


# --- the results folder ----------------------------------------------------------------------------


class ResultsFolderError(RuntimeError):
    """The results folder cannot be used as asked (not empty, or from another config)."""


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Write a file under a temporary name with ``write(tmp)``, then rename it into place."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _write_json(path: Path, data: Any) -> None:
    _write_atomic(path, lambda tmp: tmp.write_text(json.dumps(data, indent=2) + "\n"))


def _key_label(path: Sequence[str]) -> str:
    """``("study", "seed")`` -> ``"[study] seed"``; deeper keys join the table name with dots."""
    if len(path) == 1:
        return f"[{path[0]}]"
    return f"[{'.'.join(path[:-1])}] {path[-1]}"


def _first_difference(folder: Any, now: Any, path: tuple[str, ...] = ()) -> str | None:
    """Where the folder's config first differs from the current one, e.g.
    ``"[study] participants: 6 in the folder, 2 now"``; None if they are equal."""
    if isinstance(folder, dict) and isinstance(now, dict):
        for key in sorted(set(folder) | set(now), key=str):
            sub = (*path, str(key))
            if key not in folder or key not in now:
                old = json.dumps(folder[key]) if key in folder else "missing"
                new = json.dumps(now[key]) if key in now else "missing"
                return f"{_key_label(sub)}: {old} in the folder, {new} now"
            found = _first_difference(folder[key], now[key], sub)
            if found:
                return found
        return None
    if folder != now:
        where = _key_label(path) if path else "the config"
        return f"{where}: {json.dumps(folder)} in the folder, {json.dumps(now)} now"
    return None


@dataclass
class _Folder:
    """The layout of one results folder (see docs/interfaces.md, "Results folder")."""

    root: Path

    @property
    def manifest(self) -> Path:
        return self.root / "manifest.json"

    def trial_json(self, trial: Trial) -> Path:
        return self.root / "trials" / f"{trial.key}.json"

    def steps(self, trial: Trial, steps_format: str) -> Path:
        suffix = ".parquet" if steps_format == "parquet" else ".csv.gz"
        return self.root / "steps" / f"{trial.key}{suffix}"

    def make(self) -> None:
        for sub in ("trials", "steps"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
            for stale in (self.root / sub).glob(".*.tmp-*"):  # left by a killed run
                stale.unlink(missing_ok=True)


def _steps_format() -> str:
    return "parquet" if importlib.util.find_spec("pyarrow") is not None else "csv.gz"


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


def episode_columns(metric_names: Sequence[str]) -> list[str]:
    """Columns of ``episodes.csv``: participant, condition, order, seed, the metrics, wall_time_s, sim_steps."""
    return ["participant", "condition", "order", "seed", *metric_names, "wall_time_s", "sim_steps"]


def episodes_table(rows: Sequence[Mapping[str, Any]], metric_names: Sequence[str]) -> pd.DataFrame:
    """The ``episodes.csv`` table of ``rows``, sorted by participant then condition name."""
    table = pd.DataFrame(list(rows), columns=episode_columns(metric_names))
    return table.sort_values(["participant", "condition"], kind="stable").reset_index(drop=True)


def run_study(config: Any, trial_fn: TrialFn | None = None, *, out_dir: Path, jobs: int = 1,
              executor: Literal["local", "ray"] = "local", resume: bool = False,
              progress: bool = False, metric_names: Sequence[str] | None = None) -> StudyOutcome:
    """Run every trial of ``config.study`` not yet in ``out_dir`` and write the results folder.

    ``trial_fn(config, participant, condition)`` and ``metric_names`` default to the
    study scenario's (``teaming.scenarios``: for gift wrapping
    ``teaming.episode.run_trial`` and ``teaming.metrics.METRIC_NAMES``). The manifest records (and ``resume``
    compares) ``teaming.config.experiment_to_dict(config)``. ``progress`` shows
    a tqdm bar over the trials on stderr.
    Raises ResultsFolderError if ``out_dir`` is not empty (without ``resume``)
    or holds another config's study, ExecutorUnavailable if the executor cannot
    run. A trial that raises is recorded in ``errors``; the others still run.
    """
    if jobs < 1:
        raise ValueError(f"jobs = {jobs}: expected at least 1")
    from teaming import scenarios

    scenario = getattr(config.study, "scenario", "gift_wrap")
    trial_fn = trial_fn or scenarios.trial_function(scenario)
    names = tuple(metric_names) if metric_names is not None else scenarios.metric_names(scenario)
    from teaming.config import experiment_to_dict

    # The manifest compares the config as JSON will read it back (tuples -> lists).
    config_json = json.loads(json.dumps(experiment_to_dict(config)))
    study: StudyConfig = config.study
    folder = _Folder(Path(out_dir))
    trials = plan_trials(study)
    manifest = _open_folder(folder, config_json, names, resume)
    steps_format = manifest["steps_format"]
    rows = _completed_rows(folder, trials, steps_format)
    todo = [t for t in trials if t.key not in rows]
    run_record: dict[str, Any] = {"started_at": _now(), "executor": executor, "jobs": jobs,
                                  "trials_to_run": len(todo)}
    manifest["runs"].append(run_record)
    manifest["status"] = "running"
    _write_json(folder.manifest, manifest)

    errors: list[dict[str, Any]] = []
    last_table = 0.0
    bar = tqdm(total=len(trials), initial=len(rows), disable=not progress, unit="trial",
               desc=study.name, dynamic_ncols=True)
    try:
        for outcome in _outcomes(trial_fn, config, todo, jobs, executor) if todo else ():
            outcome = _check_metrics(outcome, names)
            if outcome.error is not None:
                errors.append(_error_entry(outcome))
            else:
                rows[outcome.trial.key] = _write_trial(folder, outcome, study.seed, names, steps_format)
                if time.monotonic() - last_table > 1.0:
                    _write_table(folder, rows, names, parquet=False)
                    last_table = time.monotonic()
            bar.update(1)
            bar.set_postfix(failed=len(errors), refresh=False)
    finally:
        bar.close()

    table = _write_table(folder, rows, names, parquet=steps_format == "parquet")
    run_record.update(finished_at=_now(), trials_run=len(todo), failed=len(errors))
    records = [{**{k: row[k] for k in _RECORD_KEYS}, "error": None} for row in rows.values()]
    records += [{**e, "seed": study.seed} for e in errors]
    manifest.update(finished_at=run_record["finished_at"],
                    status="complete" if len(rows) == len(trials) else "incomplete",
                    trials=sorted(records, key=lambda r: (r["participant"], r["condition"])))
    _write_json(folder.manifest, manifest)
    return StudyOutcome(folder.root, table, errors, len(todo))


_RECORD_KEYS = ("participant", "condition", "order", "seed", "wall_time_s", "sim_steps")


def _open_folder(folder: _Folder, config_json: Any, names: tuple[str, ...],
                 resume: bool) -> dict[str, Any]:
    """The folder's manifest: a new one, or (resume) the existing one if it matches the config."""
    root = folder.root
    occupied = root.exists() and any(root.iterdir())
    if occupied and not resume:
        raise ResultsFolderError(
            f"{root}: the results folder is not empty; pass --resume to finish its study "
            "or --out to write somewhere else"
        )
    if occupied:
        try:
            manifest = json.loads(folder.manifest.read_text())
        except (OSError, ValueError):
            raise ResultsFolderError(
                f"{root}: cannot --resume, no readable manifest.json (not a results folder?)"
            ) from None
        difference = _first_difference(manifest.get("config"), config_json)
        if difference is None and list(manifest.get("metric_names", [])) != list(names):
            difference = "metric names differ from this version's"
        if difference is not None:
            raise ResultsFolderError(
                f"{root}: cannot --resume, manifest.json disagrees with the config at "
                f"{difference}; use --out for a new folder"
            )
        folder.make()
        return manifest
    folder.make()
    return {
        "package": "teaming",
        "version": teaming.__version__,
        "name": config_json["study"]["name"],
        "seed": config_json["study"]["seed"],
        "conditions": list(config_json["study"]["conditions"]),
        "created_at": _now(),
        "finished_at": None,
        "status": "running",
        "steps_format": _steps_format(),
        "metric_names": list(names),
        "config": config_json,
        "runs": [],
        "trials": [],
    }


def _completed_rows(folder: _Folder, trials: Sequence[Trial],
                    steps_format: str) -> dict[str, dict[str, Any]]:
    """Rows of the trials already whole in the folder: both their JSON and their steps file."""
    rows = {}
    for trial in trials:
        path = folder.trial_json(trial)
        if path.is_file() and folder.steps(trial, steps_format).is_file():
            rows[trial.key] = json.loads(path.read_text())["row"]
    return rows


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


def _write_trial(folder: _Folder, outcome: TrialOutcome, seed: int, names: Sequence[str],
                 steps_format: str) -> dict[str, Any]:
    """Write a trial's steps log, then its JSON (the mark that it is whole); return its row."""
    trial = outcome.trial
    steps = folder.steps(trial, steps_format)
    if steps_format == "parquet":
        _write_atomic(steps, lambda tmp: outcome.log.to_parquet(tmp, index=False))
    else:
        _write_atomic(steps, lambda tmp: outcome.log.to_csv(tmp, index=False, compression="gzip"))
    row = {"participant": trial.participant, "condition": trial.condition, "order": trial.order,
           "seed": seed, **{n: outcome.metrics[n] for n in names},
           "wall_time_s": outcome.wall_time_s, "sim_steps": outcome.sim_steps}
    _write_json(folder.trial_json(trial), {"row": row, "metrics": outcome.metrics,
                                           "finished_at": _now()})
    return row


def _write_table(folder: _Folder, rows: Mapping[str, Mapping[str, Any]], names: Sequence[str],
                 parquet: bool) -> pd.DataFrame:
    table = episodes_table(list(rows.values()), names)
    _write_atomic(folder.root / "episodes.csv", lambda tmp: table.to_csv(tmp, index=False))
    if parquet:
        _write_atomic(folder.root / "episodes.parquet", lambda tmp: table.to_parquet(tmp, index=False))
    return table


def default_jobs() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1

