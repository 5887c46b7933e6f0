"""The replicated safety evaluation of issue 20: every scene x every study arm, K replicates each.

For each scene of ``teaming.study.scenes.safety_scenes()`` (the default lab, the varied
layouts, trackers and populations) this runs replicated studies
(``teaming.study.replicates.run_replicates``, the code path of ``python -m teaming.run
--replicates K``) of each arm of ``teaming.study.scenes.ARMS``: ``off`` (fixed, plan,
policy, policy_fast, ``[safety] mode = "off"``), ``ssm`` (policy under speed and separation
monitoring) and ``safe`` (the fast safe scheduler: policy_fast under the monitor with its
restriction by distance, going home between stamps). Issue 20's goals are judged on
``safe``, which gets ``--replicates-default`` / ``--replicates-varied`` studies (100 and 20,
the issue's counts);
the comparisons ``off`` and ``ssm`` get ``--comparison-default`` / ``--comparison-varied``
(10 and 3). Every arm of a replicate has the same seed, so the same participants, and
replicate seeds do not depend on K, so the first comparison replicates pair with the first
goal ones. Studies go to ``DIR/<scene>/<arm>/replicate-NNN-seed-S/``; a second call with the
same options finishes what is missing, and one with more replicates adds studies (fewer is
refused). Then ``python -m analysis.safety_table DIR`` writes the table.

Usage: python tools/safety_study.py --out DIR [--replicates-default K] [--replicates-varied K]
       [--comparison-default K] [--comparison-varied K] [--participants N] [--scenes a,b] [--jobs J] [--seed S]
Exit status: 0 done, 1 some trial failed (the rest are saved), 2 a mistake in the options
(found before any study runs).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from teaming.arguments import OneLineParser, integer, positive_integer
from teaming.study.scenes import ARMS, DEFAULT_SCENE, safety_scenes, study_overrides
from teaming.study.scenes import EVALUATION_INDEX_FILE as INDEX_FILE

PROG = "safety_study.py"
REPLICATES_DEFAULT = 100
"""Issue 20: at least 100 studies of the default scene."""
REPLICATES_VARIED = 20
"""Issue 20: at least 20 studies of each varied scene."""
COMPARISON_DEFAULT = 10
"""Studies of the comparison arms (off, ssm) on the default scene: a prior of this evaluation's budget."""
COMPARISON_VARIED = 3
"""Studies of the comparison arms on each varied scene (78 trials of each scheduler)."""


def _scene_list(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    known = safety_scenes()
    unknown = [name for name in names if name not in known]
    if unknown or not names:
        raise argparse.ArgumentTypeError(f"{unknown[0] if unknown else text!r} is not a scene; expected "
                                         f"comma-separated names among {', '.join(known)}")
    return list(dict.fromkeys(names))


def build_parser() -> argparse.ArgumentParser:
    """The command line (see the module docstring)."""
    parser = OneLineParser(prog=PROG, description=__doc__.split("\n\n")[0],
                           epilog="Scenes: " + "; ".join(f"{s.name}: {s.why}" for s in safety_scenes().values()))
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="output folder (one sub-folder per scene and arm; rerun to finish it)")
    parser.add_argument("--replicates-default", type=positive_integer, default=REPLICATES_DEFAULT, metavar="K",
                        help="studies of the goal arm (the fast safe scheduler) on the default scene "
                             "(default %(default)s)")
    parser.add_argument("--replicates-varied", type=positive_integer, default=REPLICATES_VARIED, metavar="K",
                        help="studies of the goal arm on each varied scene (default %(default)s)")
    parser.add_argument("--comparison-default", type=positive_integer, default=COMPARISON_DEFAULT, metavar="K",
                        help="studies of each comparison arm (off, ssm) on the default scene (default %(default)s)")
    parser.add_argument("--comparison-varied", type=positive_integer, default=COMPARISON_VARIED, metavar="K",
                        help="studies of each comparison arm on each varied scene (default %(default)s)")
    parser.add_argument("--participants", type=positive_integer, default=None, metavar="N",
                        help="participants per study (default: the paper's study's, 26)")
    parser.add_argument("--scenes", type=_scene_list, default=None, metavar="A,B",
                        help="which scenes to run (default: all of them)")
    parser.add_argument("--seed", type=integer, default=0, metavar="S",
                        help="base study seed the replicates' seeds derive from (default %(default)s)")
    parser.add_argument("--jobs", type=positive_integer, default=None, metavar="J",
                        help="trials at once in worker processes (default: the number of cores)")
    return parser


def count_option(scene: str, arm: str) -> str:
    """The option that sets how many studies ``arm`` of ``scene`` gets (``--replicates-default`` ...)."""
    return f"--{'replicates' if ARMS[arm].goal else 'comparison'}-{'default' if scene == DEFAULT_SCENE else 'varied'}"


