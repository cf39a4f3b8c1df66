"""The ``segdmp`` command line.

Each sub-command lives in its own module ``segdmp/cli/_<name>.py`` that defines
``register(subparsers)``; heavy libraries (torch, pybullet) are imported inside the command's
function, so ``segdmp --version`` and ``segdmp --help`` start fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from segdmp._version import __version__

__all__ = ["main", "build_parser"]

# One module per command group; each adds its sub-commands to the parser.
_COMMAND_MODULES = (
    "segdmp.cli._doctor",
    "segdmp.cli._sim",
    "segdmp.cli._course",
    "segdmp.cli._compare",
    "segdmp.cli._render",
    "segdmp.cli._dataset",
    "segdmp.cli._cnn",
    "segdmp.cli._experiment",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="segdmp",
        description="Robot learning from demonstration for assembly: the segdmp course kit.",
    )
    parser.add_argument("--version", action="version", version=f"segdmp {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name in _COMMAND_MODULES:
        importlib.import_module(module_name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("segdmp: interrupted; files already written are complete", file=sys.stderr)
        return 130
    except CommandError as err:
        print(f"segdmp {args.command}: {err}", file=sys.stderr)
        return 2


class CommandError(Exception):
    """A user-facing failure of a command: printed as one line, exit status 2."""


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
