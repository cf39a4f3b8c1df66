"""``segdmp cnn train|evaluate``: the insertion-detection CNN on a generated dataset."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("cnn", help="train or evaluate the insertion-detection CNN")
    actions = parser.add_subparsers(dest="cnn_command", metavar="ACTION", required=True)

    train = actions.add_parser(
        "train",
        help="train on the train split, early-stop on val, save weights + JSON",
        description="Train the CNN on DATASET's train split with early stopping on its val "
        "split; also fit the force-threshold baseline on the same data. Writes OUT (.pt) and "
        "the JSON beside it.",
    )
    train.add_argument("--dataset", default="insertion-v1")
    train.add_argument("--data", default=None, help="dataset folder (default datasets/DATASET)")
    train.add_argument("--out", default=None, help="weights file (default assets/cnn/DATASET.pt)")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--threads", type=int, default=None, help="torch threads (default: torch's)")
    train.add_argument(
        "--max-minutes", type=float, default=None, help="time budget (default: TrainingConfig's)"
    )
    train.add_argument("--max-epochs", type=int, default=None)
    train.add_argument("--steps-per-epoch", type=int, default=None)
    train.add_argument("--patience", type=int, default=None)
    train.add_argument("--no-progress", action="store_true")
    train.set_defaults(func=run_train)

    ev = actions.add_parser(
        "evaluate",
        help="Table I on a split: recall, precision, IoU, timing errors, baseline",
    )
    ev.add_argument("--dataset", default="insertion-v1")
    ev.add_argument("--split", default="test", choices=("train", "val", "test"))
    ev.add_argument("--data", default=None, help="a dataset or split folder (generated)")
    ev.add_argument("--weights", default=None, help="weights file (default: the shipped one)")
    ev.add_argument("--threads", type=int, default=None)
    ev.add_argument("--json", action="store_true", help="print JSON instead of the table")
    ev.set_defaults(func=run_evaluate)


def _load_split(dataset: str, split: str, data: str | None):
    """The split's files (read one at a time when iterated) and its manifest."""
    from segdmp.cli import CommandError
    from segdmp.datasets import DatasetError, SplitFiles, resolve_split_folder

    try:
        files = SplitFiles(resolve_split_folder(dataset, split, data))
    except DatasetError as err:
        raise CommandError(str(err)) from err
    return files, files.manifest


def run_train(args: argparse.Namespace) -> int:
    from segdmp.cli import CommandError
    from segdmp.data import DemonstrationError

    try:
        return _train(args)
    except DemonstrationError as err:
        raise CommandError(str(err)) from err


def _score_split(model, baseline, demos, progress: bool, label: str):
    """CNN and baseline scores on a split, reading each demonstration once."""
    from segdmp.cli import CommandError
    from segdmp.cnn import detect_insertions, score_detections

    truth, cnn_segments, baseline_segments = [], [], []
    iterator = demos
    if progress:
        from tqdm.auto import tqdm

        iterator = tqdm(demos, desc=f"evaluate {label}", unit="demo", leave=False)
    for demo in iterator:
        if demo.insertion_intervals is None:
            raise CommandError(f"{demo.source}: no ground-truth 'insertion_intervals'")
        truth.append(demo.insertion_intervals)
        cnn_segments.append(detect_insertions(model, demo).segments)
        if baseline is not None:
            baseline_segments.append(baseline.detect(demo))
    cnn_scores = score_detections(cnn_segments, truth)
    baseline_scores = score_detections(baseline_segments, truth) if baseline else None
    return cnn_scores, baseline_scores


