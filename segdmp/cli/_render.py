"""``segdmp render demo.npz --out demo.html``: an animated 3-D page of a demonstration.

Writes a self-contained meshcat page (arm, gripper, workpieces, TCP path; at most 1.5 MB, plays
without network) that any browser opens from the file. Workpieces come from the recording's
metadata "scene" list unless --scene names URDFs (placed at the base-frame origin).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from segdmp.cli import CommandError
from segdmp.cli._arguments import add_force_argument, check_output_file, float_in

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "render",
        help="write an animated 3-D page (meshcat, self-contained) of a demonstration",
        description=__doc__.split("\n\n")[1],
    )
    parser.add_argument("demo", type=Path, help="a demonstration file (.npz)")
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="page to write (default: DEMO with .html, not inside the kit's datasets/)",
    )
    add_force_argument(parser, "--out")
    parser.add_argument(
        "--fps",
        type=float_in(1.0, 125.0, "--fps", "frames/s"),
        default=25.0,
        help="animation key rate, 1..125 frames/s (default 25)",
    )
    parser.add_argument(
        "--scene",
        type=Path,
        nargs="*",
        default=None,
        metavar="URDF",
        help="URDFs to draw instead of the recording's metadata scene",
    )
    parser.add_argument(
        "--once", action="store_true", help="play the animation once instead of looping"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from segdmp.data import Demonstration, DemonstrationError
    from segdmp.viz import MeshError, UrdfError, write_scene_page

    out = args.out if args.out is not None else args.demo.with_suffix(".html")
    check_output_file(out, force=args.force, suffixes=(".html", ".htm"), default=args.out is None)
    if args.scene is not None:
        missing = [str(p) for p in args.scene if not p.is_file()]
        if missing:
            raise CommandError(f"--scene: no such URDF file(s): {', '.join(missing)}")
    try:
        demo = Demonstration.load(args.demo)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            path = write_scene_page(
                demo, out, scene_urdfs=args.scene, fps=args.fps, loop=not args.once
            )
    except (DemonstrationError, UrdfError, MeshError, ValueError, FileNotFoundError) as err:
        raise CommandError(str(err)) from err
    for warning in caught:
        if issubclass(warning.category, UserWarning):
            print(f"segdmp render: warning: {warning.message}", file=sys.stderr)
    size_kb = path.stat().st_size / 1e3
    print(f"wrote {path} ({size_kb:.0f} kB, {demo.duration_s:.1f} s of motion)")
    return 0
