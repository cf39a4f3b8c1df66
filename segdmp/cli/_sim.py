"""``segdmp teach`` and ``segdmp replay``: kinesthetic teaching and replay in the simulated cell."""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import math
import sys
from pathlib import Path

from segdmp.cli._arguments import add_force_argument, check_output_file, float_in, integer_in
from segdmp.cli._progress import add_progress_arguments, wants_progress

# The cell's range for the goal fixture (metres in the API, millimetres here).
_MAX_GOAL_OFFSET_MM = 200.0
_MAX_SEED = 2**63 - 1
_offset_mm = float_in(-_MAX_GOAL_OFFSET_MM, _MAX_GOAL_OFFSET_MM, "--goal-offset-mm", "mm")
_yaw_deg = float_in(-180.0, 180.0, "--goal-yaw-deg", "degrees")


def register(subparsers: argparse._SubParsersAction) -> None:
    teach = subparsers.add_parser(
        "teach", help="a simulated human demonstrates a task in the UR5 cell; writes a .npz"
    )
    teach.add_argument("--task", help="workpiece or task name (see --list-tasks)")
    teach.add_argument(
        "--seed",
        type=integer_in(0, _MAX_SEED, "--seed"),
        default=0,
        help="demonstrator and sensor seed, 0..2**63-1",
    )
    teach.add_argument("--out", type=Path, help="output demonstration file (.npz)")
    add_force_argument(teach, "--out")
    teach.add_argument(
        "--goal-offset-mm",
        type=_offset_mm,
        nargs=3,
        default=(0.0, 0.0, 0.0),
        metavar=("DX", "DY", "DZ"),
        help=f"shift of the goal fixture, millimetres (each within +-{_MAX_GOAL_OFFSET_MM:g} mm)",
    )
    teach.add_argument(
        "--goal-yaw-deg", type=_yaw_deg, default=0.0, help="goal fixture yaw, degrees (+-180)"
    )
    teach.add_argument("--list-tasks", action="store_true", help="print the task names and exit")
    add_progress_arguments(teach)
    teach.set_defaults(func=run_teach)

    replay = subparsers.add_parser(
        "replay",
        help="replay a demonstration's TCP path and gripper events in the cell, with force "
        "control in the insertion",
    )
    replay.add_argument("demo", type=Path, nargs="?", help="demonstration file (.npz)")
    replay.add_argument(
        "--goal-offset-mm",
        type=_offset_mm,
        nargs=3,
        default=None,
        metavar=("DX", "DY", "DZ"),
        help="extra shift of the goal fixture relative to the recorded goal, millimetres",
    )
    replay.add_argument(
        "--controller",
        default=None,
        metavar="NAME",
        help="registered controller that follows the path (default: guarded-spiral-search, the "
        "force P-controller of eqs. 13-14 in the insertion with a guard that waits while the "
        "part pushes back and a spiral search when the wait makes no progress; force-control "
        "for eqs. 13-14 alone; track with --no-force-control; see --list-controllers)",
    )
    replay.add_argument(
        "--no-force-control",
        action="store_true",
        help="replay the insertion stiffly, without the force P-controller (eqs. 13-14)",
    )
    replay.add_argument(
        "--plugin",
        action="append",
        default=[],
        metavar="FILE.py",
        help="a Python file (or module) that registers controllers with "
        "segdmp.sim.register_controller; may be repeated",
    )
    replay.add_argument(
        "--list-controllers", action="store_true", help="print the registered controllers and exit"
    )
    replay.add_argument("--json", action="store_true", help="print the outcome as JSON")
    replay.set_defaults(func=run_replay)


