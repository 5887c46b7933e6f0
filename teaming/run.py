"""The command line: ``python -m teaming.run [CONFIG] [options]`` runs a study and prints its metrics.

Exit status: 0 when every trial ran, 1 when some trial raised (the others
still ran and are saved) or the requested report could not be written, 2 for
a user's mistake (config, results folder, missing optional package), reported
in one line on stderr before any trial.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import signal
import sys
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from teaming.arguments import OneLineParser, integer, positive_integer
from teaming.assets import bundled_experiments
from teaming.config import ConfigError, load_experiment
from teaming.sim.quiet_import import import_pybullet_quietly
from teaming.study import ExecutorUnavailable, ResultsFolderError, StudyOutcome, TrialFn, default_jobs, run_study
from teaming.study.replicates import MAX_REPLICATES, run_replicates

PROG = "python -m teaming.run"


def _condition_list(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",")]
    if not any(names):
        raise argparse.ArgumentTypeError(f"{text!r} names no condition; expected names such as fixed,plan")
    if not all(names):
        raise argparse.ArgumentTypeError(f"{text!r} has an empty name; expected comma-separated names "
                                         "such as fixed,plan")
    return names


def _replicate_count(text: str) -> int:
    value = positive_integer(text)
    if value > MAX_REPLICATES:
        raise argparse.ArgumentTypeError(f"{value} is more than {MAX_REPLICATES}")
    return value


def config_path(text: str) -> Path:
    """A config file, or the name of a bundled experiment (``teleop_feeding``, ``gift_wrap_quick``...)."""
    path = Path(text)
    bundled = bundled_experiments()
    if not path.exists() and text in bundled:
        return bundled[text]
    return path


def _exit_now(status: int) -> typing.NoReturn:
    """End the process at once: an interrupt can leave the worker pool's helper thread waiting on
    workers that are gone, and the interpreter's exit would wait for it. Everything worth keeping
    is written by then (the results folder is written as trials finish and when they stop)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m teaming.run`` (``--help`` documents every option)."""
    parser = OneLineParser(
        prog=PROG,
        description="Run a simulated human-robot teaming study (the gift-wrap study of "
                    "Javdani et al., IJRR 2018) and print its metrics beside the paper's.",
        epilog="Options given here override the config file. Exit status: 0 all trials ran, "
               "1 some trial failed (the rest are saved), 2 a mistake in the config or options.",
    )
    parser.add_argument("config", nargs="?", type=config_path, default=None, metavar="CONFIG",
                        help="experiment TOML file, or the name of a bundled one ("
                             + ", ".join(bundled_experiments()) + "); default: gift_wrap, the paper's "
                             "study; keys are listed in docs/config.md")
    parser.add_argument("--participants", type=positive_integer, metavar="N",
                        help="number of simulated participants ([study] participants)")
    parser.add_argument("--conditions", type=_condition_list, metavar="A,B",
                        help="comma-separated scheduler names, e.g. fixed,plan,policy, or teleop "
                             "method names (direct,blend,policy,autonomy) ([study] conditions)")
    parser.add_argument("--seed", type=integer, metavar="S",
                        help="study seed, an integer in [0, 2**32) ([study] seed)")
    parser.add_argument("--jobs", type=positive_integer, default=default_jobs(), metavar="J",
                        help="trials run at once in worker processes or Ray tasks "
                             "(default: the number of cores, here %(default)s)")
    parser.add_argument("--executor", choices=("local", "ray"), default="local",
                        help="local worker processes (default) or Ray tasks (pip install "
                             "\"teaming[ray]\"; RAY_ADDRESS selects a cluster)")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="results folder (default: results/<study name>-<seed>)")
    parser.add_argument("--replicates", type=_replicate_count, metavar="K",
                        help="run K independent studies of the design, each with its own seed derived "
                             "from --seed, into <out>/replicate-NNN-seed-S/ (default out: "
                             "results/<study name>-<seed>-x<K>); resumable as a whole, and --resume "
                             "--out PARENT with a larger K adds studies to PARENT")
    parser.add_argument("--resume", action="store_true",
                        help="finish the study in an existing results folder: run only the "
                             "missing trials (the folder's config must match)")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar and no summary table; print only the results folder")
    parser.add_argument("--report", action="store_true",
                        help="afterwards, write the statistics report with analysis.report "
                             "(pip install \"teaming[analysis]\")")
    return parser


def overrides_from_args(args: argparse.Namespace) -> dict[str, dict[str, Any]]:
    """The config keys the command line sets: ``{"study": {...}}``."""
    study: dict[str, Any] = {}
    if args.participants is not None:
        study["participants"] = args.participants
    if args.conditions is not None:
        study["conditions"] = args.conditions
    if args.seed is not None:
        study["seed"] = args.seed
    return {"study": study} if study else {}


# --- the summary table ------------------------------------------------------------------------------


def _mean_sd(mean: float, sd: float) -> str:
    if math.isnan(mean):
        return "-"
    return f"{mean:.3g} ({sd:.3g})" if not math.isnan(sd) else f"{mean:.3g}"


def paper_cell(metric: str, condition: str) -> str:
    """The paper's number for ``metric`` under ``condition`` ("mean (SD)" or "k/n"), "-" if none."""
    from teaming import paper

    if metric == "collided":
        count = paper.COLLIDED_TRIALS.get(condition)
        return "-" if count is None else f"{count}/{paper.TRIALS_PER_CONDITION}"
    reported = paper.TEAMING_METRICS.get(metric)
    if reported is None or condition not in reported.mean_sd:
        return "-"
    mean, sd = reported.mean_sd[condition]
    return _mean_sd(mean, sd)


