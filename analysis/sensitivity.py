"""Which factors move the paper's outcomes: ``python -m analysis.sensitivity [CONFIG] [options]``.

A global sensitivity analysis of the study CONFIG over a declared table of factors, picked by its
``[study] scenario`` (:mod:`analysis.sensitivity_screens`): gift wrap's
``teaming.study.sensitivity.DEFAULT_FACTORS``, or a teleop task's operator table
(``teaming.study.sensitivity.operator_table``); ``--list-factors`` prints it.
Morris elementary effects screen every factor, then Sobol indices (first and total
order) are estimated for the ``--top K`` most influential. SALib draws the designs
and computes the indices. Every sample point is a study of CONFIG with the factors
set, run through ``teaming.study.runner`` (worker processes or Ray) into
``OUT/morris/point-NNNN/`` and ``OUT/sobol/point-NNNN/``, each a normal results folder;
a rerun with the same options resumes (complete points are skipped). Writes
``OUT/design.json``, ``OUT/<stage>/outcomes.csv`` (the factors and outcomes of every
point), ``OUT/sensitivity.csv`` (one row per factor and outcome), ``OUT/sensitivity.md`` (the same, per outcome, as text) and
``OUT/figures/tornado-<outcome>.png``. The outcomes are defined in
:mod:`analysis.sensitivity_effects` (gift wrap) and :mod:`analysis.sensitivity_teleop`; the method
is in docs/sensitivity.md.

Exit status: 0 done, 1 some trial failed (its point counts as missing), 2 a mistake
in the options or the config (one line, before any study runs), 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis import sensitivity_report
from analysis.cli import missing_extra
from analysis.sensitivity_indices import morris_table, sensitivity_table, sobol_table, top_factors, tornado
from analysis.sensitivity_screens import Screen, check_names, screen_for
from teaming.arguments import OneLineParser, integer, positive_integer
from teaming.config import ConfigError, experiment_to_dict, load_experiment
from teaming.study import ExecutorUnavailable, ResultsFolderError, TrialFn, default_jobs
from teaming.study.results import now_utc
from teaming.study.sensitivity import (
    MORRIS_LEVELS, Factor, FactorError, analysis_seeds, check_factors, factor_record,
    morris_samples, open_design, problem, run_points, select_factors, sobol_samples, stage_record, what_moves,
)

PROG = "python -m analysis.sensitivity"
MAX_TRAJECTORIES = 1000
"""Most Morris trajectories (a sanity bound: each is k + 1 studies)."""
MAX_SOBOL_BASE = 2**14
"""Largest Saltelli base sample (each is k + 2 studies)."""


def _trajectories(text: str) -> int:
    value = integer(text)
    if not 2 <= value <= MAX_TRAJECTORIES:
        raise argparse.ArgumentTypeError(f"{value}: expected at least 2 trajectories (sigma needs two) and at "
                                         f"most {MAX_TRAJECTORIES}")
    return value


def _power_of_two(text: str) -> int:
    value = integer(text)
    if not (2 <= value <= MAX_SOBOL_BASE and value & (value - 1) == 0):
        raise argparse.ArgumentTypeError(f"{value}: expected a power of 2 in [2, {MAX_SOBOL_BASE}] (Saltelli's "
                                         "scheme on a Sobol' sequence)")
    return value


def _names(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",")]
    if not all(names):
        raise argparse.ArgumentTypeError(f"{text!r} has an empty name; expected comma-separated factor names")
    return names


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (``--help`` documents every option)."""
    from teaming.run import config_path

    parser = OneLineParser(prog=PROG, description="Global sensitivity analysis of a teaming study: Morris "
                           "screening of the declared factors, then Sobol indices of the most influential.",
                           epilog="Exit status: 0 done, 1 some trial failed, 2 a mistake in the options or config.")
    parser.add_argument("config", nargs="?", type=config_path, default=None, metavar="CONFIG",
                        help="experiment TOML file or bundled name (default: gift_wrap, the paper's study)")
    parser.add_argument("--list-factors", action="store_true",
                        help="print each factor (name, range with unit, what it moves, source) and exit")
    parser.add_argument("--factors", type=_names, metavar="NAME,...", help="screen only these factors")
    parser.add_argument("--trajectories", type=_trajectories, default=10, metavar="R",
                        help="Morris trajectories, R >= 2 (default 10; R x (k + 1) studies)")
    parser.add_argument("--participants", type=positive_integer, metavar="N",
                        help="participants per study ([study] participants)")
    parser.add_argument("--seed", type=integer, metavar="S",
                        help="the analysis seed (default: [study] seed); one SeedSequence gives the designs and "
                             "the one study seed shared by every point (common random numbers)")
    parser.add_argument("--jobs", type=positive_integer, default=default_jobs(), metavar="J",
                        help="trials run at once (default: the number of cores, here %(default)s)")
    parser.add_argument("--executor", choices=("local", "ray"), default="local",
                        help="local worker processes (default) or Ray tasks (pip install \"teaming[ray]\")")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="output folder (default: results/sensitivity-<study name>-<seed>)")
    parser.add_argument("--sobol-samples", type=_power_of_two, default=16, metavar="N",
                        help="Saltelli base sample N, a power of 2 (default 16; N x (K + 2) studies)")
    parser.add_argument("--no-sobol", action="store_true", help="stop after the Morris screening")
    parser.add_argument("--top", type=positive_integer, default=4, metavar="K",
                        help="factors carried to the Sobol stage, by Morris mu* (default 4)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def _error(message: str) -> int:
    print(f"{PROG}: error: {' '.join(str(message).split())}", file=sys.stderr)
    return 2


def _prepare(args: argparse.Namespace) -> tuple[Any, Screen, tuple[Factor, ...]]:
    """The config, its scenario's screen and the factors; ValueError (one line) for any mistake in them."""
    try:
        config = load_experiment(args.config, {"study": {"participants": args.participants}}
                                 if args.participants is not None else None)
    except FileNotFoundError:
        raise ValueError(f"{args.config}: no such experiment file; expected a TOML file or a bundled name") from None
    screen = screen_for(config.study.scenario)
    missing = [c for c in screen.conditions if c not in config.study.conditions]
    if missing:
        raise ValueError(f"[study] conditions = {list(config.study.conditions)!r}: expected the paper's "
                         f"{', '.join(screen.conditions)} (missing {', '.join(missing)})")
    if args.seed is not None and not 0 <= args.seed < 2**32:
        raise ValueError(f"--seed {args.seed}: expected an integer in [0, 2**32)")
    check_names(screen, args.factors)
    factors = select_factors(screen.factors, args.factors)
    if not args.list_factors and not args.no_sobol and args.top > len(factors):
        raise ValueError(f"--top {args.top}: expected at most the {len(factors)} factors screened")
    return config, screen, factors


def _outcomes(screen: Screen, factors: Sequence[Factor], samples: np.ndarray, folders: Sequence[Path],
              out: Path) -> pd.DataFrame:
    """Every point's outcomes; ``out`` (a stage's outcomes.csv) gets them beside the factor values."""
    table = pd.DataFrame([screen.point_outcomes(folder) for folder in folders], columns=list(screen.outcome_names))
    frame = pd.DataFrame(samples, columns=[f.name for f in factors])
    pd.concat([pd.DataFrame({"point": [f.name for f in folders]}), frame, table], axis=1).to_csv(out, index=False)
    return table


def _stage(args: argparse.Namespace, config: Any, screen: Screen, factors: Sequence[Factor], samples: np.ndarray,
           name: str, study_seed: int, trial_fn: TrialFn | None) -> tuple[pd.DataFrame, int]:
    sweep = run_points(config, factors, samples, args.out / name, study_seed=study_seed, trial_fn=trial_fn,
                       jobs=args.jobs, executor=args.executor, progress=not args.quiet, desc=name)
    return _outcomes(screen, factors, samples, sweep.folders, args.out / name / "outcomes.csv"), len(sweep.failed)


def analyse(args: argparse.Namespace, config: Any, factors: tuple[Factor, ...],
            trial_fn: TrialFn | None = None, screen: Screen | None = None) -> int:
    """Run both stages into ``args.out`` and write the tables and figures; the exit status. ``screen``
    defaults to the config's scenario's."""
    screen = screen or screen_for(config.study.scenario)
    seeds = analysis_seeds(args.seed if args.seed is not None else config.study.seed)
    records = [factor_record(f, config) for f in factors]
    samples = morris_samples(factors, args.trajectories, seeds.morris)
    design = {"package": "teaming", "created_at": now_utc(), "seed": seeds.seed, "study_seed": seeds.study,
              "common_random_numbers": True, "config": json.loads(json.dumps(experiment_to_dict(config))),
              "morris": stage_record(factors, samples, records, trajectories=args.trajectories,
                                     num_levels=MORRIS_LEVELS, sampler_seed=seeds.morris)}
    open_design(args.out, design)
    outcomes, failed = _stage(args, config, screen, factors, samples, "morris", seeds.study, trial_fn)
    morris = morris_table(problem(factors), samples, outcomes, seeds.morris)
    sobol = None
    if not args.no_sobol:
        chosen = top_factors(morris, list(screen.effects), args.top)
        top = tuple(f for name in chosen for f in factors if f.name == name)
        sobol_x = sobol_samples(top, args.sobol_samples, seeds.sobol)
        open_design(args.out, {"sobol": stage_record(top, sobol_x, [factor_record(f, config) for f in top],
                                                     base_samples=args.sobol_samples, sampler_seed=seeds.sobol,
                                                     chosen_by="largest relative Morris mu* over the effects")})
        sobol_y, sobol_failed = _stage(args, config, screen, top, sobol_x, "sobol", seeds.study, trial_fn)
        failed += sobol_failed
        sobol = sobol_table(problem(top), sobol_y, seeds.sobol)
    table = sensitivity_table(morris, sobol)
    table.to_csv(args.out / "sensitivity.csv", index=False)
    figures = args.out / "figures"
    figures.mkdir(exist_ok=True)
    for name in screen.outcome_names:
        unit, definition = screen.describe(name)
        tornado(table, name, figures / f"tornado-{name}.png", unit, f"{name}: {definition}")
    design_line = (f"{config.study.name}: Morris over {len(factors)} factors, {args.trajectories} trajectories "
                   f"({len(samples)} studies of {config.study.participants} participants)"
                   + (f"; Sobol over {', '.join(f'`{n}`' for n in chosen)}, base {args.sobol_samples} "
                      f"({len(sobol_y)} studies)" if sobol is not None else "; no Sobol stage")
                   + f"; seed {seeds.seed}, common random numbers (study seed {seeds.study}).")
    (args.out / "sensitivity.md").write_text(
        sensitivity_report.report(table, outcomes, screen, f"Sensitivity: {config.study.name}", design_line),
        encoding="utf-8")
    print(f"wrote sensitivity.csv, sensitivity.md and {len(screen.outcome_names)} tornado figures in {args.out} "
          f"({len(samples)} Morris points" + (f", {len(sobol_y)} Sobol points" if sobol is not None else "") + ")")
    if failed:
        print(f"{PROG}: {failed} point studies had failed trials (their points count as missing); the tracebacks "
              "are in their manifest.json", file=sys.stderr)
    return 1 if failed else 0


def _list(config: Any, factors: Sequence[Factor]) -> int:
    width = max(len(f.name) for f in factors)
    for f in factors:
        print(f"{f.name:<{width}}  {f.range_text()}  [{f.key}: {what_moves(f, config)}]  source: {f.source}")
    return 0


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv: Sequence[str] | None = None, trial_fn: TrialFn | None = None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the exit status.
    ``trial_fn`` replaces the scenario's trial function (for tests)."""
    args = build_parser().parse_args(argv)
    if args.executor == "ray" and importlib.util.find_spec("ray") is None:
        return _error('--executor ray needs Ray: pip install "teaming[ray]"')
    missing = None if args.list_factors else missing_extra()
    if missing is not None:  # the tables and figures need it: say so before the first study, not after the last
        return _error(missing)
    from teaming.sim.quiet_import import import_pybullet_quietly

    import_pybullet_quietly()
    try:
        config, screen, factors = _prepare(args)
        if args.list_factors:
            return _list(config, factors)
        check_factors(factors, config)
    except (ConfigError, FactorError, ValueError) as exc:
        return _error(str(exc))
    seed = args.seed if args.seed is not None else config.study.seed
    args.out = args.out or Path("results") / f"sensitivity-{config.study.name}-{seed}"
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        return analyse(args, config, factors, trial_fn, screen)
    except (ResultsFolderError, ExecutorUnavailable, FactorError) as exc:
        return _error(str(exc))
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; finished trials are saved; rerun the same command to resume", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
