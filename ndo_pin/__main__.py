"""``python -m ndo_pin COMMAND``: hands the command line to ``ndo_pin.cli.main``.

The commands, their options and their error contract are in ``ndo_pin.cli``.
"""

from __future__ import annotations

import sys

from ndo_pin.cli import main

__all__ = ["main"]

if __name__ == "__main__":
    sys.exit(main())