def run_teach(args: argparse.Namespace) -> int:
    from segdmp.cli import CommandError

    if args.list_tasks:
        from segdmp.sim import TASKS

        print("\n".join(TASKS))
        return 0
    if not args.task:
        raise CommandError("--task is required (see `segdmp teach --list-tasks`)")
    if args.out is None:
        raise CommandError("--out FILE.npz is required")
    check_output_file(args.out, force=args.force, suffixes=(".npz",))
    from segdmp.sim import TASKS, teach

    if args.task not in TASKS:
        raise CommandError(f"unknown task {args.task!r}; choose one of: {', '.join(TASKS)}")
    offset = tuple(v / 1000.0 for v in args.goal_offset_mm)
    demo = teach(
        args.task,
        seed=args.seed,
        goal_offset_m=offset,
        goal_yaw_rad=math.radians(args.goal_yaw_deg),
        progress=wants_progress(args),
    )
    demo.save(args.out)
    outcome = demo.metadata["outcome"]
    state = "succeeded" if outcome["success"] else f"failed ({outcome['failure']})"
    print(
        f"{args.out}: {demo.n_samples} samples, {demo.duration_s:.1f} s, task {args.task}, "
        f"seed {args.seed}; the demonstration {state}"
    )
    return 0 if outcome["success"] else 1


def _load_plugin(spec: str) -> None:
    """Import a file or module that registers controllers."""
    from segdmp.cli import CommandError

    path = Path(spec)
    try:
        if spec.endswith(".py") or path.exists():
            if not path.is_file():
                raise CommandError(f"--plugin {spec}: no such file")
            name = f"segdmp_plugin_{path.stem}"
            module_spec = importlib.util.spec_from_file_location(name, path)
            if module_spec is None:
                raise CommandError(f"--plugin {spec}: not a Python file (it must end in .py)")
            module = importlib.util.module_from_spec(module_spec)
            sys.modules[name] = module
            module_spec.loader.exec_module(module)
        else:
            importlib.import_module(spec)
    except CommandError:
        raise
    except Exception as err:
        raise CommandError(f"--plugin {spec}: {type(err).__name__}: {err}") from err


def run_replay(args: argparse.Namespace) -> int:
    from segdmp.cli import CommandError
    from segdmp.data import Demonstration, DemonstrationError

    for plugin in args.plugin:
        _load_plugin(plugin)
    from segdmp import sim

    if args.list_controllers:
        for name in sorted(sim.CONTROLLERS):
            doc = (sim.CONTROLLERS[name].__doc__ or "").strip().splitlines()
            print(f"{name:<16} {doc[0] if doc else ''}".rstrip())
        return 0
    if args.demo is None:
        raise CommandError("give a demonstration file (or --list-controllers)")
    if args.controller is not None and args.controller not in sim.CONTROLLERS:
        raise CommandError(
            f"--controller {args.controller!r} is not registered; registered: "
            f"{', '.join(sorted(sim.CONTROLLERS))} (a --plugin FILE.py can add one)"
        )
    try:
        demo = Demonstration.load(args.demo)
    except DemonstrationError as err:
        raise CommandError(str(err)) from err
    try:
        config = sim.CellConfig.from_metadata(demo.metadata)
    except ValueError as err:
        raise CommandError(f"{args.demo}: metadata: {err}") from err
    offset = None
    if args.goal_offset_mm is not None:
        extra = zip(config.goal_offset_m, args.goal_offset_mm, strict=True)
        offset = [recorded + v / 1000.0 for recorded, v in extra]
    try:
        outcome = sim.replay(
            demo,
            goal_offset_m=offset,
            controller=args.controller,
            force_control=not args.no_force_control,
        )
    except ValueError as err:
        raise CommandError(f"{args.demo}: {err}") from err
    summary = outcome.to_dict()
    if args.json:
        print(json.dumps(summary, sort_keys=True))
    else:
        state = "success" if outcome.success else f"failure: {outcome.failure}"
        if outcome.force_limit_time_s is not None:
            state += (
                f" ({outcome.force_limit_N:.1f} N at t = {outcome.force_limit_time_s:.2f} s, "
                f"limit {sim.PART_FORCE_LIMIT_N:g} N)"
            )
        print(f"{args.demo}: {state}; peak contact force {outcome.peak_force_N:.1f} N")
    return 0 if outcome.success else 1
