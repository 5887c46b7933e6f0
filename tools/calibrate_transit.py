"""Calibrate the robot's transit speed on the one method that predicts nothing.

``fixed`` never reads the person, so its robot time depends only on the robot's
motion (transit speed, guarded approach, settling, planning time) and the box
order. Issue 9's rule: set the transit speed so that ``fixed`` takes about the
paper's 46.4 s (SD 3.5), and leave every other method to come out as it does.
This prints fixed's mean robot duration over a few participants for a grid of
transit speeds; the calibrated value goes in ``MotionConfig`` and
docs/calibration.md.

Usage: python tools/calibrate_transit.py [--people 4] [--speeds 0.3,0.35,0.4]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from teaming.config import ExperimentConfig
from teaming.episode import run_trial


def main() -> None:
    """Print fixed's robot duration (mean, SD) per transit speed."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--people", type=int, default=4)
    parser.add_argument("--speeds", default="0.30,0.35,0.40,0.45")
    args = parser.parse_args()
    base = ExperimentConfig()
    print(f"{'transit_speed_mps':>18} {'fixed robot_duration_s':>24}")
    for speed in (float(s) for s in args.speeds.split(",")):
        config = dataclasses.replace(base, motion=dataclasses.replace(base.motion, transit_speed_mps=speed))
        durations = [run_trial(config, p, "fixed").metrics["robot_duration_s"] for p in range(args.people)]
        print(f"{speed:18.2f} {np.mean(durations):17.1f} ({np.std(durations, ddof=1):.1f})")


if __name__ == "__main__":
    main()
