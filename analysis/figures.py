"""Box plots of each metric per condition, with significant post-hoc pairs marked.

In the style of the paper's result figures (Sec. 5.1.6: distance, durations, idle):
one box per condition over the analysed participants, a bracket with ``*``
(p < 0.05), ``**`` (p < 0.01) or ``***`` (p < 0.001) over each pair the Holm
post-hoc found significant. Writes ``figures/<metric>.png`` and the paper's three
panels ``figures/{distance,durations,idle}.png`` into the results folder.
CLI: ``python -m analysis.figures RESULTS_DIR [--alpha A] [--metrics M,...]``.
"""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402  (after the backend is chosen)
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from analysis import cli, text  # noqa: E402
from analysis.anova import metric_data  # noqa: E402
from analysis.load import load_results  # noqa: E402
from analysis.study_analysis import Analysis, analyse, significant_pairs  # noqa: E402
from teaming import paper  # noqa: E402

PANEL_SIZE_IN = (4.0, 4.0)
"""Width and height of one metric's axes, inches."""
DPI = 100
"""Pixels per inch of the PNGs: one metric's figure is 400 x 400 pixels."""

PANELS: dict[str, tuple[str, ...]] = {
    "distance": ("min_distance_m", "collision_pct"),
    "durations": ("human_duration_s", "robot_duration_s", "total_duration_s"),
    "idle": ("idle_s", "idle_pct"),
}
"""The paper's three result figures and the metrics each shows."""

_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")

_UNITS = {"_m": "m", "_s": "s", "_pct": "%", "_mps": "m/s"}


def condition_colors(conditions: Sequence[str]) -> dict[str, str]:
    """condition -> box face colour (hex), the same in every figure of a study."""
    return {c: _PALETTE[i % len(_PALETTE)] for i, c in enumerate(conditions)}


def metric_label(metric: str) -> str:
    """An axis label: the paper's name and unit for a teaming metric, else the column name with its unit."""
    reported = paper.TEAMING_METRICS.get(metric)
    if reported is not None:
        return f"{reported.label} ({reported.unit})"
    for suffix, unit in _UNITS.items():
        if metric.endswith(suffix):
            return f"{metric} ({unit})"
    return metric


def draw_metric(ax: Axes, analysis: Analysis, metric: str) -> dict:
    """Draws ``metric``'s boxes (one per condition with values) and brackets on ``ax``; returns matplotlib's boxplot dict."""
    data = metric_data(analysis.episodes, metric, analysis.conditions)
    conditions = [str(c) for c in data.wide.columns]
    colors = condition_colors(analysis.conditions)
    values = [data.wide[c].to_numpy(float) for c in conditions]
    if not conditions:
        ax.text(0.5, 0.5, f"no values of {metric}", ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()
        return {"boxes": []}
    boxes = ax.boxplot(values, tick_labels=conditions, patch_artist=True, showfliers=False, widths=0.6)
    for box, condition in zip(boxes["boxes"], conditions):
        box.set_facecolor(colors[condition])
        box.set_edgecolor("black")
    for median in boxes["medians"]:
        median.set_color("black")
    for i, column in enumerate(values):
        # Every participant as a dot, spread evenly across the box (no random jitter).
        offsets = np.linspace(-0.18, 0.18, len(column)) if len(column) > 1 else np.zeros(1)
        ax.plot(i + 1 + offsets, column, "o", color="black", markersize=2.5, alpha=0.6)

    top = max((float(np.max(v)) for v in values if v.size), default=1.0)
    bottom = min((float(np.min(v)) for v in values if v.size), default=0.0)
    step = (top - bottom) * 0.08 or max(abs(top), 1.0) * 0.08
    index = {c: i + 1 for i, c in enumerate(conditions)}
    pairs = [(a, b, p) for a, b, p in significant_pairs(analysis, metric) if a in index and b in index]
    for level, (a, b, p) in enumerate(pairs):
        y = top + step * (level + 0.6)
        x1, x2 = index[a], index[b]
        ax.plot([x1, x1, x2, x2], [y, y + step * 0.3, y + step * 0.3, y], color="black", linewidth=1)
        ax.text((x1 + x2) / 2, y + step * 0.3, text.stars(p), ha="center", va="bottom")
    ax.set_ylim(bottom - step, top + step * (len(pairs) + 1.2))

    row = analysis.anova[analysis.anova["metric"] == metric]
    test = str(row["test"].iloc[0]) if len(row) else ""
    ax.set_title(textwrap.fill(test, 55), fontsize=8)
    ax.set_ylabel(metric_label(metric), fontsize=8)
    ax.tick_params(labelsize=8)
    return boxes


def metric_figure(analysis: Analysis, metrics: Sequence[str]) -> Figure:
    """A figure with one axes per metric, side by side (PANEL_SIZE_IN each)."""
    width, height = PANEL_SIZE_IN
    figure = Figure(figsize=(width * len(metrics), height), dpi=DPI, layout="constrained")
    axes = figure.subplots(1, len(metrics), squeeze=False)[0]
    for ax, metric in zip(axes, metrics):
        draw_metric(ax, analysis, metric)
    return figure


def make_figures(analysis: Analysis, out_dir: Path | None = None) -> list[Path]:
    """Writes one PNG per metric and the paper's panels into ``out_dir`` (default RESULTS_DIR/figures); returns the paths."""
    out_dir = out_dir if out_dir is not None else analysis.results.path / "figures"
    out_dir.mkdir(parents=True, exist_ok=True)
    jobs: list[tuple[str, tuple[str, ...]]] = [(m, (m,)) for m in analysis.metrics]
    for name, metrics in PANELS.items():
        shown = tuple(m for m in metrics if m in analysis.metrics)
        if shown:
            jobs.append((name, shown))
    paths = []
    for name, metrics in jobs:
        figure = metric_figure(analysis, metrics)
        path = out_dir / f"{name}.png"
        figure.savefig(path, dpi=DPI)
        paths.append(path)
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.figures``: write the box plots of a results folder."""
    parser = cli.parser("analysis.figures", "Box plots per metric and condition, significant pairs marked.")
    args = parser.parse_args(argv)

    def run() -> None:
        results = load_results(args.results_dir)
        cli.warn_if_unfinished(parser.prog, results)
        paths = make_figures(analyse(results, args.alpha, args.metrics))
        print(f"wrote {len(paths)} figures in {paths[0].parent}" if paths else "no figures: no metric to plot")

    return cli.run(parser.prog, run)


if __name__ == "__main__":
    sys.exit(main())
