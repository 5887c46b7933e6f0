"""A timeline of one trial, drawn from its saved per-tick log.

Over time: the scheduler's belief over the boxes, the hand-robot distance with
the collision threshold (the paper's 8 cm, "Human-Robot Teaming Experiment",
Metrics), who works on which box (robot goal; person tying, waiting, heading),
and the person's idle stretches shaded (``teaming.metrics.idle_flags``, the rule
the idle metric counts). Reads ``RESULTS_DIR/steps/<participant>-<condition>``
(``.parquet`` or ``.csv.gz``) and the thresholds in ``RESULTS_DIR/manifest.json``
(:mod:`analysis.steps`); the intervals come from :mod:`analysis.intervals`.
CLI: ``python -m analysis.timeline RESULTS_DIR --participant P --condition C [-o PNG]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402  (after the backend is chosen)
import pandas as pd  # noqa: E402
from matplotlib import patheffects  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from analysis import cli  # noqa: E402
from analysis.intervals import belief_columns, completion_events, n_boxes_of, tick_spans, work_intervals  # noqa: E402
from analysis.load import ResultsError, read_manifest  # noqa: E402
from analysis.steps import control_dt_s, metrics_config, read_steps, steps_path  # noqa: E402
from teaming.arguments import participant_index  # noqa: E402
from teaming.metrics import MetricsConfig, idle_flags  # noqa: E402
from teaming.sim.colours import box_colour_hex  # noqa: E402

PROG = "python -m analysis.timeline"

FIGURE_SIZE_IN = (10.0, 7.5)
"""Width and height of the figure, inches."""
DPI = 100
"""Pixels per inch: the PNG is 1000 x 750 pixels."""

LANE_STYLE: dict[str, dict[str, Any]] = {
    "robot": {"facecolor": "#4d4d4d", "label": "robot: goal box"},
    "tying": {"facecolor": "#e6550d", "label": "person: tying"},
    "waiting": {"facecolor": "#fdae6b", "hatch": "//", "edgecolor": "#e6550d", "label": "person: waiting for"},
    "heading": {"facecolor": "#fdd0a2", "label": "person: heading for"},
}
"""Bar style of each kind of work interval."""

IDLE_COLOUR = "#9ecae1"
COLLISION_COLOUR = "#d62728"

def _shade(ax: Axes, spans: Sequence[tuple[float, float]], colour: str, alpha: float) -> None:
    for start, end in spans:
        ax.axvspan(start, end, color=colour, alpha=alpha, linewidth=0, zorder=0)


def _first_time(log: pd.DataFrame, column: str) -> float | None:
    done = log[column].to_numpy(dtype=bool)
    return float(log["t_s"].iloc[int(np.argmax(done))]) if done.any() else None


def draw_belief(ax: Axes, log: pd.DataFrame, n_boxes: int) -> None:
    """Belief per box over time; a note instead when the scheduler kept none (fixed)."""
    t_s = log["t_s"].to_numpy(dtype=float)
    columns = belief_columns(log)
    values = log[columns].to_numpy(dtype=float) if columns else np.empty((len(log), 0))
    if not np.isfinite(values).any():
        ax.text(0.5, 0.5, "no belief: this scheduler does not predict the person's goal",
                transform=ax.transAxes, ha="center", va="center", color="#555555")
    else:
        # Box k's line in the colour the world paints box k, with a dark edge so that the white box's shows.
        edge = [patheffects.withStroke(linewidth=3.0, foreground="#404040")]
        for k, column in enumerate(columns):
            ax.plot(t_s, values[:, k], color=box_colour_hex(k), linewidth=1.6, label=f"box {k}",
                    path_effects=edge)
        ax.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=8, frameon=False)
    ax.set_ylim(-0.02, 1.05)
    ax.set_ylabel("belief over\nthe person's goal")


def draw_distance(ax: Axes, log: pd.DataFrame, threshold_m: float) -> None:
    """Hand-robot distance with the collision threshold; time under it filled red."""
    t_s = log["t_s"].to_numpy(dtype=float)
    distance = log["distance_m"].to_numpy(dtype=float)
    ax.plot(t_s, distance, color="#333333", linewidth=1.2, label="hand to robot end effector")
    ax.axhline(threshold_m, color=COLLISION_COLOUR, linestyle="--", linewidth=1.0,
               label=f"collision threshold {100 * threshold_m:.0f} cm")
    ax.fill_between(t_s, 0, distance, where=distance < threshold_m, color=COLLISION_COLOUR, alpha=0.5,
                    linewidth=0, step="mid")
    finite = distance[np.isfinite(distance)]
    top = max(float(finite.max()) if finite.size else 0.0, 2 * threshold_m) * 1.05
    ax.set_ylim(min(0.0, float(finite.min()) if finite.size else 0.0), top)
    ax.set_ylabel("distance (m)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=8, frameon=False)


def draw_work(ax: Axes, log: pd.DataFrame, n_boxes: int, dt_s: float) -> None:
    """Per box two lanes, robot above, person below; stamps (v) and finished bows (o) marked."""
    height = 0.38
    for interval in work_intervals(log, dt_s):
        style = {k: v for k, v in LANE_STYLE[interval.kind].items() if k != "label"}
        y = interval.box + (0.02 if interval.kind == "robot" else -0.02 - height)
        ax.broken_barh([(interval.start_s, interval.end_s - interval.start_s)], (y, height), linewidth=0.5, **style)
    for t, box in completion_events(log, "n_stamped", "robot_goal_box"):
        if box is not None:
            ax.plot(t, box + 0.02 + height / 2, marker="v", color="black", markersize=6, zorder=3)
    for t, box in completion_events(log, "n_tied", "human_tying_box"):
        if box is not None:
            ax.plot(t, box - 0.02 - height / 2, marker="o", color="black", markersize=5, zorder=3)
    ax.set_yticks(range(n_boxes), [f"box {k}" for k in range(n_boxes)])
    ax.set_ylim(-0.6, n_boxes - 0.4)
    ax.set_ylabel("who works on\nwhich box")
    handles = [Patch(**{k: v for k, v in style.items()}) for style in LANE_STYLE.values()]
    handles.append(Patch(facecolor=IDLE_COLOUR, alpha=0.6, label="person idle"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.005, 1.0), fontsize=8, frameon=False)


def timeline_figure(log: pd.DataFrame, config: MetricsConfig, dt_s: float, title: str = "") -> Figure:
    """The whole timeline figure of one trial's per-tick ``log`` (three panels sharing time).

    ``config`` gives the collision threshold and the idle rule; ``dt_s`` is the
    control period, s.
    """
    n_boxes = n_boxes_of(log)
    idle = idle_flags(log, config, dt_s)
    t_s = log["t_s"].to_numpy(dtype=float)
    idle_spans = tick_spans(idle, t_s, dt_s)
    figure = Figure(figsize=FIGURE_SIZE_IN, layout="constrained")
    axes = figure.subplots(3, 1, sharex=True, height_ratios=(1.0, 1.0, 0.4 + 0.3 * n_boxes))
    draw_belief(axes[0], log, n_boxes)
    draw_distance(axes[1], log, config.collision_threshold_m)
    draw_work(axes[2], log, n_boxes, dt_s)
    for ax in axes:
        _shade(ax, idle_spans, IDLE_COLOUR, 0.6)
        # the person's label at the top of the panel, the robot's at the bottom: they never overlap
        for column, label, y, va in (("human_done", "person done", 1.0, "top"), ("robot_done", "robot done", 0.0, "bottom")):
            done = _first_time(log, column)
            if done is not None:
                ax.axvline(done, color="#555555", linestyle=":", linewidth=1.0)
                if ax is axes[0]:
                    ax.annotate(label, (done, y), xycoords=("data", "axes fraction"), xytext=(-2, 0),
                                textcoords="offset points", fontsize=7, color="#555555", rotation=90,
                                va=va, ha="right")
        ax.grid(axis="x", color="#dddddd", linewidth=0.6)
    axes[-1].set_xlabel("trial time (s)")
    axes[-1].set_xlim(0.0, float(t_s[-1]))
    distance = log["distance_m"].to_numpy(dtype=float)
    under_s = float(np.sum(distance < config.collision_threshold_m) * dt_s)
    summary = (f"min distance {np.nanmin(distance):.3f} m, {under_s:.2f} s under "
               f"{100 * config.collision_threshold_m:.0f} cm, idle {float(idle.sum() * dt_s):.2f} s")
    figure.suptitle(f"{title}\n{summary}" if title else summary, fontsize=10)
    return figure


def default_output(results_dir: Path, participant: int, condition: str) -> Path:
    """``RESULTS_DIR/figures/timeline-<participant>-<condition>.png``."""
    return Path(results_dir) / "figures" / f"timeline-{participant}-{condition}.png"


def write_timeline(results_dir: Path, participant: int, condition: str, out: Path | None = None) -> Path:
    """Draw the timeline of one trial of a results folder into a PNG; return its path.

    ``out`` defaults to :func:`default_output`. Raises ResultsError for a folder,
    trial or log it cannot read, OSError if the PNG cannot be written.
    """
    results_dir = Path(results_dir)
    log = read_steps(steps_path(results_dir, participant, condition))
    manifest = read_manifest(results_dir)
    config = metrics_config(manifest)
    dt_s = control_dt_s(manifest, log)
    name = manifest.get("name") or results_dir.resolve().name
    title = f"{name}: participant {participant}, condition {condition}"
    out = Path(out) if out is not None else default_output(results_dir, participant, condition)
    if out.suffix.lower() != ".png":
        raise ResultsError(f"{out}: expected an output file ending in .png")
    out.parent.mkdir(parents=True, exist_ok=True)
    timeline_figure(log, config, dt_s, title).savefig(out, dpi=DPI)
    return out


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m analysis.timeline``."""
    parser = cli.OneLineParser(prog=PROG, description=(
        "Draw one trial's timeline from its saved per-tick log: belief per box, hand-robot distance "
        "with the collision threshold, who works on which box, idle stretches shaded."))
    parser.add_argument("results_dir", metavar="RESULTS_DIR", type=Path,
                        help="a results folder written by python -m teaming.run")
    parser.add_argument("--participant", "-p", type=participant_index, required=True, metavar="P",
                        help="participant index (0-based, as in episodes.csv)")
    parser.add_argument("--condition", "-c", required=True, metavar="C", help="condition (scheduler) name")
    parser.add_argument("-o", "--output", type=Path, default=None, metavar="PNG",
                        help="output file (default: RESULTS_DIR/figures/timeline-<participant>-<condition>.png)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.timeline``: write the PNG, print its path; exit 0, or 2 with one error line."""
    args = build_parser().parse_args(argv)

    def run() -> None:
        print(write_timeline(args.results_dir, args.participant, args.condition, args.output))

    return cli.run(PROG, run)


if __name__ == "__main__":
    sys.exit(main())
