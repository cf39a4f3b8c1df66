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


class _CommandListFormatter(argparse.HelpFormatter):
    """Lists a command group's sub-commands (``course check``) under it, one line each.

    argparse lists only the first level of sub-commands; ``segdmp --help`` should show every
    command a user can run. The hooks overridden here are argparse's own formatting steps.
    """

    def __init__(self, prog: str, **kwargs) -> None:
        # wide enough that "experiment generalization" and its help share a line
        kwargs.setdefault("max_help_position", 32)
        super().__init__(prog, **kwargs)

    def add_argument(self, action):
        super().add_argument(action)
        if isinstance(action, argparse._SubParsersAction):
            # argparse measures sub-command names without the indent they are printed at
            names = [len(sub.metavar or sub.dest) for sub in self._iter_indented_subactions(action)]
            printed_at = self._current_indent + self._indent_increment
            self._action_max_length = max(self._action_max_length, max(names) + printed_at)

    def _iter_indented_subactions(self, action):
        if not isinstance(action, argparse._SubParsersAction):
            yield from super()._iter_indented_subactions(action)
            return
        self._indent()
        for choice in action._get_subactions():
            yield choice
            nested = _sub_commands(action.choices[choice.dest])
            for sub in nested._get_subactions() if nested is not None else ():
                yield argparse.Action(
                    option_strings=[],
                    dest=f"{choice.dest} {sub.dest}",
                    metavar=f"{choice.dest} {sub.dest}",
                    help=sub.help,
                )
        self._dedent()


def _sub_commands(parser: argparse.ArgumentParser) -> argparse._SubParsersAction | None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action
    return None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="segdmp",
        description="Robot learning from demonstration for assembly: the segdmp course kit.",
        formatter_class=_CommandListFormatter,
    )
    parser.add_argument("--version", action="version", version=f"segdmp {__version__}")
    subparsers = parser.add_subparsers(title="commands", dest="command", metavar="COMMAND")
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
