"""Where trials run: in this process, in worker processes, or as Ray tasks; each trial's outcome or error."""

from __future__ import annotations

import ctypes
import ctypes.util
import multiprocessing
import os
import re
import signal
import sys
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import pandas as pd

import teaming
from teaming.plugins import load_plugins
from teaming.sim.quiet_import import import_pybullet_quietly
from teaming.study.design import PlannedTrial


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

    trial: PlannedTrial
    wall_time_s: float
    metrics: dict[str, float | bool | int] | None = None
    log: pd.DataFrame | None = None
    sim_steps: int = 0
    error: str | None = None
    traceback: str | None = None


def _plain(value: Any) -> Any:
    """A JSON-ready Python scalar for a metric value (numpy scalars included)."""
    return value.item() if hasattr(value, "item") else value


def execute_trial(trial_fn: TrialFn, config: Any, trial: PlannedTrial) -> TrialOutcome:
    """Run ``trial_fn(config, participant, condition)``, catching anything it raises."""
    start = time.perf_counter()
    try:
        load_plugins(getattr(getattr(config, "study", None), "plugins", ()))  # a fresh worker has not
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


def execute_in_worker(config: Any, trial_fn: TrialFn, trial: PlannedTrial) -> TrialOutcome:
    """``execute_trial`` with the config first: a worker unpickles its arguments in order, and the
    config's unpickling imports the study's plugins, where a plugin's trial function lives."""
    return execute_trial(trial_fn, config, trial)


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def _failed(trial: PlannedTrial, exc: BaseException) -> TrialOutcome:
    """The outcome of a trial that never ran to the end in its worker (a broken pool, a Ray error)."""
    text = _ANSI.sub("", f"{type(exc).__name__}: {exc}")
    return TrialOutcome(trial, 0.0, error=text.splitlines()[0],
                        traceback=_ANSI.sub("", "".join(traceback.format_exception(exc))))


class ExecutorUnavailable(RuntimeError):
    """The chosen executor cannot run here (e.g. Ray is not installed)."""


def worker_init() -> None:
    """Set up a worker process: it ignores Ctrl-C (the main process ends it), dies with its
    parent on Linux (never orphaned), and imports pybullet without its banner."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
        except (OSError, AttributeError):  # no prctl: the parent still terminates its workers
            pass
    import_pybullet_quietly()


_PR_SET_PDEATHSIG = 1
"""Linux prctl option: the signal a process gets when its parent dies."""


def _end_workers(pool: ProcessPoolExecutor) -> None:
    """Terminate the pool's worker processes now (an interrupted study does not wait for them)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)
    pool.shutdown(wait=False, cancel_futures=True)


Work = Sequence[tuple[Any, PlannedTrial]]
"""The trials to run, each with the config of its study: ``[(config, trial), ...]``."""


def _local_outcomes(trial_fn: TrialFn, work: Work, jobs: int) -> Iterator[tuple[int, TrialOutcome]]:
    if jobs == 1 or len(work) == 1:
        for index, (config, trial) in enumerate(work):
            yield index, execute_trial(trial_fn, config, trial)
        return
    # PyBullet and fork do not mix: workers start fresh with "spawn".
    pool = ProcessPoolExecutor(max_workers=min(jobs, len(work)),
                               mp_context=multiprocessing.get_context("spawn"),
                               initializer=worker_init)
    finished = False
    try:
        pending = {pool.submit(execute_in_worker, config, trial_fn, trial): (index, trial)
                   for index, (config, trial) in enumerate(work)}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                index, trial = pending.pop(future)
                try:
                    yield index, future.result()
                except Exception as exc:  # e.g. BrokenProcessPool, an unpicklable config
                    yield index, _failed(trial, exc)
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:  # interrupted, or the caller stopped early: no worker outlives the study
            _end_workers(pool)


def _ray_outcomes(trial_fn: TrialFn, work: Work, jobs: int) -> Iterator[tuple[int, TrialOutcome]]:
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
        remote = ray.remote(num_cpus=1)(execute_in_worker)
        config_refs: dict[int, Any] = {}
        pending = {}
        for index, (config, trial) in enumerate(work):
            if id(config) not in config_refs:
                config_refs[id(config)] = ray.put(config)
            pending[remote.remote(config_refs[id(config)], trial_fn, trial)] = (index, trial)
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                index, trial = pending.pop(ref)
                try:
                    yield index, ray.get(ref)
                except Exception as exc:  # the task itself could not run
                    yield index, _failed(trial, exc)
    finally:
        ray.shutdown()


def trial_outcomes(trial_fn: TrialFn, work: Work, jobs: int,
                   executor: str) -> Iterator[tuple[int, TrialOutcome]]:
    """``(index into work, outcome)`` of every trial, in the order they finish, from the chosen executor.

    Close the iterator (or let an exception pass through the loop over it) to
    stop: the workers are ended then, none left running.
    """
    if executor == "ray":
        return _ray_outcomes(trial_fn, work, jobs)
    if executor == "local":
        return _local_outcomes(trial_fn, work, jobs)
    raise ValueError(f"executor = {executor!r}: expected 'local' or 'ray'")


def default_jobs() -> int:
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1

