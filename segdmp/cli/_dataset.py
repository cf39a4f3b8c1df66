"""``segdmp dataset generate|verify|describe``: make a split, check its files, print its facts."""

from __future__ import annotations

import argparse

_GENERATORS = ("sim", "synthetic")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("dataset", help="generate or verify demonstration datasets")
    actions = parser.add_subparsers(dest="dataset_command", metavar="ACTION", required=True)

    gen = actions.add_parser(
        "generate",
        help="generate a split (resumable, parallel, deterministic)",
        description="Generate demonstrations 0..N-1 of a split into OUT/SPLIT/ with a manifest. "
        "Files already on disk and verified are skipped; Ctrl-C leaves only complete files.",
    )
    gen.add_argument("name", help="dataset name, e.g. insertion-v1")
    gen.add_argument(
        "--split", default=None, choices=("train", "val", "test"), help="(not for pick-place-v1)"
    )
    gen.add_argument("--n", type=int, default=None, help="demonstrations (default: recipe size)")
    gen.add_argument("--seed", type=int, default=0, help="master seed (default 0)")
    gen.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    gen.add_argument("--out", default=None, help="dataset folder (default datasets/NAME)")
    gen.add_argument(
        "--generator",
        choices=_GENERATORS,
        default="sim",
        help="sim: the simulated cell (default); synthetic: physics-free F/T signals for "
        "trying the pipeline (needs --out)",
    )
    gen.add_argument("--no-progress", action="store_true", help="no progress bar")
    gen.set_defaults(func=run_generate)

    ver = actions.add_parser("verify", help="recompute every file's sha256 against the manifest")
    _add_dataset_arguments(ver, "dataset name, e.g. insertion-v1", "", "dataset folder")
    ver.set_defaults(func=run_verify)

    desc = actions.add_parser(
        "describe",
        help="print the measured facts of a dataset's splits (for its datasheet)",
        description="Sizes, durations, tasks, insertions, teaching outcomes and eq. 15 window "
        "labels of each split, from its manifest and files. A split whose files are not on disk "
        "(published checksums only) reports what its manifest records. pick-place-v1 is one "
        "folder, described as its single split 'all'.",
    )
    _add_dataset_arguments(
        desc,
        "dataset name, e.g. insertion-v1 or pick-place-v1",
        " (not for pick-place-v1)",
        "dataset or split folder",
    )
    desc.add_argument("--json", action="store_true", help="print JSON (a list, one per split)")
    desc.add_argument("--no-progress", action="store_true", help="no progress bar")
    desc.set_defaults(func=run_describe)


def _add_dataset_arguments(parser, name_help: str, split_note: str, data_help: str) -> None:
    """NAME, repeatable --split and --data, shared by ``verify`` and ``describe``."""
    parser.add_argument("name", help=name_help)
    parser.add_argument(
        "--split",
        action="append",
        choices=("train", "val", "test"),
        help=f"repeatable; default: every split present{split_note}",
    )
    parser.add_argument("--data", default=None, help=f"{data_help} (default datasets/NAME)")


def run_generate(args: argparse.Namespace) -> int:
    from segdmp.cli import CommandError
    from segdmp.datasets import INSERTION_V1, DatasetError, generate, get_recipe, synthetic_teach

    if args.name == "pick-place-v1":
        return _generate_pick_place(args)
    try:
        recipe = get_recipe(args.name)
    except ValueError as err:
        raise CommandError(str(err)) from err
    if args.split is None:
        raise CommandError(f"{args.name}: --split is required (train, val or test)")
    teach, generator = None, None
    if args.generator == "synthetic":
        if args.out is None:
            raise CommandError(
                "--generator synthetic needs --out: synthetic data must not land in datasets/"
            )
        teach, generator = synthetic_teach, "synthetic"
    try:
        report = generate(
            args.name,
            args.split,
            n=args.n,
            seed=args.seed,
            out=args.out,
            jobs=args.jobs,
            teach=teach,
            generator=generator,
            progress=not args.no_progress,
        )
    except (DatasetError, ValueError) as err:
        raise CommandError(str(err)) from err
    except ModuleNotFoundError as err:
        raise CommandError(
            f"cannot import the generator ({err}); is segdmp.sim installed?"
        ) from err
    print(
        f"{report.folder}: generated {report.generated}, skipped {report.skipped} already "
        f"verified, in {report.elapsed_s:.1f} s; split digest {report.digest[:16]}..."
    )
    if report.generated:
        full = recipe.split("train").n_demonstrations if recipe is INSERTION_V1 else None
        per_demo = report.seconds_per_demo
        line = f"{per_demo:.2f} s per demonstration with --jobs {args.jobs}"
        if full:
            line += f"; the full train split ({full}) would take {full * per_demo / 60:.1f} min"
        print(line)
    return 0


