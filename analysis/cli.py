"""What the analysis CLIs share: arguments, and one-line errors with exit status 2 (:class:`OneLineParser`)."""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Callable

from analysis.load import Results, ResultsError
from teaming import paper
from teaming.arguments import OneLineParser


def alpha_level(value: str) -> float:
    """``--alpha``: a significance level in (0, 1); argparse.ArgumentTypeError otherwise."""
    try:
        alpha = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is not a number: expected a significance level between 0 and 1") from None
    if not (0 < alpha < 1):
        raise argparse.ArgumentTypeError(f"{value!r}: expected a significance level between 0 and 1 (e.g. 0.05)")
    return alpha


def metric_names(value: str) -> tuple[str, ...]:
    """``--metrics``: comma-separated column names, at least one; argparse.ArgumentTypeError otherwise."""
    names = tuple(m.strip() for m in value.split(",") if m.strip())
    if not names:
        raise argparse.ArgumentTypeError(f"{value!r}: expected comma-separated column names of episodes.csv")
    return names


def parser(prog: str, description: str) -> OneLineParser:
    """A parser with RESULTS_DIR, --alpha and --metrics."""
    p = OneLineParser(prog=f"python -m {prog}", description=description)
    p.add_argument("results_dir", metavar="RESULTS_DIR", type=Path, help="a results folder written by python -m teaming.run")
    p.add_argument(
        "--alpha", type=alpha_level, default=paper.ALPHA, help=f"significance level (default {paper.ALPHA}, the paper's)"
    )
    p.add_argument(
        "--metrics",
        type=metric_names,
        default=None,
        help="comma-separated metrics to analyse (default: the paper's teaming metrics and those beyond it found in the data)",
    )
    return p


def warn_if_unfinished(prog: str, results: Results) -> None:
    """One stderr line when ``results``' study is not finished (status, planned trials, failures)."""
    note = results.unfinished_note()
    if note is not None:
        print(f"{prog}: warning: {note}", file=sys.stderr)


ANALYSIS_EXTRA: tuple[str, ...] = ("pingouin", "matplotlib", "statsmodels", "tabulate")
"""The modules of the ``analysis`` extra (setup.cfg), which the analysis CLIs import as they go."""


def missing_extra(modules: Sequence[str] = ANALYSIS_EXTRA) -> str | None:
    """The one-line complaint when a module of ``modules`` is not installed, else None; asked before
    any work, so that a CLI does not fail with a traceback after it has read (or run) everything."""
    missing = [name for name in modules if importlib.util.find_spec(name) is None]
    if not missing:
        return None
    return (f"needs the analysis extra ({', '.join(missing)} not installed); expected it installed: "
            'pip install "teaming[analysis]"')


def run(prog: str, body: Callable[[], None]) -> int:
    """Runs ``body``; a missing analysis extra, a :class:`ResultsError` or a file-system error becomes one
    stderr line and status 2 (the extra is checked before ``body`` starts)."""
    missing = missing_extra()
    if missing is not None:
        print(f"{prog}: error: {missing}", file=sys.stderr)
        return 2
    try:
        body()
    except ResultsError as error:
        print(f"{prog}: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"{prog}: error: {error.strerror or error}: {error.filename or ''}".rstrip(": "), file=sys.stderr)
        return 2
    return 0


def trial_logs_main(prog: str, description: str, write: Callable[[argparse.Namespace], str],
                    argv: Sequence[str] | None, add_arguments: Callable[[argparse.ArgumentParser], None] | None = None,
                    epilog: str | None = None) -> int:
    """The command line of a reader of every trial's per-tick log (``analysis.study_tree``): ``DIR``
    (a study folder, a replicates parent or a safety evaluation), ``--out OUT`` (default DIR),
    ``--no-progress`` and what ``add_arguments`` adds; ``write(args)`` writes the files and returns
    the line to print; ``epilog`` ends ``--help``. The exit status (2: a mistake, in one line)."""
    p = OneLineParser(prog=prog, description=description, epilog=epilog)
    p.add_argument("root", metavar="DIR", type=Path,
                   help="a study folder, a replicates parent or a safety evaluation folder")
    if add_arguments is not None:
        add_arguments(p)
    p.add_argument("--out", type=Path, default=None, help="where to write the files (default: DIR)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    args.out = args.out or args.root
    lines: list[str] = []
    status = run(p.prog, lambda: lines.append(write(args)))
    if lines:
        print(lines[0])
    return status
