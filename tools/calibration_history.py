"""Replicated studies of the paper's design with each post-validation model change switched back.

docs/calibration.md, "Changes made after seeing a validation", lists the changes made
to the model after a validation had been seen. Each can be switched back; this runs
K replicated studies (``teaming.study.replicates.run_replicates``, the code path of
``python -m teaming.run --replicates K``) of the paper's design (26 participants,
conditions fixed, plan, policy) for every setting:

- ``default``: today's model;
- ``free_heading``: ``[robot] hold_stamp_heading = false`` (the stamp hand's heading
  left free, commit 2a713b1 undone), with the transit speed that was calibrated for
  that arm, 0.38 m/s (``[motion] transit_speed_mps``, ``[policy] max_speed_mps``:
  ``fixed`` then takes 46.3 s, as with 0.44 m/s and the heading held);
- ``centre_clearance``: ``[human] reach_clearance_is_gap = false`` (the reach
  clearance measured centre to centre, commit 6029179's gap offset undone);
- ``short_ties`` (only with ``--settings``): the solo tying time, a prior set from the
  paper's with-robot totals, at the low end of FACTS.md's range (a mean tie of 7.7 s
  where the default's 12.8 s is at its top; the spread's floor lowered to 4 s).

Each setting's studies go to ``OUT/<setting>/`` (one folder per replicate); a second
run with the same options finishes what is missing (resumable, like ``--resume``).
Then ``OUT/calibration_history.csv`` gets one row per setting and condition: the
number of studies and trials, and per outcome metric the mean over the studies of
each study's condition mean, with the SD of those study means (``<metric>_sd``).
True/false metrics (``collided``, ``contact``, ``tracking_excluded``) are shares of trials.

Usage: python tools/calibration_history.py --out DIR [--replicates K] [--participants N]
Exit status: 0 done, 1 some trial failed (the rest are saved), 2 a mistake in the options.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from teaming.arguments import OneLineParser, integer, positive_integer

SETTINGS: dict[str, dict[str, dict[str, Any]]] = {
    "default": {},
    "free_heading": {"robot": {"hold_stamp_heading": False}, "motion": {"transit_speed_mps": 0.38},
                     "policy": {"max_speed_mps": 0.38}},
    "centre_clearance": {"human": {"reach_clearance_is_gap": False}},
    "short_ties": {"human": {"tie_duration_s": {"mean": 7.7, "low": 4.0}}},
}
"""Config overrides per setting ({section: {key: value}}), on top of the paper's study."""
DEFAULT_SETTINGS = ("default", "free_heading", "centre_clearance")
"""The settings run unless --settings says otherwise (``short_ties`` is on request)."""
CONDITIONS = ("fixed", "plan", "policy")
"""The paper's three conditions."""
METRICS = ("collided", "contact", "collision_pct", "kinect_collision_pct", "min_distance_m",
           "kinect_min_distance_m", "human_duration_s", "robot_duration_s", "total_duration_s", "idle_s",
           "idle_pct", "tracking_excluded")
"""The outcome metrics summarised, those present in the results (``contact``, the ``kinect_*``
ones and ``tracking_excluded``, the share of trials whose hand was lost too long for the
paper's fluency measures, only where the episode writes them)."""
TABLE = "calibration_history.csv"
"""The summary written into the output folder."""


def setting_config(setting: str, participants: int, seed: int) -> Any:
    """The experiment of ``setting`` (a SETTINGS key): the paper's study with its overrides."""
    from teaming.config import load_experiment

    overrides = {section: dict(keys) for section, keys in SETTINGS[setting].items()}
    overrides["study"] = {"participants": participants, "seed": seed, "conditions": list(CONDITIONS)}
    return load_experiment(None, overrides)


def run_setting(setting: str, replicates: int, out: Path, participants: int, seed: int, jobs: int,
                progress: bool) -> bool:
    """Run (or finish) ``setting``'s ``replicates`` studies into ``out/<setting>``; True if no trial failed."""
    from teaming.study.replicates import INDEX_FILE, run_replicates

    parent = out / setting
    config = setting_config(setting, participants, seed)
    outcomes = run_replicates(config, replicates, parent=parent, jobs=jobs,
                              resume=(parent / INDEX_FILE).exists(), progress=progress)
    for outcome in outcomes:
        for error in outcome.errors:
            print(f"{setting}: trial {error['participant']}-{error['condition']} failed: {error['error']}",
                  file=sys.stderr)
    return all(outcome.ok for outcome in outcomes)


def study_means(episodes: pd.DataFrame) -> pd.DataFrame:
    """One study's mean per condition (rows, in CONDITIONS order where present) of each METRICS
    column it has; true/false columns become shares."""
    present = [m for m in METRICS if m in episodes.columns]
    table = episodes[["condition", *present]].copy()
    for metric in present:
        table[metric] = pd.to_numeric(table[metric].map(_as_number), errors="coerce")
    means = table.groupby("condition", sort=False)[present].mean()
    means["trials"] = table.groupby("condition", sort=False).size()
    order = [c for c in CONDITIONS if c in means.index] + [c for c in means.index if c not in CONDITIONS]
    return means.loc[order]


