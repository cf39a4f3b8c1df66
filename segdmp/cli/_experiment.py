"""``segdmp pipeline``, ``segdmp experiment generalization`` and ``segdmp experiment table2``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from segdmp.cli import CommandError
from segdmp.cli._arguments import (
    add_force_argument,
    check_output_folder,
    float_in,
    integer_in,
)
from segdmp.cli._cluster import add_cluster_arguments
from segdmp.cli._progress import add_progress_arguments, wants_progress
from segdmp.segment import APPROACH_RULES

# The cell's bench: targets further than this leave the area it models (metres in the API).
_MAX_OFFSET_MM = 50.0
_MAX_YAW_DEG = 45.0
_MAX_SEED = 2**31 - 1
_MAX_DEMONSTRATIONS = 1000
TABLE2_METHODS = (
    "regular",
    "segmented",
    "segmented+search",
    "segmented-height",
    "segmented-height+search",
)
"""The methods ``segdmp experiment table2`` compares unless ``--methods`` says otherwise."""


def register(subparsers: argparse._SubParsersAction) -> None:
    pipeline = subparsers.add_parser(
        "pipeline",
        help="teach, detect, segment, learn, generalize, execute and report (the paper's method)",
    )
    pipeline.add_argument("--task", default="usb", help="an insertion task (default: usb)")
    pipeline.add_argument(
        "--offset-mm",
        nargs=2,
        type=float_in(-_MAX_OFFSET_MM, _MAX_OFFSET_MM, "--offset-mm", "mm"),
        default=(10.0, 0.0),
        metavar=("DX", "DY"),
        help="move the insertion target by DX, DY millimetres in the base frame",
    )
    pipeline.add_argument(
        "--yaw-deg",
        type=float_in(-_MAX_YAW_DEG, _MAX_YAW_DEG, "--yaw-deg", "degrees"),
        default=0.0,
        help=f"turn the target about z, within +-{_MAX_YAW_DEG:g} degrees",
    )
    pipeline.add_argument(
        "--seed", type=integer_in(0, _MAX_SEED, "--seed"), default=0, help="the demonstrator's seed"
    )
    pipeline.add_argument(
        "--detector",
        default="cnn",
        choices=("cnn", "threshold", "ground-truth"),
        help="how the insertion is found (default: the shipped CNN)",
    )
    pipeline.add_argument("--weights", help="CNN weights (default: assets/cnn/insertion-v1.pt)")
    pipeline.add_argument(
        "--approach-rule",
        default="path",
        choices=APPROACH_RULES,
        help="the approach point: 50 mm of path back from the insertion's end (the paper's, "
        "default) or 50 mm above it (the paper's alternative)",
    )
    pipeline.add_argument(
        "--no-speed-factors", action="store_true", help="replay every phase at demo speed"
    )
    pipeline.add_argument(
        "--no-force-control",
        action="store_true",
        help="replay the insertion stiffly, without the force P-controller (eqs. 13-14)",
    )
    pipeline.add_argument(
        "--out",
        default=None,
        help="report folder (default build/pipeline); its report files are replaced only "
        "with --force",
    )
    add_force_argument(pipeline, "the report files in --out")
    pipeline.add_argument("--no-render", action="store_true", help="skip the meshcat page")
    pipeline.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_progress_arguments(pipeline)
    pipeline.set_defaults(func=run_pipeline_command)

    experiment = subparsers.add_parser("experiment", help="the paper's experiments in the cell")
    which = experiment.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    general = which.add_parser(
        "generalization",
        help="Experiment 2 / Fig. 7: regular vs segmented DMPs as the USB target moves",
    )
    general.add_argument("--task", default="usb")
    general.add_argument("--seed", type=integer_in(0, _MAX_SEED, "--seed"), default=0)
    general.add_argument(
        "--offsets-mm",
        type=float_in(-_MAX_OFFSET_MM, _MAX_OFFSET_MM, "--offsets-mm", "mm"),
        nargs="+",
        default=None,
        help=f"offsets along each axis, within +-{_MAX_OFFSET_MM:g} mm (default: 0 +-5 +-10 +-15)",
    )
    general.add_argument("--axes", nargs="+", default=["x", "y"], choices=("x", "y"))
    general.add_argument(
        "--no-force-control",
        action="store_true",
        help="replay the insertion stiffly, without the force P-controller (eqs. 13-14)",
    )
    general.add_argument(
        "--out",
        default=None,
        help="folder for generalization.json and fig7.png (default build/generalization); "
        "they are replaced only with --force",
    )
    add_force_argument(general, "generalization.json and fig7.png in --out")
    general.add_argument(
        "--json",
        action="store_true",
        help="print the report (settings, environment, records) as JSON",
    )
    add_cluster_arguments(general)
    add_progress_arguments(general)
    general.set_defaults(func=run_generalization_command)

    table2 = which.add_parser(
        "table2",
        help="Table II: success rates of regular and segmented DMPs (and segmented with a "
        "search) at the original goal, a new position, a new position and yaw, and that "
        "last target with a compliant grasp",
    )
    table2.add_argument(
        "--tasks",
        nargs="+",
        default=None,
        metavar="TASK",
        help="insertion tasks (default: usb usb-b pipe ring square-peg)",
    )
    table2.add_argument(
        "--n",
        type=integer_in(1, _MAX_DEMONSTRATIONS, "--n"),
        default=2,
        help="demonstrators per task (default 2, quick; 20 for the real table)",
    )
    table2.add_argument(
        "--seed", type=integer_in(0, _MAX_SEED, "--seed"), default=0, help="the master seed"
    )
    table2.add_argument(
        "--methods",
        nargs="+",
        default=None,
        metavar="METHOD",
        help=f"methods to compare (default: {' '.join(TABLE2_METHODS)}); segmented+search "
        "runs force control and a spiral search from the insertion approach on; the "
        "-height methods take the approach point 50 mm above the insertion end instead of "
        "50 mm back along the path",
    )
    table2.add_argument(
        "--out",
        default=None,
        help="folder for table2.json and demonstrations/ (default build/table2); a rerun "
        "reuses the demonstration files there made with the same settings and rewrites "
        "table2.json from them; a method or a condition added to a finished run is the only "
        "work done",
    )
    add_force_argument(
        table2, "table2.json and the demonstration files in --out, recomputing every one,"
    )
    table2.add_argument(
        "--json",
        action="store_true",
        help="print the report (settings, environment, summary, records) as JSON",
    )
    add_cluster_arguments(table2)
    add_progress_arguments(table2)
    table2.set_defaults(func=run_table2_command)


def _parse_task(task: str) -> None:
    from segdmp import sim

    if task not in sim.TASKS:
        raise CommandError(f"--task {task!r} is not one of {', '.join(sim.TASKS)}")
    if not sim.workpiece(task).insertion:
        raise CommandError(f"--task {task!r} has no insertion; use an insertion workpiece")


def run_pipeline_command(args: argparse.Namespace) -> int:
    import numpy as np
    from tqdm import tqdm

    from segdmp.experiments import DEFAULT_SPEED_FACTORS, PIPELINE_FILES, run_pipeline

    _parse_task(args.task)
    out = check_output_folder(
        args.out or "build/pipeline", PIPELINE_FILES, force=args.force, default=args.out is None
    )
    stages = ["teach", "detect", "segment", "learn", "execute", "report"]
    with tqdm(
        total=len(stages),
        desc="pipeline",
        unit="stage",
        file=sys.stderr,
        disable=not wants_progress(args),
    ) as bar:

        def progress(name: str) -> None:
            if bar.n or name != "teach":
                bar.update(1)
            bar.set_postfix_str(name)

        result = run_pipeline(
            task=args.task,
            offset_m=(args.offset_mm[0] / 1000.0, args.offset_mm[1] / 1000.0, 0.0),
            yaw_rad=float(np.radians(args.yaw_deg)),
            seed=args.seed,
            detector=args.detector,
            weights=args.weights,
            speed_factors=None if args.no_speed_factors else DEFAULT_SPEED_FACTORS,
            force_control=not args.no_force_control,
            approach_rule=args.approach_rule,
            out_dir=out,
            render=not args.no_render,
            progress=progress,
        )
        bar.update(bar.total - bar.n)
    summary = result.summary()
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        verdict = "success" if summary["success"] else f"failure: {summary['failure']}"
        print(f"{args.task}, target moved {summary['offset_mm'][:2]} mm: {verdict}")
        for name, phase in summary["phases"].items():
            print(f"  {name:<20} samples [{phase['start']}, {phase['stop']})")
        print(f"  peak contact force {summary['peak_force_N']:.1f} N")
        print(f"  report in {out / 'summary.json'}")
    return 0


def run_generalization_command(args: argparse.Namespace) -> int:
    from segdmp._atomic import atomic_write_text
    from segdmp._parallel import ClusterError
    from segdmp.experiments import (
        DEFAULT_OFFSETS_MM,
        format_records,
        generalization_report,
        plot_generalization,
        run_generalization,
    )

    _parse_task(args.task)
    out = check_output_folder(
        args.out or "build/generalization",
        ("generalization.json", "fig7.png"),
        force=args.force,
        default=args.out is None,
    )
    offsets = tuple(args.offsets_mm) if args.offsets_mm else DEFAULT_OFFSETS_MM
    try:
        demo, records = run_generalization(
            task=args.task,
            seed=args.seed,
            offsets_mm=offsets,
            axes=tuple(args.axes),
            progress=wants_progress(args),
            jobs=args.jobs,
            scheduler=args.scheduler,
            force_control=not args.no_force_control,
        )
    except ClusterError as err:
        raise CommandError(str(err)) from err
    report = generalization_report(
        records, task=args.task, seed=args.seed, force_control=not args.no_force_control
    )
    atomic_write_text(out / "generalization.json", json.dumps(report, indent=2) + "\n")
    plot_generalization(demo, records, out / "fig7.png")
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(format_records(records))
        print(f"wrote {out / 'generalization.json'} and {out / 'fig7.png'}")
    return 0


def run_table2_command(args: argparse.Namespace) -> int:
    from segdmp import sim
    from segdmp._atomic import atomic_write_text, check_writable_folder
    from segdmp._parallel import ClusterError
    from segdmp.cli._arguments import _refuse_kit_folder
    from segdmp.experiments import Table2FileError, format_table2, run_table2, table2_report

    insertion = [t for t in sim.TASKS if sim.workpiece(t).insertion]
    tasks = list(dict.fromkeys(args.tasks)) if args.tasks else insertion
    for task in tasks:
        if task not in insertion:
            raise CommandError(
                f"--tasks: {task!r} is not an insertion task; use {', '.join(insertion)}"
            )
    out = Path(args.out or "build/table2")
    if args.out is None:
        _refuse_kit_folder(out, "--out")
    try:
        check_writable_folder(out)
    except ValueError as err:
        raise CommandError(f"--out {err}") from None
    from segdmp.experiments import METHODS

    methods = tuple(dict.fromkeys(args.methods)) if args.methods else TABLE2_METHODS
    for method in methods:
        if method not in METHODS:
            raise CommandError(f"--methods: {method!r} is unknown; use {', '.join(METHODS)}")
    if not args.force:
        _check_same_table2(out / "table2.json", tasks, args.n, args.seed, methods)
    try:
        demonstrations = run_table2(
            tasks=tasks,
            n_demonstrations=args.n,
            seed=args.seed,
            methods=methods,
            out_dir=out,
            jobs=args.jobs,
            scheduler=args.scheduler,
            progress=wants_progress(args),
            resume=not args.force,
        )
    except ClusterError as err:
        raise CommandError(str(err)) from err
    except Table2FileError as err:
        raise CommandError(str(err)) from err
    # the options that change the results; --out, --jobs, --scheduler and --json do not
    command = " ".join(
        [
            "segdmp experiment table2 --tasks",
            *tasks,
            f"--n {args.n} --seed {args.seed} --methods",
            *methods,
        ]
    )
    report = table2_report(
        demonstrations,
        tasks=tasks,
        n_demonstrations=args.n,
        seed=args.seed,
        methods=methods,
        command=command,
    )
    atomic_write_text(out / "table2.json", json.dumps(report, indent=2) + "\n")
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(format_table2(report["summary"]))
        print(
            f"wrote {out / 'table2.json'} and {len(demonstrations)} files in "
            f"{out / 'demonstrations'}"
        )
    return 0


def _check_same_table2(path: Path, tasks, n: int, seed: int, methods) -> None:
    """Refuse to replace a ``table2.json`` of other settings (the same settings: a resume)."""
    if not path.exists():
        return
    try:
        stored = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        stored = None
    wanted = {"tasks": list(tasks), "n_demonstrations": n, "seed": seed}
    if (
        not isinstance(stored, dict)
        or any(stored.get(k) != v for k, v in wanted.items())
        or not isinstance(stored.get("methods"), list)
        or not set(stored["methods"]) <= set(methods)  # a method added: only it runs
    ):
        raise CommandError(
            f"--out {path.parent}: already holds a table2.json of other settings; pass --force "
            "to replace it, or give another --out"
        )
