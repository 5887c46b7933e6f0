"""The paper's outcomes per population: ``python -m analysis.populations PARENT [PARENT ...] --out DIR``.

Each PARENT is a replicates parent (``python -m teaming.run gift_wrap_<population> --replicates K``)
of one population. Every complete study is judged as :mod:`analysis.replicate` judges it (the
paper's three conditions, both measure sets); this pools each parent on its own and sets the
populations side by side. Writes ``populations.csv`` (one row per population, outcome and measure
set: studies, reproduced, probability with its Wilson interval, the predictor's scale the studies
ran with), ``populations.md`` (population x outcome, one table per measure set) and
``populations.png`` (the probabilities as a grid). Reads ``episodes.csv`` and manifests only.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Sequence

import pandas as pd

from analysis import cli, text
from analysis.document import Block, BulletList, Heading, Paragraph, Table, to_markdown
from analysis.load import ResultsError, read_manifest
from analysis.replicates_folder import read_records, study_folders
from analysis.replication import replication_table
from teaming import paper
from teaming.arguments import OneLineParser
from teaming.study.results import MANIFEST_FILE

COLUMNS = ["population", "prediction_scale", "outcome", "measures", "metric", "studies", "reproduced",
           "probability", "ci_low", "ci_high", "not_significant", "not_testable"]
"""The columns of ``populations.csv``."""


def parent_design(parent: Path) -> dict[str, object]:
    """The population name and the predictor's ``prediction_scale`` of a parent's first study (from its manifest)."""
    for folder in study_folders(parent):
        if (folder / MANIFEST_FILE).exists():
            config = read_manifest(folder).get("config", {})
            return {"population": str(config.get("study", {}).get("population", "default")),
                    "prediction_scale": float(config.get("predictor", {}).get("prediction_scale", math.nan))}
    return {"population": parent.name, "prediction_scale": math.nan}


def population_table(parents: Sequence[Path], alpha: float = paper.ALPHA, progress: bool = True
                     ) -> tuple[pd.DataFrame, dict[str, dict[str, int]]]:
    """Columns :data:`COLUMNS`, one block per parent; and per population {status: count} of the studies left out.

    ResultsError (one line) when two parents hold the same population: each row must name one."""
    designs, seen = [parent_design(parent) for parent in parents], {}
    for parent, design in zip(parents, designs):   # before any study is read
        name = str(design["population"])
        if name in seen:
            raise ResultsError(f"{parent} and {seen[name]} both hold population {name!r}; expected one parent "
                               "per population")
        seen[name] = parent
    blocks, left_out = [], {}
    for parent, design in zip(parents, designs):
        records, left = read_records(parent, alpha, progress=progress)
        table = replication_table(records, alpha).assign(**design)
        blocks.append(table[COLUMNS])
        left_out[str(design["population"])] = left
    return pd.concat(blocks, ignore_index=True), left_out


def _cell(row: pd.Series) -> str:
    if not row["studies"]:
        return "not testable"
    return (f"{int(row['reproduced'])}/{int(row['studies'])} = {text.number(row['probability'])} "
            f"[{text.number(row['ci_low'])}, {text.number(row['ci_high'])}]")


def wide_frame(table: pd.DataFrame, measures: str) -> pd.DataFrame:
    """Population x outcome for one measure set: each cell 'k/n = p [low, high]'."""
    rows = []
    for (population, scale), block in table[table["measures"] == measures].groupby(
            ["population", "prediction_scale"], sort=False):
        row = {"population": population, "predictor scale": text.number(scale)}
        row.update({f"{r['outcome']}": _cell(r) for _, r in block.iterrows()})
        rows.append(row)
    return pd.DataFrame(rows)


def population_blocks(table: pd.DataFrame, left_out: dict[str, dict[str, int]]) -> list[Block]:
    """The page as document blocks."""
    outcomes = "; ".join(f"{o.id}: {o.sentence.rstrip('.')}" for o in paper.OUTCOMES)
    missing = [f"{p}: {sum(n.values())} not complete left out" for p, n in left_out.items() if n]
    blocks: list[Block] = [
        Heading("The paper's outcomes per population", 1),
        BulletList((
            "Each population's replicated studies judged as python -m analysis.replicate judges them (the paper's "
            "three conditions, rm-ANOVA, Holm pairs, TOST for the nulls); a cell is reproduced / testable studies "
            "= probability [Wilson 95% interval].",
            "predictor scale: the [predictor] prediction_scale the studies ran with (each named population's is "
            "fitted on another population: docs/predictor_calibration.csv).",
            f"Outcomes: {outcomes}.",
            *missing,
        )),
    ]
    for name in paper.MEASURE_SETS:
        label = "the paper's measures" if name == "paper" else "the exact measures"
        blocks += [Heading(f"On {label}", 2), Paragraph(f"Measures: {paper.MEASURE_SETS[name].description}."),
                   Table(wide_frame(table, name), "Population x outcome: how often each outcome is reproduced.")]
    return blocks


def write_figure(table: pd.DataFrame, path: Path) -> Path:
    """``populations.png``: population x outcome grids of the probability, one per measure set."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    populations = list(dict.fromkeys(table["population"]))
    figure = Figure(figsize=(9, 0.6 * len(populations) + 1.6), dpi=100, layout="constrained")
    axes = figure.subplots(1, len(paper.MEASURE_SETS), squeeze=False)[0]
    for ax, name in zip(axes, paper.MEASURE_SETS):
        grid = (table[table["measures"] == name].pivot(index="population", columns="outcome", values="probability")
                .reindex(populations))
        image = ax.imshow(grid.to_numpy(float), vmin=0.0, vmax=1.0, cmap="viridis", aspect="auto")
        ax.set_xticks(range(grid.shape[1]), [str(c) for c in grid.columns])
        ax.set_yticks(range(len(populations)), populations)
        ax.set_xlabel("outcome")
        ax.set_title(f"{name} measures", fontsize=9)
        for (i, j), value in pd.DataFrame(grid.to_numpy(float)).stack().items():
            ax.text(j, i, f"{value:.2f}", ha="center", va="center", fontsize=7,
                    color="white" if value < 0.5 else "black")
    figure.colorbar(image, ax=list(axes), label="share of studies that reproduce the outcome")
    figure.savefig(path)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.populations``: one replicates parent per population, side by side."""
    parser = OneLineParser(prog="python -m analysis.populations",
                           description="The paper's outcomes per population, over each population's replicated studies.")
    parser.add_argument("parents", metavar="PARENT", type=Path, nargs="+",
                        help="replicates parents, one per population (python -m teaming.run CONFIG --replicates K)")
    parser.add_argument("--out", type=Path, required=True, help="where to write populations.*")
    parser.add_argument("--alpha", type=cli.alpha_level, default=paper.ALPHA,
                        help=f"significance level (default {paper.ALPHA}, the paper's)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)

    def run() -> None:
        for parent in args.parents:
            study_folders(parent)   # a folder that is not a replicates parent stops here, before any reading
        table, left_out = population_table(args.parents, args.alpha, progress=not args.quiet)
        args.out.mkdir(parents=True, exist_ok=True)
        table.to_csv(args.out / "populations.csv", index=False)
        (args.out / "populations.md").write_text(to_markdown(population_blocks(table, left_out)))
        write_figure(table, args.out / "populations.png")
        print(f"wrote populations.csv, populations.md and populations.png in {args.out} "
              f"({table['population'].nunique()} populations)")

    return cli.run(parser.prog, run)


if __name__ == "__main__":
    sys.exit(main())
