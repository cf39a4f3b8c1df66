"""The course report's whole analysis of a set of demonstrations, as one result object.

:func:`analyse_demonstrations` segments every demonstration (gripper events, or the report's
pause rule), measures DMP reproduction errors on one time base, computes the DTW similarity
matrix and compares complete with piecewise GMM/GMR models: Secs. 2-5 of the report.
``segdmp compare DIR`` parses its options, calls it and prints the result.

The similarity matrix is a *ranking within the set*: the normalised DTW distances of all pairs
are min-max scaled onto [0, 1] (:mod:`segdmp.compare._similarity`), so 1.000 off the diagonal
means "the most similar pair of this set", not "identical", and scores of two sets are not
comparable.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from segdmp.data import Demonstration, DemonstrationError
from segdmp.dmp._kernels import MAX_KERNELS

__all__ = [
    "ComparisonAnalysis",
    "analyse_demonstrations",
    "load_demonstration_folder",
    "SEGMENTATION_RULES",
    "MAX_GMM_COMPONENTS",
    "MAX_DMP_KERNELS",
    "MIN_DMP_KERNELS",
    "MAX_DTW_POINTS",
    "MAX_SEED",
    "SIMILARITY_NOTE",
]

SEGMENTATION_RULES = ("auto", "pauses", "gripper")
MAX_GMM_COMPONENTS = 50
"""The largest GMM size BIC may choose; more components than this over a few thousand samples
would each model a handful of points."""
MIN_DMP_KERNELS = 2
"""The DMPs' own bounds on kernels per segment (:func:`segdmp.dmp._kernels.check_n_kernels`)."""
MAX_DMP_KERNELS = MAX_KERNELS
"""Basis functions per dimension: beyond this the fit of a 10 ms grid is under-determined and
the design matrix of a long demonstration takes gigabytes."""
MAX_DTW_POINTS = 20_000
"""DTW is O(N M) in time and memory: 20 000 points a side is a 3.2 GB table."""
MAX_SEED = 2**32 - 1
"""scikit-learn's largest random state."""

SIMILARITY_NOTE = (
    "a ranking within this set: 1 is its most similar pair and the largest number its least "
    "similar, not 'identical' and 'unrelated'; ranks and scores from two sets do not compare"
)