def plan(args: argparse.Namespace) -> list[tuple[str, str, Any, int]]:
    """(scene, arm, config, replicates) of every study batch; ConfigError or ValueError for a mistake."""
    from teaming.config import load_experiment

    batches = []
    for name in args.scenes or list(safety_scenes()):
        scene = safety_scenes()[name]
        for arm in ARMS.values():
            count = getattr(args, count_option(name, arm.name)[2:].replace("-", "_"))
            config = load_experiment(None, study_overrides(scene, arm, args.participants, args.seed))
            batches.append((name, arm.name, config, count))
    return batches


def check_folder(out: Path, batches: Sequence[tuple[str, str, Any, int]], record: dict[str, Any]) -> None:
    """ValueError (one line) if ``out`` holds files that this call would clash with rather than finish or
    grow: an evaluation of other participants or seed, a scene's arm that its study could not finish or
    grow (``teaming.study.replicates.check_parent``: fewer replicates than it has, another base seed), or
    anything else."""
    from teaming.study.replicates import check_parent
    from teaming.study.results import ResultsFolderError

    index = out / INDEX_FILE
    if not index.exists() and out.is_dir() and any(p.name[:1] != "." for p in out.iterdir()):
        raise ValueError(f"--out {out}: the folder is not empty and holds no {INDEX_FILE}; use a new --out")
    if index.exists():
        try:
            old = json.loads(index.read_text())
        except (OSError, ValueError):
            raise ValueError(f"--out {out}: {INDEX_FILE} is unreadable; use a new --out") from None
        for key in ("participants", "seed"):
            if old.get(key) != record[key]:
                raise ValueError(f"--out {out}: {INDEX_FILE} has {key} = {old.get(key)!r}, this call "
                                 f"{record[key]!r}; pass the same options or use a new --out")
    for scene, arm, config, count in batches:
        try:
            check_parent(config, count, out / scene / arm, resume=True, flag=count_option(scene, arm),
                         action="finish or grow it")
        except ResultsFolderError as exc:
            raise ValueError(str(exc)) from None  # names the arm's folder


def write_index(out: Path, record: dict[str, Any]) -> None:
    """Record the scenes (old ones kept, new ones added) and the options in ``out/safety_study.json``."""
    from teaming.study.results import write_json

    index = out / INDEX_FILE
    old = json.loads(index.read_text()) if index.exists() else {}
    scenes = list(dict.fromkeys([*old.get("scenes", []), *record["scenes"]]))
    replicates = {**old.get("replicates", {}), **record["replicates"]}
    out.mkdir(parents=True, exist_ok=True)
    write_json(index, {**record, "scenes": scenes, "replicates": replicates})


def run_batch(out: Path, scene: str, arm: str, config: Any, count: int, jobs: int, progress: bool,
              trial_fn: Any = None) -> bool:
    """Run (or finish) one scene's arm's ``count`` studies into ``out/scene/arm``; True if no trial failed."""
    from teaming.study.replicates import INDEX_FILE as REPLICATES_INDEX
    from teaming.study.replicates import run_replicates

    parent = out / scene / arm
    outcomes = run_replicates(config, count, parent=parent, trial_fn=trial_fn, jobs=jobs,
                              resume=(parent / REPLICATES_INDEX).exists(), progress=progress)
    for outcome in outcomes:
        for error in outcome.errors:
            print(f"{PROG}: {scene} ({arm}): trial {error['participant']}-{error['condition']} of "
                  f"{outcome.results_dir.name} failed: {error['error']}", file=sys.stderr)
    return all(outcome.ok for outcome in outcomes)


def main(argv: Sequence[str] | None = None, trial_fn: Any = None) -> int:
    """Check every study of the evaluation, run them, write the table; the exit status.

    ``trial_fn`` replaces the gift-wrap trial (for tests), as in ``teaming.run.main``."""
    args = build_parser().parse_args(argv)
    from teaming.config import ConfigError
    from teaming.sim.quiet_import import import_pybullet_quietly
    from teaming.study.executors import default_jobs
    from teaming.study.results import ResultsFolderError

    import_pybullet_quietly()
    try:
        batches = plan(args)
        participants = args.participants or batches[0][2].study.participants
        record = {"package": "teaming", "participants": participants, "seed": args.seed,
                  "scenes": list(dict.fromkeys(b[0] for b in batches)),
                  "replicates": {scene: {b[1]: b[3] for b in batches if b[0] == scene}
                                 for scene in dict.fromkeys(b[0] for b in batches)}}
        check_folder(args.out, batches, record)
    except (ConfigError, ValueError) as exc:
        print(f"{PROG}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    write_index(args.out, record)
    ok = True
    jobs = args.jobs or default_jobs()
    for scene, arm, config, count in batches:
        try:
            ok = run_batch(args.out, scene, arm, config, count, jobs, progress=sys.stderr.isatty(),
                                 trial_fn=trial_fn) and ok
        except ResultsFolderError as exc:
            print(f"{PROG}: error: {scene} ({arm}): {' '.join(str(exc).split())}", file=sys.stderr)
            return 2
    from analysis.safety_table import main as table_main

    status = table_main([str(args.out)])  # after failed trials, a table of the complete studies (if any)
    return status if ok else 1


if __name__ == "__main__":
    sys.exit(main())
