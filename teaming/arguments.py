"""What the command-line tools share: argparse ``type=`` callables, and a parser whose errors are one line."""

from __future__ import annotations

import argparse
from typing import NoReturn


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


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


def participant_index(text: str) -> int:
    """A participant index, a whole number >= 0; argparse.ArgumentTypeError otherwise."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a participant index (a whole number >= 0)") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value}: expected a participant index >= 0")
    return value
