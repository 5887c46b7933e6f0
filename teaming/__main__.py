"""``python -m teaming``: the same command as ``python -m teaming.run``."""

import sys

from teaming.run import main

if __name__ == "__main__":
    sys.exit(main())