def study_cell(values: pd.Series) -> str:
    """One condition's values of a metric as "mean (SD)" (sample SD), or "k/n" for a true/false metric."""
    values = values.dropna()
    if values.empty:
        return "-"
    if pd.api.types.is_bool_dtype(values) or all(isinstance(v, (bool, np.bool_)) for v in values):
        return f"{int(values.astype(bool).sum())}/{len(values)}"
    numbers = values.astype(float)
    sd = float(numbers.std(ddof=1)) if len(numbers) > 1 else math.nan
    return _mean_sd(float(numbers.mean()), sd)


def summary_table(episodes: pd.DataFrame, conditions: Sequence[str],
                  metrics: Sequence[str], paper: bool = True) -> str:
    """Per metric this study's mean (SD) per condition, and with ``paper`` the paper's
    teaming numbers on a line beneath it."""
    header = ["metric", *conditions]
    lines = [header]
    for metric in metrics:
        ours = [study_cell(episodes.loc[episodes["condition"] == c, metric]) for c in conditions]
        lines.append([metric, *ours])
        if paper:
            lines.append(["  paper", *(paper_cell(metric, c) for c in conditions)])
    widths = [max(len(row[i]) for row in lines) for i in range(len(header))]
    return "\n".join("  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip()
                     for row in lines)


def _print_errors(outcome: StudyOutcome) -> None:
    for error in outcome.errors:
        print(f"trial {error['participant']}-{error['condition']} failed: {error['error']}",
              file=sys.stderr)
    total = len(outcome.episodes) + len(outcome.errors)
    print(f"{len(outcome.errors)} of {total} trials failed; tracebacks are in "
          f"{outcome.results_dir / 'manifest.json'}", file=sys.stderr)


def _error(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return 2


def _load_report() -> Any:
    """``analysis.report.report``, or None if the analysis extra is missing."""
    try:
        return importlib.import_module("analysis.report").report
    except ImportError:
        return None


def main(argv: Sequence[str] | None = None, trial_fn: TrialFn | None = None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the exit status.

    ``trial_fn`` replaces the scenario's trial function (for tests and custom trials).
    SIGTERM (what ``timeout``, ``kill`` and cluster schedulers send) is handled like
    Ctrl-C: the workers end, finished trials are kept, the manifest says ``interrupted``.
    """
    args = build_parser().parse_args(argv)
    report = None
    if args.report:
        report = _load_report()
        if report is None:
            return _error('--report needs the analysis extra: pip install "teaming[analysis]"')
    if args.executor == "ray":
        try:
            importlib.import_module("ray")
        except ImportError:
            return _error('--executor ray needs Ray: pip install "teaming[ray]"')
    import_pybullet_quietly()  # so that a mistake in the config is the only line on stderr
    try:
        config = load_experiment(args.config, overrides_from_args(args))
    except ConfigError as exc:
        return _error(str(exc))
    except FileNotFoundError:
        return _error(f"{args.config}: no such experiment file; expected a TOML file or one of "
                      + ", ".join(bundled_experiments()))
    name = f"{config.study.name}-{config.study.seed}" + (f"-x{args.replicates}" if args.replicates else "")
    out = args.out or Path("results") / name
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        progress = not args.quiet and sys.stderr.isatty()
        if args.replicates:
            outcomes = run_replicates(config, args.replicates, parent=out, trial_fn=trial_fn, jobs=args.jobs,
                                      executor=args.executor, resume=args.resume, progress=progress)
        else:
            outcomes = [run_study(config, trial_fn, out_dir=out, jobs=args.jobs, executor=args.executor,
                                  resume=args.resume, progress=progress)]
    except (ResultsFolderError, ExecutorUnavailable) as exc:
        return _error(str(exc))
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; the finished trials are saved; finish with --resume --out {out}",
              file=sys.stderr)
        _exit_now(130)
    finally:
        signal.signal(signal.SIGTERM, previous)
    if args.replicates:
        return _replicates_summary(out, outcomes)
    return _study_summary(args, config, outcomes[0], report)


def _replicates_summary(parent: Path, outcomes: Sequence[StudyOutcome]) -> int:
    failed = [o for o in outcomes if not o.ok]
    print(f"results: {parent} ({len(outcomes)} studies, {sum(len(o.episodes) for o in outcomes)} trials)")
    for outcome in failed:
        _print_errors(outcome)
    return 1 if failed else 0


def _study_summary(args: argparse.Namespace, config: Any, outcome: StudyOutcome, report: Any) -> int:
    if not args.quiet:
        from teaming.scenarios import scenario

        record = scenario(config.study.scenario)
        print(summary_table(outcome.episodes, config.study.conditions, record.summary_metrics(),
                            paper=record.paper_verdicts))
    print(f"results: {outcome.results_dir}")
    status = 0
    if report is not None:
        try:
            print(f"report: {report(outcome.results_dir)}")
        except ValueError as exc:  # analysis.load.ResultsError: e.g. fewer than two conditions
            print(f"{PROG}: the report was not written: {exc}", file=sys.stderr)
            status = 1
    if not outcome.ok:
        _print_errors(outcome)
        status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