@dataclasses.dataclass(frozen=True)
class ComparisonAnalysis:
    """The result of :func:`analyse_demonstrations` (millimetres where named).

    Attributes
    ----------
    names : list of str
    segmentation : {"pauses", "gripper"}
        The rule used.
    segments : dict of str to int
        Segments per demonstration.
    dmp_error_per_segment_mm : list of float
        Mean distance between each segment's DMP rollout and the segment on one gap-cleaned
        10 ms grid (empty when :mod:`segdmp.dmp` is unavailable).
    dmp_error_note : str
        How the DMP errors were measured, or why they were not.
    dtw_normalized_distance, dtw_similarity : (K, K) arrays
        In ``names`` order; ``dtw_similarity`` is the min-max scaled ranking within the set
        (:data:`SIMILARITY_NOTE`).
    dtw_most_similar : (str, str)
    gmm_k_range : (int, int)
        The Ks BIC chose from (a K at the top end means BIC may want more).
    gmm_k_complete : int
    gmm_k_piecewise : list of int
        One K per segment slot.
    gmr_complete_error_mm : float
    gmr_piecewise_error_mm, gmr_complete_on_segments_error_mm : float or None
        None when no segment slot is shared by two demonstrations.
    gmm_samples_complete, gmm_samples_piecewise : int
    """

    names: list[str]
    segmentation: str
    segments: dict[str, int]
    dmp_error_per_segment_mm: list[float]
    dmp_error_note: str
    dtw_normalized_distance: np.ndarray
    dtw_similarity: np.ndarray
    dtw_most_similar: tuple[str, str]
    gmm_k_range: tuple[int, int]
    gmm_k_complete: int
    gmm_k_piecewise: list[int]
    gmr_complete_error_mm: float
    gmr_piecewise_error_mm: float | None
    gmr_complete_on_segments_error_mm: float | None
    gmm_samples_complete: int
    gmm_samples_piecewise: int

    @property
    def dmp_error_mm(self) -> float | None:
        """Mean DMP error over all segments (None when not measured)."""
        errors = self.dmp_error_per_segment_mm
        return _finite_or_none(np.mean(errors)) if errors else None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready, with the keys ``segdmp compare --json`` prints."""
        return {
            "n_demos": len(self.names),
            "demos": list(self.names),
            "segmentation": self.segmentation,
            "segments": dict(self.segments),
            "dmp_error_mm": self.dmp_error_mm,
            "dmp_error_note": self.dmp_error_note,
            "dmp_error_per_segment_mm": list(self.dmp_error_per_segment_mm),
            "dtw_normalized_distance": self.dtw_normalized_distance.tolist(),
            "dtw_similarity": self.dtw_similarity.tolist(),
            "dtw_most_similar": list(self.dtw_most_similar),
            "dtw_pair_rank": _pair_rank(self.dtw_normalized_distance).tolist(),
            "gmm_k_range": list(self.gmm_k_range),
            "gmm_k_complete": self.gmm_k_complete,
            "gmm_k_piecewise": list(self.gmm_k_piecewise),
            "gmr_complete_error_mm": self.gmr_complete_error_mm,
            "gmr_piecewise_error_mm": self.gmr_piecewise_error_mm,
            "gmr_complete_on_segments_error_mm": self.gmr_complete_on_segments_error_mm,
            "gmm_samples_complete": self.gmm_samples_complete,
            "gmm_samples_piecewise": self.gmm_samples_piecewise,
        }


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _check_integer(value: Any, name: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    if not low <= int(value) <= high:
        raise ValueError(f"{name} must be in [{low}, {high}], got {value}")
    return int(value)


def analyse_demonstrations(
    demos: Sequence[Demonstration],
    names: Sequence[str] | None = None,
    *,
    segment_by: str = "auto",
    seed: int = 0,
    k_max: int = 15,
    dtw_max_points: int = 1000,
    dmp_kernels: int = 50,
    progress: bool = False,
) -> ComparisonAnalysis:
    """The report's analysis of ``demos`` (at least two).

    Parameters
    ----------
    demos : sequence of Demonstration
    names : sequence of str, optional
        One label each; ``demo1``, ``demo2``, ... by default.
    segment_by : {"auto", "pauses", "gripper"}
        ``auto``: gripper events when every demonstration has a gripper channel, else the
        report's pause rule.
    seed : int
        Seed of every GMM fit, in ``[0, MAX_SEED]``.
    k_max : int
        Largest GMM size BIC chooses from, in ``[1, MAX_GMM_COMPONENTS]``.
    dtw_max_points : int
        Demonstrations with more samples are decimated (every k-th sample) for DTW, in
        ``[2, MAX_DTW_POINTS]``.
    dmp_kernels : int
        DMP basis functions per dimension, in ``[MIN_DMP_KERNELS, MAX_DMP_KERNELS]``.
    progress : bool
        Show tqdm bars.

    Raises
    ------
    ValueError
        An option out of its range, fewer than two demonstrations, names that do not match.
    segdmp.data.DemonstrationError
        ``segment_by="gripper"`` for a demonstration without a gripper channel.
    """
    from segdmp.compare._complete_vs_piecewise import compare_complete_vs_piecewise
    from segdmp.compare._similarity import dtw_similarity
    from segdmp.segment import segment_at_gripper_events, segment_at_pauses

    if segment_by not in SEGMENTATION_RULES:
        raise ValueError(f"segment_by must be one of {SEGMENTATION_RULES}, got {segment_by!r}")
    seed = _check_integer(seed, "seed", 0, MAX_SEED)
    k_max = _check_integer(k_max, "k_max", 1, MAX_GMM_COMPONENTS)
    dtw_max_points = _check_integer(dtw_max_points, "dtw_max_points", 2, MAX_DTW_POINTS)
    dmp_kernels = _check_integer(dmp_kernels, "dmp_kernels", MIN_DMP_KERNELS, MAX_DMP_KERNELS)
    demos = list(demos)
    if len(demos) < 2:
        raise ValueError(f"the analysis needs at least 2 demonstrations, got {len(demos)}")
    if not all(isinstance(d, Demonstration) for d in demos):
        raise TypeError("analyse_demonstrations needs a sequence of Demonstration")
    labels = [f"demo{i + 1}" for i in range(len(demos))] if names is None else list(names)
    if len(labels) != len(demos):
        raise ValueError(f"{len(labels)} names for {len(demos)} demonstrations")

    if segment_by == "auto":
        has_gripper = all(d.gripper_command is not None for d in demos)
        segment_by = "gripper" if has_gripper else "pauses"
    segments = []
    for demo in _bar(demos, progress, "segmenting"):
        if segment_by == "gripper":
            if demo.gripper_command is None:
                raise DemonstrationError(
                    f"{demo.source}: segmenting by gripper events needs a gripper channel"
                )
            segments.append(segment_at_gripper_events(demo))
        else:
            segments.append(segment_at_pauses(demo).segments)

    dmp_errors, dmp_note = _dmp_errors(demos, segments, dmp_kernels, progress)

    decimated = []
    for demo in demos:
        stride = -(-demo.n_samples // dtw_max_points)  # ceil: at most dtw_max_points samples
        decimated.append(demo.position_m[::stride])
    similarity = dtw_similarity(decimated, labels, progress=progress)

    comparison = compare_complete_vs_piecewise(
        demos, segments, k_range=range(1, k_max + 1), seed=seed, progress=progress
    )
    return ComparisonAnalysis(
        names=labels,
        segmentation=segment_by,
        segments={name: len(s) for name, s in zip(labels, segments, strict=True)},
        dmp_error_per_segment_mm=dmp_errors,
        dmp_error_note=dmp_note,
        dtw_normalized_distance=similarity.normalized_distance,
        dtw_similarity=similarity.similarity,
        dtw_most_similar=similarity.most_similar,
        gmm_k_range=(1, k_max),
        gmm_k_complete=comparison.k_complete,
        gmm_k_piecewise=list(comparison.k_piecewise),
        gmr_complete_error_mm=float(comparison.complete_error_mm),
        gmr_piecewise_error_mm=_finite_or_none(comparison.piecewise_error_mm),
        gmr_complete_on_segments_error_mm=_finite_or_none(comparison.complete_on_segments_error_mm),
        gmm_samples_complete=comparison.n_samples_complete,
        gmm_samples_piecewise=comparison.n_samples_piecewise,
    )


def _bar(items, progress: bool, desc: str):
    if not progress:
        return items
    from tqdm.auto import tqdm

    return tqdm(items, desc=desc, leave=False)


def _dmp_errors(demos, segments, n_kernels: int, progress: bool) -> tuple[list[float], str]:
    """Per-segment DMP errors, and a note on how they were measured (or why they were not)."""
    try:
        from segdmp.compare._dmp_error import dmp_reproduction_error
    except ImportError as err:
        return [], f"not measured: segdmp.dmp is not available ({err})"
    pieces = [seg.of(demo) for demo, segs in zip(demos, segments, strict=True) for seg in segs]
    errors = [
        dmp_reproduction_error(piece, n_kernels=n_kernels).error_mm
        for piece in _bar(pieces, progress, "DMP fits")
    ]
    return errors, (
        "mean distance between DMP rollout and demonstration on one gap-cleaned 10 ms grid"
    )


def _natural_key(path: Path) -> list:
    return [int(p) if p.isdigit() else p.lower() for p in re.split(r"(\d+)", path.stem)]


def load_demonstration_folder(folder: str | Path) -> tuple[list[Demonstration], list[str]]:
    """Every ``*.csv`` pose log or every ``*.npz`` demonstration in ``folder``, natural order.

    Names are the file stems (``demo2`` sorts before ``demo10``).

    Raises
    ------
    segdmp.data.DemonstrationError
        No such folder, both kinds of file, fewer than two files, or a file that does not read
        (the file, line and field are named).
    """
    from segdmp.io import read_pose_log

    folder = Path(folder)
    if not folder.is_dir():
        raise DemonstrationError(f"{folder}: no such folder")
    csvs, npzs = sorted(folder.glob("*.csv")), sorted(folder.glob("*.npz"))
    if csvs and npzs:
        raise DemonstrationError(
            f"{folder}: holds both .csv pose logs and .npz demonstrations; point at one kind"
        )
    files = sorted(csvs or npzs, key=_natural_key)
    if len(files) < 2:
        raise DemonstrationError(
            f"{folder}: needs at least 2 *.csv or *.npz files, found {len(files)}"
        )
    reader = read_pose_log if csvs else Demonstration.load
    return [reader(f) for f in files], [f.stem for f in files]


def _pair_rank(normalized_distance: np.ndarray) -> np.ndarray:
    from segdmp.compare._similarity import DTWSimilarity

    k = normalized_distance.shape[0]
    names = [str(i) for i in range(k)]
    return DTWSimilarity(names, normalized_distance, normalized_distance, ("0", "1")).pair_rank
