"""``segdmp teach`` and ``segdmp replay``: kinesthetic teaching and replay in the simulated cell."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    teach = subparsers.add_parser(
        "teach", help="a simulated human demonstrates a task in the UR5 cell; writes a .npz"
    )
    teach.add_argument("--task", help="workpiece or task name (see --list-tasks)")
    teach.add_argument("--seed", type=int, default=0, help="demonstrator and sensor seed")
    teach.add_argument("--out", type=Path, help="output demonstration file (.npz)")
    teach.add_argument(
        "--goal-offset-mm",
        type=float,
        nargs=3,
        default=(0.0, 0.0, 0.0),
        metavar=("DX", "DY", "DZ"),
        help="shift of the goal fixture, millimetres",
    )
    teach.add_argument("--goal-yaw-deg", type=float, default=0.0, help="goal fixture yaw, degrees")
    teach.add_argument("--list-tasks", action="store_true", help="print the task names and exit")
    teach.set_defaults(func=run_teach)

    replay = subparsers.add_parser(
        "replay", help="replay a demonstration's TCP path and gripper events in the cell"
    )
    replay.add_argument("demo", type=Path, help="demonstration file (.npz)")
    replay.add_argument(
        "--goal-offset-mm",
        type=float,
        nargs=3,
        default=None,
        metavar=("DX", "DY", "DZ"),
        help="extra shift of the goal fixture relative to the recorded goal, millimetres",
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
    if args.out.suffix != ".npz":
        raise CommandError(f"{args.out}: the output file must end in .npz")
    if args.seed < 0:
        raise CommandError(f"--seed must be >= 0, got {args.seed}")
    from segdmp.sim import TASKS, teach

    if args.task not in TASKS:
        raise CommandError(f"unknown task {args.task!r}; choose one of: {', '.join(TASKS)}")
    import math

    offset = tuple(v / 1000.0 for v in args.goal_offset_mm)
    demo = teach(
        args.task,
        seed=args.seed,
        goal_offset_m=offset,
        goal_yaw_rad=math.radians(args.goal_yaw_deg),
        progress=True,
    )
    demo.save(args.out)
    outcome = demo.metadata["outcome"]
    state = "succeeded" if outcome["success"] else f"failed ({outcome['failure']})"
    print(
        f"{args.out}: {demo.n_samples} samples, {demo.duration_s:.1f} s, task {args.task}, "
        f"seed {args.seed}; the demonstration {state}"
    )
    return 0 if outcome["success"] else 1


def run_replay(args: argparse.Namespace) -> int:
    from segdmp.cli import CommandError
    from segdmp.data import Demonstration, DemonstrationError

    try:
        demo = Demonstration.load(args.demo)
    except DemonstrationError as err:
        raise CommandError(str(err)) from err
    from segdmp.sim import TASKS, replay

    task = demo.metadata.get("task")
    if task not in TASKS:
        raise CommandError(
            f"{args.demo}: metadata 'task' is {task!r}, not a task of the cell ({', '.join(TASKS)})"
        )
    offset = None
    if args.goal_offset_mm is not None:
        recorded = demo.metadata.get("goal_offset_m", [0.0, 0.0, 0.0])
        offset = [r + v / 1000.0 for r, v in zip(recorded, args.goal_offset_mm, strict=True)]
    try:
        outcome = replay(demo, goal_offset_m=offset)
    except ValueError as err:
        raise CommandError(f"{args.demo}: {err}") from err
    summary = outcome.to_dict()
    if args.json:
        print(json.dumps(summary, sort_keys=True))
    else:
        state = "success" if outcome.success else f"failure: {outcome.failure}"
        print(f"{args.demo}: {state}; peak contact force {outcome.peak_force_N:.1f} N")
    return 0 if outcome.success else 1
