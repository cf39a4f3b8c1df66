"""The command line's one implementation of each argument guard.

- **Numbers** (:func:`integer_in`, :func:`float_in`): ``argparse`` types that refuse, at parse
  time and before any work, a value outside its range, NaN or infinity, with the range and the
  unit in the message. Lengths on the command line are millimetres (``--offset-mm``); the API
  takes metres.
- **Names** (:func:`plain_name`): dataset and split names, no folders and no ``..``.
- **Outputs** (:func:`add_force_argument`, :func:`check_output_file`,
  :func:`check_output_folder`): the overwrite rule of every command that writes: an existing
  output is replaced only with ``--force``; a destination that cannot be written is refused
  before the work starts; a default destination inside the kit's own ``assets/`` or
  ``datasets/`` is refused (name one with ``--out``).
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Iterable
from pathlib import Path

__all__ = [
    "integer_in",
    "float_in",
    "plain_name",
    "delimiter",
    "add_force_argument",
    "check_output_file",
    "check_output_folder",
    "MAX_THREADS",
]

MAX_THREADS = 256
"""Most threads a command accepts (torch aborts on absurd counts)."""

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


def integer_in(low: int, high: int, what: str = "value"):
    """A ``type`` accepting integers in ``[low, high]``, with the range in the error."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be an integer, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{what} must be in [{low}, {high}], got {value}")
        return value

    return parse


def float_in(
    low: float,
    high: float,
    what: str = "value",
    unit: str = "",
    *,
    low_open: bool = False,
    high_open: bool = False,
):
    """A ``type`` accepting finite numbers in ``[low, high]`` (in ``unit``).

    ``low_open``/``high_open`` exclude the bound (printed as ``(`` or ``)``).
    """
    suffix = f" {unit}" if unit else ""
    interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a number, got {text!r}") from None
        inside = (low < value if low_open else low <= value) and (
            value < high if high_open else value <= high
        )
        if not math.isfinite(value) or not inside:
            raise argparse.ArgumentTypeError(
                f"{what} must be a finite number in {interval}{suffix}, got {text}"
            )
        return value

    return parse


def plain_name(value: str) -> str:
    """A dataset or split name: letters, digits, '.', '_', '-', no folders."""
    if not _NAME.match(value) or ".." in value:
        raise argparse.ArgumentTypeError(
            f"{value!r} is not a plain name (letters, digits, '.', '_', '-'; no '/' or '..')"
        )
    return value


def delimiter(value: str) -> str:
    """A CSV field separator: one character (``\\t`` or ``tab`` for a tab)."""
    value = {"\\t": "\t", "tab": "\t"}.get(value, value)
    if len(value) != 1 or value in '\r\n"':
        raise argparse.ArgumentTypeError(
            f"a delimiter is one character such as ',' ';' or '\\t' (tab), got {value!r}"
        )
    return value


def add_force_argument(parser: argparse.ArgumentParser, what: str = "the output") -> None:
    """``--force``: the one way to let a command replace an existing output."""
    parser.add_argument(
        "--force", action="store_true", help=f"replace {what} when it exists (else refused)"
    )


def check_output_file(
    path: str | Path,
    *,
    force: bool,
    suffixes: Iterable[str] | None = None,
    option: str = "--out",
    companions: Iterable[str] = (),
    default: bool = False,
) -> Path:
    """Refuse, before any work, an output file that the command must not or cannot write.

    Parameters
    ----------
    path : path-like
        The file the command will write.
    force : bool
        ``--force`` was given: an existing file (or companion) may be replaced.
    suffixes : iterable of str, optional
        Accepted endings (lower case, with the dot).
    option : str
        The option that named the file, for the messages.
    companions : iterable of str
        Suffixes of files written beside ``path`` (``.json`` beside weights), checked too.
    default : bool
        ``path`` is the command's default rather than the user's choice: then it may not lie
        in the kit's own ``assets/`` or ``datasets/``.

    Raises
    ------
    CommandError
        Naming the option, the file and the problem.
    """
    from segdmp._atomic import check_writable
    from segdmp.cli import CommandError

    path = Path(path)
    suffixes = tuple(suffixes or ())
    if suffixes and path.suffix.lower() not in suffixes:
        raise CommandError(f"{option} {path}: must end in {' or '.join(suffixes)}")
    if default:
        _refuse_kit_folder(path, option)
    if not force:
        for existing in (path, *(path.with_suffix(s) for s in companions)):
            if existing.exists():
                raise CommandError(f"{option} {existing}: exists; pass --force to replace it")
    try:
        check_writable(path)
    except ValueError as err:
        raise CommandError(f"{option} {err}") from None
    return path


def check_output_folder(
    folder: str | Path,
    names: Iterable[str],
    *,
    force: bool,
    option: str = "--out",
    default: bool = False,
) -> Path:
    """Refuse, before any work, a report folder whose files ``names`` cannot or must not be
    written (the rules of :func:`check_output_file`, per file)."""
    from segdmp._atomic import check_writable_folder
    from segdmp.cli import CommandError

    folder = Path(folder)
    if default:
        _refuse_kit_folder(folder, option)
    if not force:
        existing = [name for name in names if (folder / name).exists()]
        if existing:
            raise CommandError(
                f"{option} {folder}: already holds {', '.join(existing)}; pass --force to "
                "replace them, or give another --out"
            )
    try:
        check_writable_folder(folder)
    except ValueError as err:
        raise CommandError(f"{option} {err}") from None
    return folder


def _refuse_kit_folder(path: Path, option: str) -> None:
    from segdmp._paths import assets_dir, datasets_dir
    from segdmp.cli import CommandError

    for kit in (assets_dir(), datasets_dir()):
        try:
            path.resolve().relative_to(kit.resolve())
        except ValueError:
            continue
        raise CommandError(
            f"{path} is inside the kit's own {kit.name}/, which a command writes only when "
            f"told to: name the output with {option}"
        )
