"""From window outputs to insertion segments in a demonstration (paper Sec. IV-B.1). Pure numpy.

Any window scorer (the CNN, the gradient-boosting baseline) gives, for every stride-10 window
at ``n``, a probability ``p`` of "insertion" and a localisation ``(s, e)``: the insertion's start
and end as fractions of the window. :func:`detection_from_outputs` turns them into insertions:

1. Windows with ``p > 0.95`` are kept (the paper's confidence level).
2. Each kept window predicts ``[n + round(W s), n + round(W e))`` (the paper's "add n to the
   point's index"), clipped to ``[0, N)``.
3. Merge rule: the kept windows' segments are sorted by start and joined into groups while a
   segment starts before the running end of the group (overlapping predictions are the same
   insertion). A group of fewer than ``min_windows`` windows is dropped as a spurious
   detection; every other group gives one insertion whose start and end are the medians of its
   windows' starts and ends.
4. Confidence of an insertion ``[a, b)``: the mean ``p`` of the windows that eq. 15 would label
   positive for it (those covering at least 70 % of it; for an insertion longer than a window
   can cover so, the windows of largest coverage). Every kept window has ``p > 0.95``; this
   mean also counts the windows that saw the whole insertion and were not sure.
"""

from __future__ import annotations

import dataclasses
from typing import Protocol, runtime_checkable

import numpy as np

from segdmp.cnn._windows import N_SIGNALS, POSITIVE_COVERAGE, insertion_coverage
from segdmp.data import SAMPLE_RATE_HZ, Demonstration, DemonstrationError

__all__ = [
    "DETECTION_THRESHOLD",
    "MIN_WINDOWS",
    "Detection",
    "Detector",
    "check_merge_settings",
    "demonstration_signals",
    "merge_window_segments",
    "detection_from_outputs",
]

DETECTION_THRESHOLD = 0.95
"""Keep windows with p(insertion) above this (paper Sec. IV-B.1)."""
MIN_WINDOWS = 3
"""A merged insertion needs at least this many confident windows (0.24 s of window starts)."""


@dataclasses.dataclass(frozen=True)
class Detection:
    """A window scorer's reading of one demonstration.

    Attributes
    ----------
    segments : (K, 2) int64
        Detected insertions, half-open ``[start, end)`` sample indices of the demonstration.
    confidence : (K,) float
        Per insertion, the mean ``p`` of the windows that cover it (module docstring, step 4).
    window_counts : (K,) int64
        Per insertion, how many confident windows were merged into it.
    window_starts : (M,) int64
        Start of every window scored.
    p_insertion : (M,) float
        Probability of "insertion" per window.
    window_segments : (M, 2) int64
        Each window's predicted ``[start, end)`` in demonstration indices (clipped).
    """

    segments: np.ndarray
    confidence: np.ndarray
    window_counts: np.ndarray
    window_starts: np.ndarray
    p_insertion: np.ndarray
    window_segments: np.ndarray


@runtime_checkable
class Detector(Protocol):
    """Anything that finds insertions in a demonstration.

    ``detect(demo)`` returns a (K, 2) int64 array of ``[start, end)`` sample indices; ``name``
    labels the detector in tables and JSON. Every detector of the kit (the CNN, the baselines) and
    a student's own can be scored the same way by :func:`segdmp.cnn.evaluate_detectors`.
    """

    name: str

    def detect(self, demo: Demonstration) -> np.ndarray: ...


def demonstration_signals(demo) -> np.ndarray:
    """The (N, 9) float32 input ``Fx Fy Fz Tx Ty Tz Vx Vy Vz`` of a recording or an array.

    Parameters
    ----------
    demo : Demonstration, WrenchLog or (N, 9) array
        Anything with a ``cnn_signals()`` method (:class:`segdmp.data.Demonstration`,
        :class:`segdmp.io.WrenchLog`), or the signals themselves (taken to be at 125 Hz).

    Raises
    ------
    DemonstrationError
        Signals of the wrong shape, NaN, or a recording whose times
        (:func:`segdmp.io.check_time_scale`) are not 125 Hz within 1 %: the windows are 1000
        samples because they are 8 s at 125 Hz.
    """
    if hasattr(demo, "cnn_signals"):
        where = getattr(demo, "source", "demonstration")
        t_s = getattr(demo, "t_s", None)
        if t_s is not None and len(t_s) > 1:
            _check_rate(np.asarray(t_s, dtype=np.float64), where)
        signals = np.asarray(demo.cnn_signals())
    else:
        signals = np.asarray(demo)
        where = "signals"
    if signals.ndim != 2 or signals.shape[1] != N_SIGNALS:
        raise DemonstrationError(
            f"{where}: CNN input must have shape (N, {N_SIGNALS}) "
            f"[Fx Fy Fz Tx Ty Tz Vx Vy Vz], got {signals.shape}"
        )
    if signals.shape[0] < 1 or not np.all(np.isfinite(signals)):
        raise DemonstrationError(f"{where}: CNN input is empty or holds NaN/inf")
    return signals.astype(np.float32)


