"""Watch one trial: ``python -m teaming.view [CONFIG] --participant P --condition C``.

Runs the trial (the same seeds as in a study, so the same trial a results folder
holds) in the PyBullet GUI in real time, with the scheduler's belief over the
boxes as bars above them, the robot's goal box outlined and the collision sphere
around the person's hand (``teaming.viewing.gui``). With ``--record trial.mp4``
(or ``.gif``, or ``.png`` for one still) it renders the trial headless instead,
from a fixed camera with PyBullet's software renderer (``teaming.viewing.recorder``).
Both hook into the trial through ``run_trial``'s ``on_tick`` callback only; this
module is the command line and its checks.

Exit status: 0 done; 2 a user's mistake (config, participant, condition, output
path, missing video extra, no display for the GUI), one line on stderr.
"""

from __future__ import annotations

import argparse
import difflib
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from teaming.arguments import OneLineParser, integer, non_negative_float, participant_index, positive_float

PROG = "python -m teaming.view"


class UserError(Exception):
    """A mistake in the command line or its environment; ``str()`` is the one line to print."""


def _pixels(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of pixels") from None
    if not 16 <= value <= 4096:
        raise argparse.ArgumentTypeError(f"{value}: expected between 16 and 4096 pixels")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m teaming.view`` (``--help`` documents every option)."""
    from teaming.sim.render import CAMERA_PRESETS, DEFAULT_CAMERA

    parser = OneLineParser(
        prog=PROG,
        description="Watch one simulated gift-wrap trial: in the PyBullet GUI in real time, or "
                    "recorded headless to a video with --record. Belief bars above the boxes, the "
                    "robot's goal box outlined, the collision sphere around the hand (red when crossed).",
        epilog="The trial is the one a study with this config and seed runs for this participant "
               "and condition. Exit status: 0 done, 2 a mistake in the options, the config or the "
               "environment. Without a display run the GUI as: xvfb-run -a python -m teaming.view ...")
    parser.add_argument("config", nargs="?", type=Path, default=None, metavar="CONFIG",
                        help="experiment TOML file, or a results folder (its manifest.json config); "
                             "default: the bundled experiments/gift_wrap.toml")
    parser.add_argument("--participant", "-p", type=participant_index, required=True, metavar="P",
                        help="participant index, 0-based (below [study] participants)")
    parser.add_argument("--condition", "-c", required=True, metavar="C",
                        help="scheduler to run, a registered name such as fixed, plan or policy")
    parser.add_argument("--seed", type=integer, metavar="S", help="study seed ([study] seed)")
    parser.add_argument("--speed", type=positive_float, default=1.0, metavar="X",
                        help="GUI: simulated seconds per wall-clock second (default 1, real time)")
    parser.add_argument("--hold-s", type=non_negative_float, default=3.0, metavar="S",
                        help="GUI: keep the last state on screen this long after the trial (default 3)")
    parser.add_argument("--record", type=Path, metavar="PATH",
                        help="render headless to PATH instead of the GUI: .mp4 (ffmpeg), .gif (Pillow) "
                             "or .png (one still, the last frame); needs pip install \".[video]\"")
    parser.add_argument("--fps", type=positive_float, default=25.0, metavar="N",
                        help="frames per simulated second of the recording (default 25, at most the "
                             "control rate)")
    parser.add_argument("--width", type=_pixels, default=640, metavar="W", help="frame width (default 640)")
    parser.add_argument("--height", type=_pixels, default=480, metavar="H", help="frame height (default 480)")
    parser.add_argument("--max-seconds", type=positive_float, default=None, metavar="S",
                        help="stop after S simulated seconds (default: the whole trial)")
    parser.add_argument("--camera", choices=sorted(CAMERA_PRESETS), default=DEFAULT_CAMERA,
                        help=f"camera preset (default {DEFAULT_CAMERA})")
    parser.add_argument("--no-overlay", action="store_true",
                        help="record the bare scene, without belief bars, goal outline and sphere")
    return parser


# --- checks before any trial runs ----------------------------------------------------------------


def check_output(path: Path, width_px: int, height_px: int) -> str:
    """The format of ``--record PATH`` after checking suffix, packages, frame size and folder.

    Raises UserError (one line) for any of them.
    """
    from teaming.viewing.video import VideoUnavailable, check_video_support, even_size_required, video_format

    try:
        fmt = video_format(path)
        check_video_support(fmt)
    except (ValueError, VideoUnavailable) as exc:
        raise UserError(str(exc)) from None
    if even_size_required(fmt) and (width_px % 2 or height_px % 2):
        raise UserError(f"--width {width_px} --height {height_px}: an MP4 needs an even width and height")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise UserError(f"{path}: cannot write there, no folder {folder}")
    if path.is_dir():
        raise UserError(f"{path}: is a folder, expected a file name ending in .mp4, .gif or .png")
    if not os.access(folder, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise UserError(f"{path}: cannot write there (permission denied)")
    return fmt


def load_config(path: Path | None, seed: int | None) -> Any:
    """The experiment config of a TOML file or of a results folder's manifest; UserError if wrong.

    The manifest is read by ``teaming.study.results.read_manifest``, the one reader of the file.
    """
    from teaming.config import ConfigError, experiment_from_dict, load_experiment

    overrides = {"study": {"seed": seed}} if seed is not None else {}
    try:
        if path is not None and path.is_dir():
            from teaming.study.results import MANIFEST_FILE, ManifestError, read_manifest

            manifest = path / MANIFEST_FILE
            if not manifest.is_file():
                raise UserError(f"{path}: a folder without {MANIFEST_FILE} (expected a TOML file or a "
                                "results folder)")
            try:
                data = read_manifest(path).get("config")
            except ManifestError as exc:
                raise UserError(str(exc)) from None
            if not isinstance(data, dict) or not data:
                raise UserError(f"{manifest}: no readable config (expected a \"config\" table)")
            if seed is not None:
                data = {**data, "study": {**data.get("study", {}), "seed": seed}}
            return experiment_from_dict(data, source=str(manifest))
        return load_experiment(path, overrides)
    except ConfigError as exc:
        raise UserError(str(exc)) from None
    except FileNotFoundError:
        raise UserError(f"{path}: no such experiment file") from None


def check_trial(config: Any, participant: int, condition: str) -> None:
    """UserError unless ``participant`` is in the study and ``condition`` is a registered scheduler."""
    from teaming.schedulers.registry import available

    n = config.study.participants
    if not 0 <= participant < n:
        raise UserError(f"--participant {participant}: expected an index from 0 to {n - 1} "
                        f"(the study has {n} participants)")
    names = available()
    if condition not in names:
        close = difflib.get_close_matches(condition, names, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise UserError(f"--condition {condition!r} is not a registered scheduler{hint}: expected one of "
                        f"{', '.join(names)}")


# --- running ---------------------------------------------------------------------------------------


def _title(participant: int, condition: str) -> str:
    return f"participant {participant}, {condition}"


def record(config: Any, args: argparse.Namespace, fmt: str) -> str:
    """Render the trial headless to ``args.record``; return the line to print."""
    from tqdm import tqdm

    from teaming.episode import run_trial
    from teaming.sim.render import CAMERA_PRESETS, Camera
    from teaming.viewing.recorder import Recorder, StopTrial, end_time_s
    from teaming.viewing.video import VideoWriter

    control_dt_s = 1.0 / float(config.episode.control_hz)
    if args.fps > float(config.episode.control_hz) + 1e-9:
        raise UserError(f"--fps {args.fps:g}: expected at most the control rate {config.episode.control_hz:g} Hz")
    end_s = end_time_s(config, args.max_seconds)
    camera = Camera(CAMERA_PRESETS[args.camera], args.width, args.height)
    writer = VideoWriter(args.record, args.fps, args.width, args.height)
    progress = tqdm(total=round(end_s, 2), unit="sim s", desc=f"recording {args.record.name}",
                    disable=None, leave=False, bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")
    recorder = Recorder(writer, camera, args.fps, end_s, control_dt_s, config.metrics.collision_threshold_m,
                        _title(args.participant, args.condition), overlay=not args.no_overlay, progress=progress)
    with writer, progress:
        try:
            run_trial(config, args.participant, args.condition, on_tick=recorder, gui=False)
        except StopTrial:
            pass
        n_frames = writer.n_frames
        path = writer.close()
    return (f"{path}: {n_frames} frame{'s' if n_frames != 1 else ''} of {args.width} x {args.height}"
            + ("" if fmt == "png" else f" at {args.fps:g} fps") + f", {recorder.last_t_s:.2f} s of trial")


def watch(config: Any, args: argparse.Namespace) -> str:
    """Run the trial in the PyBullet GUI; return the line to print."""
    import pybullet

    from teaming.episode import run_trial
    from teaming.sim.render import CAMERA_PRESETS
    from teaming.sim.world import GuiUnavailableError
    from teaming.viewing.gui import GuiViewer
    from teaming.viewing.recorder import StopTrial, end_time_s

    control_dt_s = 1.0 / float(config.episode.control_hz)
    end_s = end_time_s(config, args.max_seconds)
    viewer = GuiViewer(CAMERA_PRESETS[args.camera], args.speed, end_s, control_dt_s,
                       config.metrics.collision_threshold_m, _title(args.participant, args.condition), args.hold_s)

    def pace() -> str:
        speed = viewer.achieved_speed()
        return "" if math.isnan(speed) else f" (played at {speed:.2g}x real time, asked {args.speed:g}x)"

    try:
        result = run_trial(config, args.participant, args.condition, on_tick=viewer, gui=True)
    except StopTrial:
        return f"stopped at {end_s:g} s of trial" + pace()
    except GuiUnavailableError as exc:
        raise UserError(str(exc)) from None
    except pybullet.error as exc:
        if viewer.overlay is None:
            raise UserError(f"cannot open the PyBullet GUI: {exc}") from None
        return "the GUI window was closed" + pace()
    metrics = result.metrics
    return (f"trial done: total {metrics['total_duration_s']:.1f} s, min distance "
            f"{metrics['min_distance_m']:.3f} m, {metrics['collision_pct']:.2f}% in collision, "
            f"idle {metrics['idle_s']:.2f} s" + pace())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the exit status."""
    from teaming.sim.quiet_import import import_pybullet_quietly

    import_pybullet_quietly()  # its banner on stderr would make every error two lines
    args = build_parser().parse_args(argv)
    try:
        if args.record is not None:
            fmt = check_output(args.record, args.width, args.height)
        else:
            from teaming.viewing.gui import display_problem

            problem = display_problem()
            if problem is not None:
                raise UserError(problem)
        config = load_config(args.config, args.seed)
        check_trial(config, args.participant, args.condition)
        line = record(config, args, fmt) if args.record is not None else watch(config, args)
    except UserError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
