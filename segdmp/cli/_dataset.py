"""``segdmp dataset generate|verify|describe``: make a split, check its files, print its facts.

The commands know no dataset by name: splits, sizes and folders come from the recipe
(:mod:`segdmp.datasets`).
"""

from __future__ import annotations

import argparse

from segdmp.cli._arguments import integer_in
from segdmp.cli._cluster import add_cluster_arguments
from segdmp.cli._progress import add_progress_arguments, wants_progress

_GENERATORS = ("sim", "synthetic")
_MAX_SEED = 2**63 - 1

EXIT_SAME_BYTES = 0
EXIT_DIFFERENT = 1
EXIT_WITHIN_TOLERANCE = 3

_VERIFY_EPILOG = """\
Per split, verify reports one of:
  same bytes            every file has the sha256 the manifest lists
  same demonstrations within tolerance (other environment)
                        some files have other bytes, but each such demonstration has the
                        listed task, length, insertions and outcome within tolerance (the
                        files were made on another machine or with other package versions)
  different             a demonstration differs beyond tolerance, or a file is damaged
  missing files         a listed file is absent
  not on disk           every file is absent: a split published as checksums only; the
                        line gives the command that regenerates it
and, for each file that is not the same bytes, which file and why.

exit status:
  0  every split checked is the same bytes (splits not on disk do not count)
  3  same demonstrations within tolerance, none different or missing
  1  a file is different, damaged or missing
  2  bad usage: unknown dataset or split, no manifest
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("dataset", help="generate or verify demonstration datasets")
    actions = parser.add_subparsers(dest="dataset_command", metavar="ACTION", required=True)

    gen = actions.add_parser(
        "generate",
        help="generate a split (resumable, deterministic, on Dask workers)",
        description="Generate demonstrations 0..N-1 of a split into OUT with a manifest.\n"
        "Files already on disk and verified are skipped; files that do not verify are made\n"
        "again and replaced. Ctrl-C or SIGTERM leaves only complete files, and the next run\n"
        "resumes. The kit's own datasets/ folder is written only with --into-kit (or when\n"
        "--out names it); a manifest already there is the published record and is kept.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="exit status:\n"
        "  0  done (in a folder with a published manifest: the same bytes)\n"
        "  3  the files differ from the published manifest, within tolerance\n"
        "  1  they differ beyond it\n"
        "  2  bad usage, an unwritable --out, no scheduler at --scheduler",
    )
    gen.add_argument("name", help="dataset name, e.g. insertion-v1 or pick-place-v1")
    gen.add_argument("--split", default=None, help="split to make (default: the only one, if one)")
    gen.add_argument(
        "--n",
        type=integer_in(1, _max_demonstrations(), "--n"),
        default=None,
        help="demonstrations (default: the split's published size)",
    )
    gen.add_argument(
        "--seed", type=integer_in(0, _MAX_SEED, "--seed"), default=0, help="master seed"
    )
    where = gen.add_mutually_exclusive_group(required=True)
    where.add_argument("--out", default=None, help="dataset folder to write")
    where.add_argument(
        "--into-kit",
        action="store_true",
        help="write into the kit's own datasets/NAME (to regenerate a published split)",
    )
    gen.add_argument(
        "--generator",
        choices=_GENERATORS,
        default="sim",
        help="sim: the simulated cell (default); synthetic: physics-free F/T signals for "
        "trying the pipeline (not with --into-kit)",
    )
    add_cluster_arguments(gen)
    add_progress_arguments(gen)
    gen.set_defaults(func=run_generate)

    ver = actions.add_parser(
        "verify",
        help="compare the files with the manifest: same bytes, within tolerance, different",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=_VERIFY_EPILOG,
    )
    _add_dataset_arguments(ver, "dataset folder")
    add_progress_arguments(ver)
    ver.set_defaults(func=run_verify)

    desc = actions.add_parser(
        "describe",
        help="print the measured facts of a dataset's splits (for its datasheet)",
        description="Sizes, durations, tasks, insertions, teaching outcomes and eq. 15 window "
        "labels of each split, from its manifest and files. A split whose files are not on disk "
        "(published checksums only) reports what its manifest records.",
    )
    _add_dataset_arguments(desc, "dataset or split folder")
    desc.add_argument("--json", action="store_true", help="print JSON (a list, one per split)")
    add_progress_arguments(desc)
    desc.set_defaults(func=run_describe)


def _max_demonstrations() -> int:
    from segdmp.datasets import RECIPES

    return max(recipe.max_demonstrations for recipe in RECIPES.values())


def _add_dataset_arguments(parser, data_help: str) -> None:
    """NAME, repeatable --split and --data, shared by ``verify`` and ``describe``."""
    parser.add_argument("name", help="dataset name, e.g. insertion-v1 or pick-place-v1")
    parser.add_argument("--split", action="append", help="repeatable; default: every split present")
    parser.add_argument("--data", default=None, help=f"{data_help} (default datasets/NAME)")


def _recipe(name: str, splits: list[str] | None = None):
    from segdmp.cli import CommandError
    from segdmp.datasets import get_recipe

    try:
        recipe = get_recipe(name)
    except ValueError as err:
        raise CommandError(str(err)) from err
    for split in splits or []:
        if split not in recipe.split_sizes:
            raise CommandError(
                f"{name} has no split {split!r}; its splits are {sorted(recipe.split_sizes)}"
            )
    return recipe


def run_generate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from segdmp._parallel import ClusterError
    from segdmp._paths import datasets_dir
    from segdmp.cli import CommandError
    from segdmp.datasets import DatasetError, generate, synthetic_teach

    recipe = _recipe(args.name, [args.split] if args.split else None)
    split = args.split
    if split is None:
        if len(recipe.split_sizes) != 1:
            raise CommandError(
                f"{args.name}: --split is required ({', '.join(sorted(recipe.split_sizes))})"
            )
        (split,) = recipe.split_sizes
    if args.n is not None and args.n > recipe.max_demonstrations:
        raise CommandError(
            f"--n must be in [1, {recipe.max_demonstrations}] for {args.name}, got {args.n}"
        )
    out = datasets_dir() / args.name if args.into_kit else Path(args.out)
    teach, generator = None, None
    if args.generator == "synthetic":
        if args.into_kit or _inside(out, datasets_dir()):
            raise CommandError(
                "--generator synthetic writes outside the kit's datasets/: give another --out"
            )
        teach, generator = synthetic_teach, "synthetic"
    try:
        report = generate(
            args.name,
            split,
            out=out,
            n=args.n,
            seed=args.seed,
            jobs=args.jobs,
            scheduler=args.scheduler,
            teach=teach,
            generator=generator,
            progress=wants_progress(args),
        )
    except (DatasetError, ValueError, ClusterError) as err:
        raise CommandError(str(err)) from err
    except ModuleNotFoundError as err:
        raise CommandError(
            f"cannot import the generator ({err}); is segdmp.sim installed?"
        ) from err
    print(
        f"{report.folder}: generated {report.generated}, skipped {report.skipped} already "
        f"verified, in {report.elapsed_s:.1f} s on {report.where}; split digest "
        f"{report.digest[:16]}..."
    )
    if report.generated:
        per_demo = report.seconds_per_demo
        line = f"{per_demo:.2f} s per demonstration"
        full = recipe.split_sizes.get(split, 0)
        if full > report.generated + report.skipped:
            line += f"; the full split ({full}) would take {full * per_demo / 60:.1f} min"
        print(line)
    if not report.differ_from_published:
        return EXIT_SAME_BYTES
    from segdmp.datasets import verify

    print(
        f"{len(report.differ_from_published)} file(s) have other bytes than the published "
        "manifest, which is kept as it is:"
    )
    verified = verify(report.folder, indices=range(report.generated + report.skipped))
    print(verified.summary())
    return _exit_status([verified])


def _inside(path, folder) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
    except ValueError:
        return False
    return True


def _exit_status(reports) -> int:
    from segdmp.datasets import SAME_BYTES

    verdicts = {report.verdict for report in reports if not report.not_on_disk}
    if verdicts <= {SAME_BYTES}:
        return EXIT_SAME_BYTES
    if verdicts <= {SAME_BYTES, "same demonstrations within tolerance (other environment)"}:
        return EXIT_WITHIN_TOLERANCE
    return EXIT_DIFFERENT


def _split_folders(recipe, root, splits: list[str] | None) -> list[tuple[str, object]]:
    """``(split, folder)`` for the splits asked for, or for every split with a manifest."""
    from segdmp.datasets import read_manifest

    if splits:
        return [(split, recipe.split_folder(root, split)) for split in splits]
    if (root / "manifest.json").is_file():  # --data points at one split folder
        try:
            split = read_manifest(root).get("split")
        except ValueError:
            split = None
        if split in recipe.split_sizes and recipe.split_folder(root, split) != root:
            return [(split, root)]
    found = []
    for split in recipe.split_sizes:
        folder = recipe.split_folder(root, split)
        if (folder / "manifest.json").is_file():
            found.append((split, folder))
    if not found and (root / "manifest.json").is_file():
        found.append((None, root))
    return found


def run_verify(args: argparse.Namespace) -> int:
    from pathlib import Path

    from segdmp._paths import datasets_dir
    from segdmp.cli import CommandError
    from segdmp.datasets import DatasetError, read_manifest, verify

    recipe = _recipe(args.name, args.split)
    root = Path(args.data) if args.data else datasets_dir() / args.name
    folders = _split_folders(recipe, root, args.split)
    if not folders:
        raise CommandError(f"{root}: no split with a manifest.json; nothing to verify")
    reports = []
    for split, folder in folders:
        try:
            reference = _published_counterpart(recipe, folder, split)
            report = verify(folder, reference=reference, progress=wants_progress(args))
        except DatasetError as err:
            raise CommandError(str(err)) from err
        reports.append(report)
        if report.not_on_disk:
            print(
                f"{folder}: not on disk (published as checksums only, {len(report.checks)} "
                f"demonstrations); regenerate with `segdmp dataset generate {args.name} "
                f"--split {split} --jobs 2 --into-kit`, then verify again"
            )
            continue
        print(report.summary())
        if reference is not None:
            ours = read_manifest(folder)["digest"]
            same = ours == report.digest
            print(
                f"  its own manifest: digest {ours[:16]}... "
                f"({'the same as' if same else 'other than'} the published one)"
            )
    return _exit_status(reports)


def _published_counterpart(recipe, folder, split):
    """The kit's published split folder, when ``folder`` is a regeneration of it elsewhere
    (same dataset, split, seed, generator and recipe); else None."""
    from segdmp._paths import datasets_dir
    from segdmp.datasets import read_manifest

    if split is None:
        return None
    published = recipe.split_folder(datasets_dir() / recipe.name, split)
    if not (published / "manifest.json").is_file():
        return None
    if published.resolve() == folder.resolve():
        return None
    ours, theirs = read_manifest(folder), read_manifest(published)
    keys = ("dataset", "split", "seed", "generator", "recipe_digest")
    if any(ours.get(key) != theirs.get(key) for key in keys):
        return None
    return published


def run_describe(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from segdmp._paths import datasets_dir
    from segdmp.cli import CommandError
    from segdmp.data import DemonstrationError
    from segdmp.datasets import DatasetError, describe_split
    from segdmp.datasets._describe import format_split_description

    recipe = _recipe(args.name, args.split)
    root = Path(args.data) if args.data else datasets_dir() / args.name
    folders = [folder for _, folder in _split_folders(recipe, root, args.split)]
    if not folders:
        raise CommandError(f"{root}: no split with a manifest.json; nothing to describe")
    descriptions = []
    for folder in folders:
        try:
            descriptions.append(describe_split(folder, progress=wants_progress(args)))
        except (DatasetError, DemonstrationError) as err:
            raise CommandError(str(err)) from err
    if args.json:
        print(json.dumps(descriptions, indent=1))
    else:
        print("\n\n".join(format_split_description(d) for d in descriptions))
    return 0
