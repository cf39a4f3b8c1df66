"""Progress bars on the command line: shown when stderr is a terminal, or when asked for.

A bar written into a log file or a CI transcript is noise (one line per refresh), so every
command that runs long work takes ``--progress`` / ``--no-progress`` through
:func:`add_progress_arguments` and asks :func:`wants_progress` whether to draw.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_progress_arguments", "wants_progress"]


def add_progress_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--progress`` and ``--no-progress`` (default: a bar only on a terminal)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--progress",
        dest="progress",
        action="store_const",
        const=True,
        default=None,
        help="show progress bars on stderr (default: only when stderr is a terminal)",
    )
    group.add_argument(
        "--no-progress", dest="progress", action="store_const", const=False, help="no progress bars"
    )


def wants_progress(args: argparse.Namespace) -> bool:
    """True when ``--progress`` was given, or neither flag was and stderr is a terminal."""
    choice = getattr(args, "progress", None)
    if choice is None:
        return bool(sys.stderr.isatty())
    return bool(choice)