def _as_number(value: Any) -> Any:
    """True/false (as written to CSV, or as bools) as 1.0/0.0; anything else unchanged."""
    if isinstance(value, str) and value.strip().lower() in ("true", "false"):
        return 1.0 if value.strip().lower() == "true" else 0.0
    return float(value) if isinstance(value, bool) else value


def replicate_folders(parent: Path, count: int | None = None) -> list[Path]:
    """The complete studies among the first ``count`` (all if None) that ``parent``'s replicates.json lists.

    A study still running (or stopped) is left out: its ``episodes.csv`` holds only
    the trials finished so far.
    """
    from analysis.replicates_folder import study_folders
    from teaming.study.results import EPISODES_CSV, STATUS_COMPLETE, study_status

    folders = study_folders(parent)[:count]
    return [f for f in folders if (f / EPISODES_CSV).exists() and study_status(f) == STATUS_COMPLETE]


def summarise(parents: Mapping[str, Path], count: int | None = None) -> pd.DataFrame:
    """Per setting (``{setting: replicates parent folder}``) and condition, over each setting's complete
    studies among its first ``count`` replicates (all if None): studies, trials, and per metric the
    mean of the study means and their SD (``<metric>_sd``, NaN for one study)."""
    from teaming.study.results import EPISODES_CSV

    rows = []
    for setting, parent in parents.items():
        studies = [study_means(pd.read_csv(folder / EPISODES_CSV)) for folder in replicate_folders(parent, count)]
        if not studies:
            continue
        stacked = pd.concat(studies, keys=range(len(studies)), names=["study", "condition"])
        for condition in dict.fromkeys(stacked.index.get_level_values("condition")):
            per_study = stacked.xs(condition, level="condition")
            row: dict[str, Any] = {"setting": setting, "condition": condition, "studies": len(per_study),
                                   "trials": int(per_study["trials"].sum())}
            for metric in (m for m in METRICS if m in per_study.columns):
                row[metric] = float(per_study[metric].mean())
                row[f"{metric}_sd"] = float(per_study[metric].std(ddof=1)) if len(per_study) > 1 else float("nan")
            rows.append(row)
    return pd.DataFrame(rows)


def _settings(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in SETTINGS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"{text!r}: expected settings among {', '.join(SETTINGS)}")
    return names


def build_parser() -> argparse.ArgumentParser:
    """The command line (see the module docstring)."""
    parser = OneLineParser(prog="calibration_history.py", description=__doc__.split("\n\n")[0],
                                     epilog="Settings: " + "; ".join(
                                         f"{name} = {overrides or 'no change'}" for name, overrides in SETTINGS.items()))
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="output folder (one sub-folder per setting; rerun to finish it)")
    parser.add_argument("--replicates", type=positive_integer, default=100, metavar="K",
                        help="replicated studies per setting; with --summary-only, the complete studies among "
                             "each setting's first K replicates are summarised (default %(default)s)")
    parser.add_argument("--participants", type=positive_integer, default=26, metavar="N",
                        help="participants per study (default %(default)s, the paper's)")
    parser.add_argument("--seed", type=integer, default=0, metavar="S",
                        help="base study seed the replicates' seeds derive from (default %(default)s)")
    parser.add_argument("--settings", type=_settings, default=list(DEFAULT_SETTINGS), metavar="A,B",
                        help="which settings to run, among " + ", ".join(SETTINGS) + " (default: "
                             + ",".join(DEFAULT_SETTINGS) + ")")
    parser.add_argument("--jobs", type=positive_integer, default=None, metavar="J",
                        help="trials at once in worker processes (default: the number of cores)")
    parser.add_argument("--summary-only", action="store_true",
                        help="run nothing; summarise the studies already in --out")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the settings' replicated studies, write and print the summary; the exit status."""
    args = build_parser().parse_args(argv)
    from teaming.config import ConfigError
    from teaming.study.executors import default_jobs
    from teaming.study.results import ResultsFolderError

    jobs = args.jobs or default_jobs()
    ok = True
    if not args.summary_only:
        for setting in args.settings:
            try:
                ok = run_setting(setting, args.replicates, args.out, args.participants, args.seed, jobs,
                                 progress=sys.stderr.isatty()) and ok
            except (ConfigError, ResultsFolderError, ValueError) as exc:
                print(f"calibration_history.py: error: {setting}: {exc}", file=sys.stderr)
                return 2
    from analysis.load import ResultsError
    from teaming.study.replicates import INDEX_FILE

    parents = {s: args.out / s for s in args.settings if (args.out / s / INDEX_FILE).exists()}
    try:
        table = summarise(parents, args.replicates)
    except ResultsError as exc:
        print(f"calibration_history.py: error: {exc}", file=sys.stderr)
        return 2
    if table.empty:
        print(f"calibration_history.py: error: --out {args.out}: no finished studies to summarise",
              file=sys.stderr)
        return 2
    table.to_csv(args.out / TABLE, index=False)
    columns = ["setting", "condition", "studies", *(m for m in METRICS if m in table.columns)]
    print(table[columns].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    print(f"summary: {args.out / TABLE}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
