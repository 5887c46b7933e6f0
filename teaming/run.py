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
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from teaming.arguments import integer, positive_integer
from teaming.config import ConfigError, load_experiment
from teaming.study import (
    ExecutorUnavailable,
    ResultsFolderError,
    StudyOutcome,
    TrialFn,
    default_jobs,
    import_pybullet_quietly,
    run_study,
)

PROG = "python -m teaming.run"


def _condition_list(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"{text!r} names no condition")
    return names


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m teaming.run`` (``--help`` documents every option)."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Run a simulated human-robot teaming study (the gift-wrap study of "
                    "Javdani et al., IJRR 2018) and print its metrics beside the paper's.",
        epilog="Options given here override the config file. Exit status: 0 all trials ran, "
               "1 some trial failed (the rest are saved), 2 a mistake in the config or options.",
    )
    parser.add_argument("config", nargs="?", type=Path, default=None, metavar="CONFIG",
                        help="experiment TOML file (default: the bundled experiments/gift_wrap.toml, "
                             "the paper's study); keys are listed in docs/config.md")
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

    ``trial_fn`` replaces ``teaming.episode.run_trial`` (for tests and custom trials).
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
        return _error(f"{args.config}: no such experiment file")
    out = args.out or Path("results") / f"{config.study.name}-{config.study.seed}"
    try:
        outcome = run_study(config, trial_fn, out_dir=out, jobs=args.jobs, executor=args.executor,
                            resume=args.resume, progress=not args.quiet and sys.stderr.isatty())
    except (ResultsFolderError, ExecutorUnavailable) as exc:
        return _error(str(exc))
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; finish with --resume --out {out}", file=sys.stderr)
        return 130
    if not args.quiet:
        from teaming.scenarios import summary_metrics

        scenario = config.study.scenario
        print(summary_table(outcome.episodes, config.study.conditions, summary_metrics(scenario),
                            paper=scenario == "gift_wrap"))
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
