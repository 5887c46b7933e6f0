"""The safety evaluation's figure: contact rates per scheduler and scene, and the fast safe
scheduler against the time goals.

Left, one row per scene: each scheduler's share of trials with contact, with its 95 % Wilson
interval (``analysis.replication.wilson_interval``), on a scale linear to 0.1 % and logarithmic
beyond, so that a rate of 0 in 2,600 and one of 50 % both show. Right: per scene, the fast safe
scheduler's robot time ratio to ``fixed`` against its idle time, with the region that meets issue
20's two time goals shaded, and the paper's ``policy`` in the same scenes for reference. Written by
``python -m analysis.safety_table`` as ``safety_goals.png``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import pandas as pd  # noqa: E402  (after the backend is chosen)
from matplotlib.figure import Figure  # noqa: E402

from analysis.replication import wilson_interval  # noqa: E402
from analysis.safety_folder import scheduler_order  # noqa: E402
from teaming.study.scenes import FAST_SAFE  # noqa: E402

DPI = 100
"""Pixels per inch of the PNG."""
LINEAR_BELOW = 0.1
"""Contact rates (%) below this are drawn on a linear scale, above it on a logarithmic one."""
REFERENCE = "policy"
"""The scheduler drawn beside the fast safe one on the time panel: the paper's."""


def _schedulers(table: pd.DataFrame) -> list[str]:
    """The table's schedulers in ``ARMS`` order, others after by name."""
    order = scheduler_order()
    present = list(dict.fromkeys(table["scheduler"]))
    return [s for s in order if s in present] + sorted(s for s in present if s not in order)


def goals_figure(table: pd.DataFrame, max_ratio: float, max_idle_s: float) -> Figure:
    """The two panels from ``safety_table``'s rows (scene, scheduler, trials, contact_trials,
    robot_time_ratio, idle_s): contact rates, and the time goals (``max_ratio``, ``max_idle_s``)."""
    scenes = list(dict.fromkeys(table["scene"]))
    schedulers = _schedulers(table)
    figure = Figure(figsize=(12.0, 0.45 * len(scenes) + 2.6), dpi=DPI, layout="constrained")
    rates, times = figure.subplots(1, 2, width_ratios=(1.4, 1.0))
    step = 0.8 / max(len(schedulers), 1)
    for k, scheduler in enumerate(schedulers):
        rows = table[table["scheduler"] == scheduler].set_index("scene")
        ys, xs, lows, highs = [], [], [], []
        for i, scene in enumerate(scenes):
            if scene not in rows.index:
                continue
            contact, trials = int(rows.at[scene, "contact_trials"]), int(rows.at[scene, "trials"])
            low, high = wilson_interval(contact, trials)
            rate = 100.0 * contact / trials if trials else float("nan")
            ys.append(i - 0.4 + step * (k + 0.5))
            xs.append(rate)
            lows.append(rate - 100.0 * low)
            highs.append(100.0 * high - rate)
        rates.errorbar(xs, ys, xerr=[lows, highs], fmt="o", markersize=4, capsize=2, label=scheduler,
                       linewidth=1.0)
    rates.set_xscale("symlog", linthresh=LINEAR_BELOW)
    rates.set_xlim(left=0.0)
    rates.set_yticks(range(len(scenes)), scenes)
    rates.invert_yaxis()
    rates.set_xlabel("trials with contact, % (95 % Wilson interval)")
    rates.grid(axis="x", alpha=0.3)
    rates.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.12 - 0.6 / max(len(scenes), 1)),
                 ncol=min(len(schedulers), 6), frameon=False)
    rates.set_title("contact, per scheduler and scene")
    for scheduler, marker in ((FAST_SAFE, "o"), (REFERENCE, "x")):
        rows = table[table["scheduler"] == scheduler]
        times.scatter(rows["robot_time_ratio"], rows["idle_s"], marker=marker, label=scheduler)
        if scheduler == FAST_SAFE:
            for row in rows.itertuples(index=False):
                times.annotate(row.scene, (row.robot_time_ratio, row.idle_s), fontsize="x-small",
                               xytext=(3, 3), textcoords="offset points")
    low_x, high_x = times.get_xlim()
    low_y, high_y = times.get_ylim()
    times.fill_between([min(low_x, max_ratio - 0.1), max_ratio], min(low_y, 0.0), max_idle_s, alpha=0.15,
                       color="tab:green", label=f"goals: ratio <= {max_ratio:g}, idle <= {max_idle_s:g} s")
    times.set_xlim(low_x, max(high_x, max_ratio + 0.02))
    times.set_ylim(min(low_y, 0.0), max(high_y, max_idle_s + 0.1))
    times.set_xlabel("robot time / fixed's (mean over studies)")
    times.set_ylabel("idle, s (mean over studies)")
    times.grid(alpha=0.3)
    times.legend(fontsize="small", loc="best")
    times.set_title("time goals, per scene")
    return figure


def write_goals_figure(table: pd.DataFrame, out: Path, max_ratio: float, max_idle_s: float) -> Path:
    """Write :func:`goals_figure` as ``out/safety_goals.png``; its path."""
    path = out / "safety_goals.png"
    goals_figure(table, max_ratio, max_idle_s).savefig(path, dpi=DPI)
    return path
