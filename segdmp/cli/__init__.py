"""The ``segdmp`` command line.

Each sub-command lives in its own module ``segdmp/cli/_<name>.py`` that defines
``register(subparsers)``; heavy libraries (torch, pybullet) are imported inside the command's
function, so ``segdmp --version`` and ``segdmp --help`` start fast.

No input ends in a traceback. Every option is range-checked at parse time (argparse's one-line
usage error, exit 2). While a command runs, :func:`main` turns the kit's own errors (its error
classes, and the ``ValueError``/``TypeError`` the kit's validation raises, which name the file,
field and problem) and operating-system errors into one line and exit 2; any other exception
is a bug or an unforeseen input and becomes a short message with exit 70 that points to
``segdmp --debug ...``, which shows the traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from segdmp._version import __version__

__all__ = ["main", "build_parser", "CommandError", "EXIT_USAGE", "EXIT_INTERNAL"]

EXIT_USAGE = 2
"""Exit status of a refused input: a bad option, a file that cannot be read or written."""
EXIT_INTERNAL = 70
"""Exit status of an unexpected exception (``EX_SOFTWARE`` of sysexits.h)."""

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
        epilog="Options are checked before any work; an existing output is replaced only with "
        "--force. Exit status: 0 done, 1 the task failed or files differ (per command), 2 a "
        "refused input (one line saying why), 70 an unexpected error (rerun with --debug for "
        "the traceback), 130 interrupted.",
    )
    parser.add_argument("--version", action="version", version=f"segdmp {__version__}")
    parser.add_argument(
        "--debug",
        action="store_true",
        help="show the Python traceback of an error instead of a one-line message",
    )
    subparsers = parser.add_subparsers(title="commands", dest="command", metavar="COMMAND")
    for module_name in _COMMAND_MODULES:
        importlib.import_module(module_name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
    name = f"segdmp {args.command}"
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("segdmp: interrupted; files already written are complete", file=sys.stderr)
        return 130
    except Exception as err:
        if args.debug:
            raise
        if isinstance(err, CommandError) or _is_kit_error(err):
            print(f"{name}: {_one_line(err)}", file=sys.stderr)
            return EXIT_USAGE
        if isinstance(err, OSError):
            print(f"{name}: {_os_error(err)}", file=sys.stderr)
            return EXIT_USAGE
        if isinstance(err, MemoryError):
            print(
                f"{name}: not enough memory ({_one_line(err) or 'MemoryError'}); the input is "
                "larger than this command can hold",
                file=sys.stderr,
            )
            return EXIT_USAGE
        words = ["segdmp", "--debug", *(sys.argv[1:] if argv is None else argv)]
        print(
            f"{name}: unexpected error ({type(err).__name__}: {_one_line(err)}); this is a "
            f"bug or an input the kit does not foresee: `{' '.join(words)}` shows the "
            "traceback",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


_PACKAGE = Path(__file__).resolve().parent.parent


def _is_kit_error(err: BaseException) -> bool:
    """Whether ``err`` is one the kit raised on purpose (its message is written for users).

    The kit's own error classes, and a ``ValueError``/``TypeError`` raised by a ``raise``
    statement of the kit (its input validation); not one raised inside numpy, torch or another
    library, nor by a failing expression on a line of the kit (a bug).
    """
    if type(err).__module__.split(".")[0] == "segdmp":
        return True
    if not isinstance(err, ValueError | TypeError):
        return False
    frames = traceback.extract_tb(err.__traceback__)
    if not frames:
        return False
    try:
        Path(frames[-1].filename).resolve().relative_to(_PACKAGE)
    except ValueError:
        return False
    # a `raise` statement of the kit, not e.g. int("x") or None + 1 failing on one of its lines
    return (frames[-1].line or "").lstrip().startswith("raise ")


def _one_line(err: BaseException) -> str:
    return " ".join(str(err).split())


def _os_error(err: OSError) -> str:
    reason = err.strerror or _one_line(err)
    if err.filename is not None:
        return f"{err.filename}: {reason}"
    return reason


class CommandError(Exception):
    """A user-facing failure of a command: printed as one line, exit status 2."""


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
