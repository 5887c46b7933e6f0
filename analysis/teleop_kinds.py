"""Teleop results by operator kind: ``python -m analysis.teleop_kinds PARENT [--out DIR]``.

PARENT is a replicates parent of a teleop study (``python -m teaming.run teleop_grasping
--replicates K``). A participant's operator kind is not a column of ``episodes.csv``; it is
found again from the study's config and seed with ``teaming.teleop.operator_population.draw_kind``,
the very draw the trial made (from the participant's own stream). The pages say which kind of
simulated user carries a method difference: per kind and method, the participants and each
measure's mean; per kind, the mean and median within-participant difference of ``policy`` from
every other method and the share of participants in whom policy's value is the lower. Writes
``kinds.csv`` (long: kind, measure, method, participants, mean, differences, share lower) and
``kinds.md``.
Reads ``episodes.csv`` and manifests only.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from analysis import cli, text
from analysis.document import Block, BulletList, Heading, Table, to_markdown
from analysis.load import ResultsError, load_results, read_manifest, scenario_of
from analysis.replicates_folder import complete_studies
from teaming.arguments import OneLineParser

MEASURES: tuple[str, ...] = ("success_rate", "total_time_s", "total_input", "mode_switches", "assisted_pct")
"""The teleop measures shown, those a study has (grasping has no mode switches to speak of)."""
REFERENCE = "policy"
"""The method every other is set against (the paper's findings are policy against the rest)."""
ALL_KINDS = "all"
"""The row that pools every kind."""
COLUMNS = ["kind", "measure", "method", "participants", "mean", "policy_minus_method", "policy_minus_method_median",
           "share_policy_lower"]
"""The columns of ``kinds.csv``; the difference columns are empty on policy's own rows."""


def participant_kinds(manifest: dict[str, Any]) -> dict[int, str]:
    """Participant -> operator kind name of the study whose manifest this is (drawn as the trial drew it)."""
    from teaming.config import ConfigError, experiment_from_dict
    from teaming.teleop.operator_population import draw_kind

    scenario = scenario_of(manifest)
    if not scenario.startswith("teleop"):
        raise ResultsError(f"the study is a {scenario} study; expected a teleop one (teleop_grasping or "
                           "teleop_feeding)")
    if "population" not in dict(manifest.get("config", {}).get("operator") or {}):
        raise ResultsError("its config has no [operator] population: the study was written before operator kinds "
                           "(one kind of operator), so there are no kinds to split by")
    try:
        config = experiment_from_dict(manifest["config"], source="manifest.json")
    except (ConfigError, KeyError, TypeError) as exc:
        raise ResultsError(f"a manifest's config cannot be read back ({' '.join(str(exc).split())})") from None
    return {p: draw_kind(config.operator, config.study.seed, p).name for p in range(config.study.participants)}


def episodes_with_kinds(parent: Path) -> tuple[pd.DataFrame, int]:
    """Every complete study's episodes with ``study`` and ``kind`` columns, and how many studies were left out."""
    frames = []
    complete, not_complete = complete_studies(parent)
    left_out = sum(not_complete.values())
    for number, folder in complete:
        try:
            kinds = participant_kinds(read_manifest(folder))
        except ResultsError as error:
            raise ResultsError(f"{folder}: {error}") from None
        episodes = load_results(folder, min_conditions=1).episodes
        frames.append(episodes.assign(study=number, kind=episodes["participant"].map(kinds)))
    if not frames:
        raise ResultsError(f"{parent}: no complete study to read ({left_out} not complete)")
    return pd.concat(frames, ignore_index=True), left_out


def kind_table(episodes: pd.DataFrame) -> pd.DataFrame:
    """Columns :data:`COLUMNS`: per kind (and all kinds), measure and method."""
    measures = [m for m in MEASURES if m in episodes and episodes[m].fillna(0).ne(0).any()]  # not all zero
    methods = list(dict.fromkeys(episodes["condition"]))
    rows = []
    groups = [(ALL_KINDS, episodes), *sorted(episodes.groupby("kind"), key=lambda kv: str(kv[0]))]
    for kind, block in groups:
        for measure in measures:
            wide = block.pivot_table(index=["study", "participant"], columns="condition", values=measure,
                                     aggfunc="mean")
            for method in methods:
                if method not in wide:
                    continue
                row = {"kind": kind, "measure": measure, "method": method,
                       "participants": int(wide[method].notna().sum()), "mean": float(wide[method].mean()),
                       "policy_minus_method": float("nan"), "policy_minus_method_median": float("nan"),
                       "share_policy_lower": float("nan")}
                if method != REFERENCE and REFERENCE in wide:
                    difference = (wide[REFERENCE] - wide[method]).dropna()
                    if len(difference):
                        row["policy_minus_method"] = float(difference.mean())
                        row["policy_minus_method_median"] = float(difference.median())
                        row["share_policy_lower"] = float((difference < 0).mean())
                rows.append(row)
    return pd.DataFrame(rows, columns=COLUMNS)


def measure_frame(table: pd.DataFrame, measure: str) -> pd.DataFrame:
    """Kind x (participants, each method's mean, policy minus each other method with the share lower)."""
    block = table[table["measure"] == measure]
    methods = list(dict.fromkeys(block["method"]))
    out = []
    for kind, rows in block.groupby("kind", sort=False):
        by_method = rows.set_index("method")
        row = {"kind": kind, "participants": int(by_method["participants"].max())}
        row.update({method: text.number(by_method.at[method, "mean"]) for method in methods if method in by_method.index})
        for method in methods:
            if method != REFERENCE and method in by_method.index and pd.notna(by_method.at[method, "policy_minus_method"]):
                row[f"policy - {method}: mean / median (share lower)"] = (
                    f"{text.number(by_method.at[method, 'policy_minus_method'])} / "
                    f"{text.number(by_method.at[method, 'policy_minus_method_median'])} "
                    f"({text.number(by_method.at[method, 'share_policy_lower'])})")
        out.append(row)
    return pd.DataFrame(out)


def kind_blocks(table: pd.DataFrame, parent: Path, studies: int, left_out: int) -> list[Block]:
    """The page as document blocks."""
    notes = [f"{parent.name}: {studies} complete studies" + (f", {left_out} not complete left out" if left_out else ""),
             "kind: each participant's operator kind (docs/teleop.md, 'Operator kinds'), drawn again from the "
             "study's config and seed as the trial drew it; all: every kind.",
             "A method's cell is the mean over participants of their mean over episodes; policy - method is the mean and "
             "the median within-participant difference, and in brackets the share of participants in whom policy's "
             "is lower.", "Measures that are zero in every trial are left out."]
    blocks: list[Block] = [Heading(f"{parent.name} by operator kind", 1), BulletList(tuple(notes))]
    for measure in dict.fromkeys(table["measure"]):
        blocks += [Heading(measure, 2), Table(measure_frame(table, measure), f"{measure} per operator kind and method.")]
    return blocks


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.teleop_kinds``; the exit status (2: a folder it cannot read)."""
    parser = OneLineParser(prog="python -m analysis.teleop_kinds",
                           description="A replicated teleop study's measures per operator kind and method.")
    parser.add_argument("parent", metavar="PARENT", type=Path,
                        help="a replicates parent of a teleop study (python -m teaming.run teleop_grasping --replicates K)")
    parser.add_argument("--out", type=Path, default=None, help="where to write kinds.csv and kinds.md (default: PARENT)")
    args = parser.parse_args(argv)

    def run() -> None:
        episodes, left_out = episodes_with_kinds(args.parent)
        table = kind_table(episodes)
        out = args.out or args.parent
        out.mkdir(parents=True, exist_ok=True)
        table.to_csv(out / "kinds.csv", index=False)
        (out / "kinds.md").write_text(to_markdown(kind_blocks(table, args.parent, episodes["study"].nunique(), left_out)))
        print(f"wrote kinds.csv and kinds.md in {out} ({episodes['study'].nunique()} studies, "
              f"{table['kind'].nunique() - 1} operator kinds)")

    return cli.run(parser.prog, run)


if __name__ == "__main__":
    sys.exit(main())
