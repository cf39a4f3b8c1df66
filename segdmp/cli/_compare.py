"""``segdmp compare DIR``: the course report's analysis of a folder of demonstrations.

Reads every pose-log CSV (:func:`segdmp.io.read_pose_log`) or demonstration file (``.npz``) in
DIR, segments each demonstration, measures DMP reproduction errors on one time base, computes
the DTW similarity matrix and compares complete with piecewise GMM/GMR models. ``--json``
prints one JSON object (keys listed in :func:`analyse`); progress goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Sequence
from pathlib import Path

from segdmp.cli import CommandError

__all__ = ["register", "run", "analyse", "load_demonstrations"]


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "compare",
        help="segment, DTW-compare and GMM/GMR-model a folder of pose logs or demonstrations",
        description=__doc__.split("\n\n")[1],
    )
    parser.add_argument("dir", type=Path, help="folder of *.csv pose logs or *.npz demonstrations")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object")
    parser.add_argument(
        "--segment-by",
        choices=("auto", "pauses", "gripper"),
        default="auto",
        help="segmentation rule; auto = gripper events when every demo has a gripper channel, "
        "else the report's pause rule (default: auto)",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of every GMM fit (default 0)")
    parser.add_argument(
        "--k-max", type=int, default=15, help="largest GMM size BIC chooses from (default 15)"
    )
    parser.add_argument(
        "--dtw-max-points",
        type=int,
        default=1000,
        help="demonstrations with more samples are decimated (every k-th sample) for DTW",
    )
    parser.add_argument(
        "--dmp-kernels", type=int, default=50, help="DMP basis functions per dimension"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from segdmp.data import DemonstrationError

    try:
        demos, names = load_demonstrations(args.dir)
        result = analyse(
            demos,
            names,
            segment_by=args.segment_by,
            seed=args.seed,
            k_max=args.k_max,
            dtw_max_points=args.dtw_max_points,
            dmp_kernels=args.dmp_kernels,
        )
    except DemonstrationError as err:
        raise CommandError(str(err)) from err
    if args.json:
        print(json.dumps(result, indent=2, allow_nan=False))
    else:
        _print_summary(result)
    return 0


def load_demonstrations(folder: str | Path) -> tuple[list, list[str]]:
    """Every ``*.csv`` pose log and ``*.npz`` demonstration in ``folder``, in natural order.

    Names are the file stems (``demo2`` sorts before ``demo10``). A folder with both kinds, or
    none, is an error.
    """
    from segdmp.data import Demonstration
    from segdmp.io import read_pose_log

    folder = Path(folder)
    if not folder.is_dir():
        raise CommandError(f"{folder}: no such folder")
    csvs, npzs = sorted(folder.glob("*.csv")), sorted(folder.glob("*.npz"))
    if csvs and npzs:
        raise CommandError(
            f"{folder}: holds both .csv pose logs and .npz demonstrations; point at one kind"
        )
    files = sorted(csvs or npzs, key=_natural_key)
    if len(files) < 2:
        raise CommandError(f"{folder}: needs at least 2 *.csv or *.npz files, found {len(files)}")
    reader = read_pose_log if csvs else Demonstration.load
    return [reader(f) for f in files], [f.stem for f in files]


def analyse(
    demos: Sequence,
    names: Sequence[str],
    *,
    segment_by: str = "auto",
    seed: int = 0,
    k_max: int = 15,
    dtw_max_points: int = 1000,
    dmp_kernels: int = 50,
) -> dict:
    """The report's analysis of ``demos``, as a JSON-ready dict.

    Keys: ``n_demos``, ``demos`` (names), ``segmentation`` (the rule used), ``segments`` (count
    per demo), ``dmp_error_mm`` (mean over segments, one time base; ``null`` with
    ``dmp_error_note`` when :mod:`segdmp.dmp` is unavailable), ``dmp_error_per_segment_mm``,
    ``dtw_normalized_distance`` and ``dtw_similarity`` (matrices in ``demos`` order),
    ``dtw_most_similar`` (the pair), ``gmm_k_range`` (the Ks BIC chose from; a K at its top
    end means BIC may want more), ``gmm_k_complete``, ``gmm_k_piecewise`` (one K per segment
    slot), ``gmr_complete_error_mm``, ``gmr_piecewise_error_mm``,
    ``gmr_complete_on_segments_error_mm``, ``gmm_samples_complete``, ``gmm_samples_piecewise``.
    """
    import numpy as np
    from tqdm.auto import tqdm

    from segdmp.compare import compare_complete_vs_piecewise, dtw_similarity
    from segdmp.segment import segment_at_gripper_events, segment_at_pauses

    if segment_by not in ("auto", "pauses", "gripper"):
        raise CommandError(f"unknown segmentation {segment_by!r}")
    if k_max < 1 or dtw_max_points < 2 or dmp_kernels < 1:
        raise CommandError(
            f"--k-max ({k_max}) and --dmp-kernels ({dmp_kernels}) must be >= 1, "
            f"--dtw-max-points ({dtw_max_points}) >= 2"
        )
    if segment_by == "auto":
        has_gripper = all(d.gripper_command is not None for d in demos)
        segment_by = "gripper" if has_gripper else "pauses"
    segments = []
    for demo in tqdm(demos, desc="segmenting", file=sys.stderr, leave=False):
        if segment_by == "gripper":
            if demo.gripper_command is None:
                raise CommandError(f"{demo.source}: --segment-by gripper needs a gripper channel")
            segments.append(segment_at_gripper_events(demo))
        else:
            segments.append(segment_at_pauses(demo).segments)

    dmp_errors, dmp_note = _dmp_errors(demos, segments, dmp_kernels)

    decimated = []
    for demo in demos:
        stride = -(-demo.n_samples // dtw_max_points)  # ceil: at most dtw_max_points samples
        decimated.append(demo.position_m[::stride])
    similarity = dtw_similarity(decimated, names, progress=True)

    comparison = compare_complete_vs_piecewise(
        demos, segments, k_range=range(1, k_max + 1), seed=seed, progress=True
    )

    def finite_or_none(x: float) -> float | None:
        return float(x) if np.isfinite(x) else None

    return {
        "n_demos": len(demos),
        "demos": list(names),
        "segmentation": segment_by,
        "segments": {name: len(s) for name, s in zip(names, segments, strict=True)},
        "dmp_error_mm": finite_or_none(np.mean(dmp_errors)) if dmp_errors else None,
        "dmp_error_note": dmp_note,
        "dmp_error_per_segment_mm": dmp_errors,
        "dtw_normalized_distance": similarity.normalized_distance.tolist(),
        "dtw_similarity": similarity.similarity.tolist(),
        "dtw_most_similar": list(similarity.most_similar),
        "gmm_k_range": [1, k_max],
        "gmm_k_complete": comparison.k_complete,
        "gmm_k_piecewise": comparison.k_piecewise,
        "gmr_complete_error_mm": comparison.complete_error_mm,
        "gmr_piecewise_error_mm": finite_or_none(comparison.piecewise_error_mm),
        "gmr_complete_on_segments_error_mm": finite_or_none(
            comparison.complete_on_segments_error_mm
        ),
        "gmm_samples_complete": comparison.n_samples_complete,
        "gmm_samples_piecewise": comparison.n_samples_piecewise,
    }


def _dmp_errors(demos, segments, n_kernels: int) -> tuple[list[float], str]:
    """Per-segment DMP errors, and a note on how they were measured (or why they were not)."""
    try:
        from segdmp.compare import dmp_reproduction_error
        from segdmp.dmp import DMP  # noqa: F401
    except ImportError as err:
        return [], f"not measured: segdmp.dmp is not available ({err})"
    from tqdm.auto import tqdm

    pieces = [seg.of(demo) for demo, segs in zip(demos, segments, strict=True) for seg in segs]
    errors = [
        dmp_reproduction_error(piece, n_kernels=n_kernels).error_mm
        for piece in tqdm(pieces, desc="DMP fits", file=sys.stderr, leave=False)
    ]
    return errors, (
        "mean distance between DMP rollout and demonstration on one gap-cleaned 10 ms grid"
    )


def _natural_key(path: Path) -> list:
    return [int(p) if p.isdigit() else p.lower() for p in re.split(r"(\d+)", path.stem)]


def _print_summary(result: dict) -> None:
    names = result["demos"]
    print(f"{result['n_demos']} demonstrations, segmented by {result['segmentation']}")
    print("segments: " + ", ".join(f"{n} {c}" for n, c in result["segments"].items()))
    if result["dmp_error_mm"] is None:
        print(f"DMP error: {result['dmp_error_note']}")
    else:
        print(f"DMP error (one time base): {result['dmp_error_mm']:.2f} mm")
    a, b = result["dtw_most_similar"]
    print(f"DTW most similar pair: {a} and {b}")
    width = max(len(n) for n in names)
    print(" " * width + " " + " ".join(f"{n[-6:]:>6}" for n in names))
    for name, row in zip(names, result["dtw_similarity"], strict=True):
        print(f"{name:>{width}} " + " ".join(f"{v:6.3f}" for v in row))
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
