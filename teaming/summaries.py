"""Keep results as their summaries: ``python -m teaming.summaries SOURCE DEST``.

Copies, for every complete study under ``SOURCE`` (one results folder, a
``--replicates`` parent, or a tree of them), its ``manifest.json`` and
``episodes.csv`` to the same place under ``DEST``, with the parents' index files
(``replicates.json``, tables), and leaves out the per-tick logs and the
per-trial files. ``analysis`` reads ``DEST`` as it reads ``SOURCE``, and
``python -m teaming.run ... --resume --out DEST`` treats the kept studies as
finished, so a campaign can be archived or moved to another machine and
finished there (``teaming.study.summary``).

A study whose place in ``DEST`` is already a full results folder (with per-trial
records) is left alone, so restoring an archive over a running campaign is safe.
``analysis.stats``, ``figures``, ``report``, ``replicate``, ``safety_table`` and
``populations`` read a kept copy; ``analysis.timeline`` and the viewer's replays
need the per-tick logs.

Exit status: 0 done; 2 a user's mistake (no such folder, no study in it, DEST a
file, inside SOURCE or holding it, DEST not writable), one line on stderr.
"""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

from teaming.arguments import OneLineParser

PROG = "python -m teaming.summaries"


def _parser() -> OneLineParser:
    parser = OneLineParser(prog=PROG, description=(
        "Copy the summaries (manifest.json, episodes.csv, index files) of every complete study under "
        "SOURCE to DEST, without per-tick logs. --resume treats the kept studies as finished; "
        "analysis reads DEST like SOURCE. Studies that are not complete are left out."))
    parser.add_argument("source", type=Path, metavar="SOURCE",
                        help="a results folder, a --replicates parent, or a folder of them")
    parser.add_argument("dest", type=Path, metavar="DEST", help="where to write the summaries (made if missing)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; the exit status."""
    args = _parser().parse_args(argv)
    from teaming.study.results import ResultsFolderError
    from teaming.study.summary import keep_summaries

    try:
        kept = keep_summaries(args.source, args.dest)
    except ResultsFolderError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"{PROG}: error: {args.dest}: cannot write there ({error.strerror or type(error).__name__}); "
              "expected a folder this user can create and write", file=sys.stderr)
        return 2
    studies = "study" if len(kept.kept) == 1 else "studies"
    print(f"kept {len(kept.kept)} complete {studies} and {len(kept.index_files)} index files in {args.dest}")
    if kept.not_replaced:
        print(f"left alone {len(kept.not_replaced)} full results folders in {args.dest} (they have their own "
              "per-trial records)", file=sys.stderr)
    if kept.skipped:
        statuses = Counter(status for _, status in kept.skipped)
        shown = ", ".join(str(folder) for folder, _ in kept.skipped[:3]) + (", ..." if len(kept.skipped) > 3 else "")
        print(f"left out {len(kept.skipped)} studies that are not complete "
              f"({', '.join(f'{n} {status}' for status, n in sorted(statuses.items()))}: {shown}); "
              "each runs again, whole, on --resume", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