def _generate_pick_place(args: argparse.Namespace) -> int:
    """``pick-place-v1``: one folder of 11 demonstrations (segdmp.datasets._pick_place)."""
    from pathlib import Path

    from segdmp._paths import datasets_dir
    from segdmp.cli import CommandError
    from segdmp.datasets import DatasetError, generate_pick_place_v1

    if args.split is not None or args.n is not None or args.generator != "sim":
        raise CommandError(
            "pick-place-v1 is one folder of 11 simulated demonstrations: "
            "--split, --n and --generator do not apply"
        )
    out = Path(args.out) if args.out else datasets_dir() / "pick-place-v1"
    try:
        report = generate_pick_place_v1(
            out, seed=args.seed, jobs=args.jobs, progress=not args.no_progress
        )
    except (DatasetError, ValueError) as err:
        raise CommandError(str(err)) from err
    print(
        f"{report.folder}: generated {report.generated}, skipped {report.skipped} already "
        f"verified, in {report.elapsed_s:.1f} s; digest {report.digest[:16]}..."
    )
    return 0


def run_verify(args: argparse.Namespace) -> int:
    from pathlib import Path

    from segdmp._paths import datasets_dir
    from segdmp.cli import CommandError
    from segdmp.datasets import DatasetError, get_recipe, verify

    if args.name == "pick-place-v1":
        return _verify_pick_place(args)
    try:
        recipe = get_recipe(args.name)
    except ValueError as err:
        raise CommandError(str(err)) from err
    root = Path(args.data) if args.data else datasets_dir() / args.name
    splits = args.split or [s for s in recipe.splits if (root / s / "manifest.json").is_file()]
    if not splits:
        raise CommandError(f"{root}: no split with a manifest.json; nothing to verify")
    failed = False
    for split in splits:
        try:
            report = verify(root / split, progress=False)
        except DatasetError as err:
            raise CommandError(str(err)) from err
        if report.checked and len(report.missing) == report.checked and not report.unlisted:
            # A published manifest without its files: the split is not shipped in git (too
            # large); regenerating it and verifying again proves the files are the published ones.
            print(
                f"{root / split}: not on disk (published checksums only, {report.checked} files); "
                f"regenerate with `segdmp dataset generate {args.name} --split {split} --jobs 2`"
                " and verify again"
            )
            continue
        print(report.summary())
        failed |= not report.ok
        published = datasets_dir() / args.name / split
        if args.data and published.resolve() != (root / split).resolve():
            failed |= not _same_as_published(root / split, published)
    return 1 if failed else 0


def _same_as_published(folder, published) -> bool:
    """A regeneration of a published split elsewhere (``--data``; same seed, generator and
    recipe) is checked against the published manifest too: its own manifest only says the
    files are the ones it lists. Other splits (another seed, synthetic data) are not."""
    from segdmp.datasets import read_manifest

    if not (published / "manifest.json").is_file():
        return True
    ours, theirs = read_manifest(folder), read_manifest(published)
    keys = ("dataset", "split", "seed", "generator", "recipe_digest")
    if any(ours.get(key) != theirs.get(key) for key in keys):
        return True
    if ours["digest"] == theirs["digest"]:
        print(f"  same as the published split {published} (digest {theirs['digest'][:16]}...)")
        return True
    print(
        f"  DIFFERS from the published split {published}: digest {ours['digest'][:16]}... "
        f"vs {theirs['digest'][:16]}..."
    )
    return False


def _verify_pick_place(args: argparse.Namespace) -> int:
    """``pick-place-v1`` has its own single-folder manifest (segdmp.datasets._pick_place)."""
    from pathlib import Path

    from segdmp._paths import datasets_dir
    from segdmp.cli import CommandError
    from segdmp.datasets import DatasetError
    from segdmp.datasets._pick_place import verify_pick_place_v1

    folder = Path(args.data) if args.data else datasets_dir() / args.name
    try:
        problems = verify_pick_place_v1(folder)
    except DatasetError as err:
        raise CommandError(str(err)) from err
    for problem in problems:
        print(f"  {problem}")
    print(f"{folder}: {'OK' if not problems else 'FAILED'} ({len(problems)} problems)")
    return 1 if problems else 0


def run_describe(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from segdmp._paths import datasets_dir
    from segdmp.cli import CommandError
    from segdmp.data import DemonstrationError
    from segdmp.datasets import DatasetError, describe_split, get_recipe
    from segdmp.datasets._describe import format_split_description

    root = Path(args.data) if args.data else datasets_dir() / args.name
    if args.name == "pick-place-v1":
        if args.split:
            raise CommandError("pick-place-v1 is one folder of 11 demonstrations: no --split")
        folders = [root]
    else:
        try:
            recipe = get_recipe(args.name)
        except ValueError as err:
            raise CommandError(str(err)) from err
        if args.split:
            folders = [root / split for split in args.split]
        elif (root / "manifest.json").is_file():  # --data points at one split folder
            folders = [root]
        else:
            folders = [root / s for s in recipe.splits if (root / s / "manifest.json").is_file()]
        if not folders:
            raise CommandError(f"{root}: no split with a manifest.json; nothing to describe")
    descriptions = []
    for folder in folders:
        try:
            descriptions.append(describe_split(folder, progress=not args.no_progress))
        except (DatasetError, DemonstrationError) as err:
            raise CommandError(str(err)) from err
    if args.json:
        print(json.dumps(descriptions, indent=1))
    else:
        print("\n\n".join(format_split_description(d) for d in descriptions))
    return 0