def check_merge_settings(threshold: float, min_windows: int) -> None:
    """Refuse a threshold outside ``[0, 1)`` or ``min_windows < 1`` (before any work)."""
    if not 0.0 <= threshold < 1.0:
        raise ValueError(f"threshold must be in [0, 1), got {threshold}")
    if int(min_windows) != min_windows or min_windows < 1:
        raise ValueError(f"min_windows must be an integer >= 1, got {min_windows}")


def _check_rate(t_s: np.ndarray, where: str) -> None:
    from segdmp.io import check_time_scale

    check_time_scale(t_s, where, "t_s")
    rate = 1.0 / float(np.median(np.diff(t_s)))
    if abs(rate / SAMPLE_RATE_HZ - 1.0) > 0.01:
        raise DemonstrationError(
            f"{where}: sampled at {rate:.4g} Hz; the detector reads {SAMPLE_RATE_HZ:g} Hz signals "
            "(a window is 8 s = 1000 samples); resample it first (segdmp.io.resample_uniform, "
            "or read a CSV with segdmp.io.read_wrench_log)"
        )


def _merge_groups(seg: np.ndarray) -> list[np.ndarray]:
    """Row indices of ``seg`` in each group of the merge rule (step 3), in start order."""
    if len(seg) == 0:
        return []
    order = np.lexsort((seg[:, 1], seg[:, 0]))
    ordered = seg[order]
    # A new group starts where a segment starts at or after the running end of the previous.
    running_end = np.maximum.accumulate(ordered[:, 1])
    new_group = np.concatenate([[True], ordered[1:, 0] >= running_end[:-1]])
    bounds = np.flatnonzero(np.concatenate([new_group, [True]]))
    return [order[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def _group_segment(group: np.ndarray) -> tuple[int, int]:
    start, end = int(np.median(group[:, 0])), int(np.median(group[:, 1]))
    return start, max(end, start + 1)


def merge_window_segments(
    window_segments: np.ndarray, min_windows: int = MIN_WINDOWS
) -> np.ndarray:
    """Merge the segments of confident windows into one segment per insertion (step 3).

    Parameters
    ----------
    window_segments : (M, 2) int
        ``[start, end)`` predicted by each confident window.
    min_windows : int
        Groups of fewer windows are dropped.

    Returns
    -------
    (K, 2) int64, sorted by start.
    """
    seg = np.asarray(window_segments, dtype=np.int64).reshape(-1, 2)
    out = [_group_segment(seg[g]) for g in _merge_groups(seg) if len(g) >= min_windows]
    return np.asarray(out, dtype=np.int64).reshape(-1, 2)


def _segment_confidence(
    segment: tuple[int, int], starts: np.ndarray, p: np.ndarray, window: int
) -> float:
    coverage = insertion_coverage(starts, np.asarray([segment]), window)[:, 0]
    enough = coverage >= min(POSITIVE_COVERAGE, float(coverage.max()))
    return float(np.mean(p[enough]))


def detection_from_outputs(
    starts: np.ndarray,
    p_insertion: np.ndarray,
    location: np.ndarray,
    n_samples: int,
    window: int,
    threshold: float = DETECTION_THRESHOLD,
    min_windows: int = MIN_WINDOWS,
) -> Detection:
    """Steps 1-4 of the module docstring on the outputs of every window.

    Parameters
    ----------
    starts : (M,) int
        Window starts, samples.
    p_insertion : (M,) float
        Probability of "insertion" per window.
    location : (M, 2) float
        Start and end of the insertion within each window, fractions of ``window``.
    n_samples : int
        Length of the demonstration (before padding).
    window : int
        Window length, samples.
    threshold : float
        Keep windows with ``p > threshold``, in ``[0, 1)``.
    min_windows : int
        Smallest number of confident windows that make an insertion, ``>= 1``.
    """
    check_merge_settings(threshold, min_windows)
    starts = np.asarray(starts, dtype=np.int64)
    p_insertion = np.asarray(p_insertion, dtype=np.float64)
    location = np.asarray(location, dtype=np.float64).reshape(-1, 2)
    if not len(starts) == len(p_insertion) == len(location):
        raise ValueError(
            f"starts, p_insertion and location disagree in length: {len(starts)}, "
            f"{len(p_insertion)}, {len(location)}"
        )
    n = int(n_samples)
    bounds = starts[:, None] + np.rint(np.clip(location, 0.0, 1.0) * window).astype(np.int64)
    bounds[:, 0] = np.clip(bounds[:, 0], 0, n - 1)
    bounds[:, 1] = np.clip(bounds[:, 1], bounds[:, 0] + 1, n)
    kept = bounds[p_insertion > threshold]
    segments, confidence, counts = [], [], []
    for group in _merge_groups(kept):
        if len(group) < min_windows:
            continue
        segment = _group_segment(kept[group])
        segments.append(segment)
        confidence.append(_segment_confidence(segment, starts, p_insertion, window))
        counts.append(len(group))
    return Detection(
        segments=np.asarray(segments, dtype=np.int64).reshape(-1, 2),
        confidence=np.asarray(confidence, dtype=np.float64),
        window_counts=np.asarray(counts, dtype=np.int64),
        window_starts=starts,
        p_insertion=p_insertion,
        window_segments=bounds,
    )