def _train(args: argparse.Namespace) -> int:
    import dataclasses
    from pathlib import Path

    from segdmp.cli import CommandError
    from segdmp.cnn import (
        TrainingConfig,
        default_weights_path,
        fit_force_threshold,
        save_detector,
        train_detector,
    )
    from segdmp.datasets import DatasetError, SplitFiles, resolve_split_folder

    train_demos, train_manifest = _load_split(args.dataset, "train", args.data)
    val_demos, val_manifest = _load_split(args.dataset, "val", args.data)
    if train_manifest["split"] != "train" or val_manifest["split"] != "val":
        raise CommandError(
            f"--data {args.data}: give a dataset folder holding train/ and val/ splits "
            f"(found splits {train_manifest['split']!r} and {val_manifest['split']!r})"
        )
    overrides = {
        key: value
        for key, value in (
            ("max_epochs", args.max_epochs),
            ("steps_per_epoch", args.steps_per_epoch),
            ("patience", args.patience),
            ("max_minutes", args.max_minutes),
        )
        if value is not None
    }
    config = TrainingConfig(seed=args.seed, threads=args.threads, **overrides)
    result = train_detector(train_demos, val_demos, config, progress=not args.no_progress)
    baseline = fit_force_threshold(train_demos)
    progress = not args.no_progress
    splits = {"train": (None, train_manifest), "val": (val_demos, val_manifest)}
    try:
        test_folder = resolve_split_folder(args.dataset, "test", args.data)
    except DatasetError:
        test_folder = None
    if (
        test_folder is not None
        and (test_folder / "manifest.json").is_file()
        and test_folder.name == "test"
    ):
        # scored once after training for the record, never used to select anything
        test_demos = SplitFiles(test_folder)
        splits["test"] = (test_demos, test_demos.manifest)
    metrics, baseline_metrics = {}, {}
    for split, (demos, _) in splits.items():
        if demos is None:
            continue
        cnn_scores, baseline_scores = _score_split(result.model, baseline, demos, progress, split)
        metrics[split] = cnn_scores.to_dict()
        baseline_metrics[split] = baseline_scores.to_dict()
    manifests = {split: manifest for split, (_, manifest) in splits.items()}
    info = {
        "dataset": args.dataset,
        "seed": args.seed,
        "training_config": config.to_dict(),
        "training_data": {
            split: {
                "digest": manifest["digest"],
                "n_demonstrations": len(manifest["files"]),
                "generator": manifest["generator"],
                "seed": manifest["seed"],
            }
            for split, manifest in manifests.items()
        },
        "best_epoch": result.best_epoch,
        "stopped_because": result.stopped_because,
        "training_s": round(result.elapsed_s, 1),
        "history": result.history,
        "metrics": metrics,
        "baseline": {"detector": dataclasses.asdict(baseline), "metrics": baseline_metrics},
    }
    out = Path(args.out) if args.out else default_weights_path(args.dataset)
    save_detector(out, result.model, info)
    print(result.val_scores.table(f"CNN (validation, epoch {result.best_epoch})"))
    if "test" in metrics:
        print(f"test: recall {metrics['test']['recall']}, precision {metrics['test']['precision']}")
    print(f"trained in {result.elapsed_s / 60:.1f} min ({result.stopped_because}); wrote {out}")
    return 0


def run_evaluate(args: argparse.Namespace) -> int:
    from segdmp.cli import CommandError
    from segdmp.data import DemonstrationError

    try:
        return _evaluate(args)
    except DemonstrationError as err:
        raise CommandError(str(err)) from err


def _evaluate(args: argparse.Namespace) -> int:
    import json

    import torch

    from segdmp.cli import CommandError
    from segdmp.cnn import ForceThresholdDetector, WeightsError, load_detector

    if args.threads is not None:
        torch.set_num_threads(args.threads)
    try:
        model, meta = load_detector(args.weights)
    except WeightsError as err:
        raise CommandError(str(err)) from err
    demos, manifest = _load_split(args.dataset, args.split, args.data)
    baseline_info = meta.get("info", {}).get("baseline", {}).get("detector")
    baseline = ForceThresholdDetector(**baseline_info) if baseline_info else None
    scores, baseline_scores = _score_split(model, baseline, demos, not args.json, args.split)
    if args.json:
        out = dict(scores.to_dict(), split=args.split, split_digest=manifest["digest"])
        if baseline_scores is not None:
            out["baseline"] = dict(baseline_scores.to_dict(), detector=baseline_info)
        print(json.dumps(out, indent=1, sort_keys=True))
    else:
        print(scores.table(f"CNN ({args.split})"))
        if baseline_scores is not None:
            print()
            print(baseline_scores.table(f"force threshold baseline ({args.split})"))
    return 0
