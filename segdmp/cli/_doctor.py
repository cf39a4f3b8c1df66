"""``segdmp doctor``: print :func:`segdmp.doctor.check_environment` and exit 1 if not ready."""

from __future__ import annotations

import argparse
import sys

from segdmp.doctor import check_environment, find_chromium

__all__ = ["register", "run", "find_chromium"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "doctor", help="check packages, pybullet, torch, chromium and the kit's files"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from segdmp import __version__

    print(f"segdmp {__version__} on Python {sys.version.split()[0]}")
    findings = check_environment()
    for finding in findings:
        mark = "ok " if finding.ok else ("MISSING" if finding.required else "-- ")
        print(f"  {mark:<7} {finding.name:<20} {finding.detail}")
    problems = [f for f in findings if f.required and not f.ok]
    if problems:
        print("not ready:", file=sys.stderr)
        for finding in problems:
            print(f"  - {finding.name}: {finding.detail}", file=sys.stderr)
        return 1
    print("all good")
    return 0
