"""``segdmp compare DIR``: the course report's analysis of a folder of demonstrations.

Reads every pose-log CSV (:func:`segdmp.io.read_pose_log`) or demonstration file (``.npz``) in
DIR and prints :func:`segdmp.compare.analyse_demonstrations`: segments, DMP reproduction
errors on one time base, the DTW comparison of every pair as its rank within the set (1 the
most similar pair of this set, not "identical") beside the normalised distances in mm, and
complete vs piecewise GMM/GMR models. ``--json`` prints one JSON object (with the report's
min-max scaled ``dtw_similarity`` and the ranks ``dtw_pair_rank``); progress goes to stderr.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from segdmp.cli._arguments import integer_in
from segdmp.cli._progress import add_progress_arguments, wants_progress

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    from segdmp.compare._analysis import (
        MAX_DMP_KERNELS,
        MAX_DTW_POINTS,
        MAX_GMM_COMPONENTS,
        MAX_SEED,
        MIN_DMP_KERNELS,
        SEGMENTATION_RULES,
    )

    parser = subparsers.add_parser(
        "compare",
        help="segment, DTW-compare and GMM/GMR-model a folder of pose logs or demonstrations",
        description=__doc__.split("\n\n")[1],
    )
    parser.add_argument("dir", type=Path, help="folder of *.csv pose logs or *.npz demonstrations")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object")
    parser.add_argument(
        "--segment-by",
        choices=SEGMENTATION_RULES,
        default="auto",
        help="segmentation rule; auto = gripper events when every demo has a gripper channel, "
        "else the report's pause rule (default: auto)",
    )
    parser.add_argument(
        "--seed",
        type=integer_in(0, MAX_SEED, "--seed"),
        default=0,
        help=f"seed of every GMM fit, 0..{MAX_SEED} (default 0)",
    )
    parser.add_argument(
        "--k-max",
        type=integer_in(1, MAX_GMM_COMPONENTS, "--k-max"),
        default=15,
        help=f"largest GMM size BIC chooses from, 1..{MAX_GMM_COMPONENTS} (default 15)",
    )
    parser.add_argument(
        "--dtw-max-points",
        type=integer_in(2, MAX_DTW_POINTS, "--dtw-max-points"),
        default=1000,
        help="demonstrations with more samples are decimated (every k-th sample) for DTW, "
        f"2..{MAX_DTW_POINTS} (default 1000)",
    )
    parser.add_argument(
        "--dmp-kernels",
        type=integer_in(MIN_DMP_KERNELS, MAX_DMP_KERNELS, "--dmp-kernels"),
        default=50,
        help=f"DMP basis functions per dimension, {MIN_DMP_KERNELS}..{MAX_DMP_KERNELS} "
        "(default 50)",
    )
    add_progress_arguments(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from segdmp.cli import CommandError
    from segdmp.compare import analyse_demonstrations, load_demonstration_folder
    from segdmp.data import DemonstrationError

    try:
        demos, names = load_demonstration_folder(args.dir)
        result = analyse_demonstrations(
            demos,
            names,
            segment_by=args.segment_by,
            seed=args.seed,
            k_max=args.k_max,
            dtw_max_points=args.dtw_max_points,
            dmp_kernels=args.dmp_kernels,
            progress=wants_progress(args),
        )
    except (DemonstrationError, ValueError) as err:
        raise CommandError(str(err)) from err
    if args.json:
        print(json.dumps(result.to_dict(), indent=2, allow_nan=False))
    else:
        _print_summary(result.to_dict())
    return 0


def _print_summary(result: dict) -> None:
    import numpy as np

    from segdmp.compare._analysis import SIMILARITY_NOTE

    names = result["demos"]
    print(f"{result['n_demos']} demonstrations, segmented by {result['segmentation']}")
    print("segments: " + ", ".join(f"{n} {c}" for n, c in result["segments"].items()))
    if result["dmp_error_mm"] is None:
        print(f"DMP error: {result['dmp_error_note']}")
    else:
        print(f"DMP error (one time base): {result['dmp_error_mm']:.2f} mm")
    a, b = result["dtw_most_similar"]
    print(f"DTW most similar pair: {a} and {b}")
    distance_mm = 1000 * np.asarray(result["dtw_normalized_distance"], dtype=float)
    off = ~np.eye(len(names), dtype=bool)
    n_pairs = len(names) * (len(names) - 1) // 2
    print(f"DTW pair ranks, 1 to {n_pairs} ({SIMILARITY_NOTE}):")
    width = max(len(n) for n in names)
    print(" " * width + " " + " ".join(f"{n[-6:]:>6}" for n in names))
    for name, row in zip(names, result["dtw_pair_rank"], strict=True):
        cells = ("-" if v == 0 else str(v) for v in row)
        print(f"{name:>{width}} " + " ".join(f"{c:>6}" for c in cells))
    print(
        f"normalised DTW distances: {distance_mm[off].min():.1f} mm (rank 1) to "
        f"{distance_mm[off].max():.1f} mm (rank {n_pairs})"
    )
    print(
        f"GMM K (BIC): complete {result['gmm_k_complete']}, piecewise {result['gmm_k_piecewise']}"
    )
    piecewise = result["gmr_piecewise_error_mm"]
    on_segments = result["gmr_complete_on_segments_error_mm"]
    print(f"GMR error: complete {result['gmr_complete_error_mm']:.2f} mm", end="")
    if piecewise is None:
        print(", piecewise: no segment slot shared by two demonstrations")
    else:
        print(
            f", piecewise {piecewise:.2f} mm, complete on the same segment points "
            f"{on_segments:.2f} mm"
        )
