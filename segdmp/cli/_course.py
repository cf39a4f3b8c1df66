"""``segdmp course``: build the student notebooks, check that they are current, run solutions."""

from __future__ import annotations

import argparse
import sys

from segdmp._paths import kit_root
from segdmp.cli._progress import add_progress_arguments, wants_progress


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "course", help="student notebooks from solutions/: build, check, execute"
    )
    actions = parser.add_subparsers(dest="course_command", metavar="ACTION", required=True)
    for name, helptext in (
        ("build", "write notebooks/ from solutions/ (exercise solutions stubbed, outputs cleared)"),
        ("check", "exit 1 and name each difference when notebooks/ is stale against solutions/"),
        ("execute", "re-run solutions/ in place to refresh their stored outputs"),
    ):
        action = actions.add_parser(name, help=helptext, description=helptext)
        action.add_argument("--solutions", default=str(kit_root() / "solutions"))
        action.add_argument("--notebooks", default=str(kit_root() / "notebooks"))
        action.set_defaults(func=_ACTIONS[name])
    execute = actions.choices["execute"]
    execute.add_argument(
        "names", nargs="*", help="solution files, or names in --solutions (default: all of them)"
    )
    add_progress_arguments(execute)


def run_execute(args: argparse.Namespace) -> int:
    from pathlib import Path

    from tqdm import tqdm

    from segdmp._course import execute_solution

    paths = []
    for name in args.names:
        # a bare name like 05_segmented_dmps.ipynb means the one in --solutions
        path = Path(name) if Path(name).is_file() else Path(args.solutions) / name
        if not path.is_file():
            print(
                f"segdmp course execute: no notebook {name!r} (nor in {args.solutions})",
                file=sys.stderr,
            )
            return 2
        paths.append(path)
    paths = paths or sorted(Path(args.solutions).glob("*.ipynb"))
    bar = tqdm(
        paths,
        desc="executing solutions",
        unit="notebook",
        file=sys.stderr,
        disable=not wants_progress(args),
    )
    for path in bar:
        bar.set_postfix_str(path.name)
        execute_solution(path)
        print(f"executed {path.name}")
    return 0


def run_build(args: argparse.Namespace) -> int:
    from segdmp._course import build_course

    for path in build_course(args.solutions, args.notebooks):
        print(f"wrote notebooks/{path.name}")
    return 0


def run_check(args: argparse.Namespace) -> int:
    from segdmp._course import stale_notebooks

    stale = stale_notebooks(args.solutions, args.notebooks)
    if stale:
        print("notebooks/ is stale; run `make notebooks` (segdmp course build):", file=sys.stderr)
        for line in stale:
            print(f"  {line}", file=sys.stderr)
        return 1
    print("notebooks/ is current")
    return 0


_ACTIONS = {"build": run_build, "check": run_check, "execute": run_execute}
