"""Argument types shared by the command-line tools (argparse ``type=`` callables)."""

from __future__ import annotations

import argparse
import math
import typing


def integer(text: str) -> int:
    """A whole number; argparse.ArgumentTypeError otherwise."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


def positive_integer(text: str) -> int:
    """A whole number >= 1; argparse.ArgumentTypeError otherwise."""
    value = integer(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not >= 1")
    return value


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def positive_float(text: str) -> float:
    """A finite number > 0; argparse.ArgumentTypeError otherwise."""
    value = _number(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number > 0")
    return value


def non_negative_float(text: str) -> float:
    """A finite number >= 0; argparse.ArgumentTypeError otherwise."""
    value = _number(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number >= 0")
    return value


def participant_index(text: str) -> int:
    """A participant index, a whole number >= 0; argparse.ArgumentTypeError otherwise."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a participant index (a whole number >= 0)") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value}: expected a participant index >= 0")
    return value


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose every error is one line on stderr, ``prog: error: ...``, and exit
    status 2 (argparse's own prints the usage first; ``--help`` still shows it)."""

    def error(self, message: str) -> typing.NoReturn:
        """Print ``message`` as one line and exit with status 2."""
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see --help)\n")
