"""From window outputs to insertion segments in a demonstration (paper Sec. IV-B.1).

1. The demonstration's signals are padded (:func:`segdmp.cnn.pad_signals`: edge replication at
   the end, so a demonstration shorter than one window gives one window) and every stride-10
   window is scored, with the trunk run once over the whole demonstration
   (:meth:`InsertionCNN.scan`).
2. Windows with ``p(insertion) > 0.95`` are kept (the paper's confidence level).
3. Each kept window at ``n`` predicts ``[n + round(W s), n + round(W e))`` from its localisation
   outputs ``(s, e)`` (the paper's "add n to the point's index"), clipped to ``[0, N)``.
4. Merge rule: the kept windows' segments are sorted by start and joined into groups while
   a segment starts before the running end of the group (overlapping predictions are the same
   insertion). A group of fewer than ``min_windows`` windows is dropped as a spurious
   detection; every other group gives one insertion whose start and end are the medians of its
   windows' starts and ends.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import torch

from segdmp.cnn._model import N_SIGNALS, InsertionCNN
from segdmp.cnn._windows import WINDOW_STRIDE, pad_signals
from segdmp.data import Demonstration, DemonstrationError

__all__ = [
    "DETECTION_THRESHOLD",
    "MIN_WINDOWS",
    "Detection",
    "demonstration_signals",
    "window_outputs",
    "merge_window_segments",
    "detect_insertions",
    "detection_from_outputs",
]

DETECTION_THRESHOLD = 0.95
"""Keep windows with p(insertion) above this (paper Sec. IV-B.1)."""
MIN_WINDOWS = 3
"""A merged insertion needs at least this many confident windows (0.24 s of window starts)."""


@dataclasses.dataclass(frozen=True)
class Detection:
    """The CNN's reading of one demonstration.

    Attributes
    ----------
    segments : (K, 2) int64
        Detected insertions, half-open ``[start, end)`` sample indices of the demonstration.
    window_starts : (M,) int64
        Start of every window scored.
    p_insertion : (M,) float
        Softmax probability of "insertion" per window.
    window_segments : (M, 2) int64
        Each window's predicted ``[start, end)`` in demonstration indices (clipped).
    """

    segments: np.ndarray
    window_starts: np.ndarray
    p_insertion: np.ndarray
    window_segments: np.ndarray


def demonstration_signals(demo: Demonstration | np.ndarray) -> np.ndarray:
    """The (N, 9) float32 CNN input of a demonstration (or a checked (N, 9) array)."""
    if isinstance(demo, Demonstration):
        signals = demo.cnn_signals()
        where = demo.source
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


def window_outputs(
    model: InsertionCNN,
    signals: np.ndarray,
    whole_demo: bool = True,
    batch_size: int = 256,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Scores of every stride-10 window of a demonstration's (N, 9) signals.

    Parameters
    ----------
    whole_demo : bool
        True: one pass of the trunk over the demonstration (:meth:`InsertionCNN.scan`);
        False: the windows one batch at a time (the reference the scan must equal).

    Returns
    -------
    starts : (M,) int64
    p_insertion : (M,) float64
    location : (M, 2) float64
        Start and end within each window, fractions of the window.
    """
    padded = torch.from_numpy(np.ascontiguousarray(pad_signals(signals, model.window)))
    was_training = model.training
    model.eval()
    try:
        with torch.no_grad():
            if whole_demo:
                starts, logits, location = model.scan(padded, WINDOW_STRIDE)
            else:
                starts = np.arange(0, len(padded) - model.window + 1, WINDOW_STRIDE)
                views = padded.unfold(0, model.window, WINDOW_STRIDE).transpose(1, 2)
                pieces = [
                    model(views[k : k + batch_size]) for k in range(0, len(views), batch_size)
                ]
                logits = torch.cat([p[0] for p in pieces])
                location = torch.cat([p[1] for p in pieces])
            p = torch.softmax(logits.double(), dim=1)[:, 1]
    finally:
        model.train(was_training)
    return starts, p.numpy(), location.double().numpy()


def merge_window_segments(
    window_segments: np.ndarray, min_windows: int = MIN_WINDOWS
) -> np.ndarray:
    """Merge the segments of confident windows into one segment per insertion (see module doc).

    Parameters
    ----------
    window_segments : (M, 2) int
        ``[start, end)`` predicted by each confident window.

    Returns
    -------
    (K, 2) int64, sorted by start.
    """
    seg = np.asarray(window_segments, dtype=np.int64).reshape(-1, 2)
    if len(seg) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    seg = seg[np.lexsort((seg[:, 1], seg[:, 0]))]
    merged, group, group_end = [], [seg[0]], seg[0, 1]
    for row in seg[1:]:
        if row[0] < group_end:
            group.append(row)
            group_end = max(group_end, row[1])
        else:
            merged.append(group)
            group, group_end = [row], row[1]
    merged.append(group)
    out = []
    for group in merged:
        if len(group) < min_windows:
            continue
        g = np.asarray(group)
        start, end = int(np.median(g[:, 0])), int(np.median(g[:, 1]))
        out.append((start, max(end, start + 1)))
    return np.asarray(out, dtype=np.int64).reshape(-1, 2)


def detect_insertions(
    model: InsertionCNN,
    demo: Demonstration | np.ndarray,
    threshold: float = DETECTION_THRESHOLD,
    min_windows: int = MIN_WINDOWS,
    whole_demo: bool = True,
) -> Detection:
    """Find the insertions in a demonstration (paper Sec. IV-B.1; the rule is in the module doc).

    Parameters
    ----------
    model : InsertionCNN
        A trained network (its normalisation buffers set).
    demo : Demonstration or (N, 9) array
        Signals ``Fx Fy Fz`` (N), ``Tx Ty Tz`` (N m), ``Vx Vy Vz`` (m/s) at 125 Hz.
    threshold : float
        Keep windows with ``p(insertion) > threshold``.
    min_windows : int
        Smallest number of confident windows that make an insertion.
    """
    if not 0.0 <= threshold < 1.0:
        raise ValueError(f"threshold must be in [0, 1), got {threshold}")
    if min_windows < 1:
        raise ValueError(f"min_windows must be >= 1, got {min_windows}")
    signals = demonstration_signals(demo)
    starts, p, location = window_outputs(model, signals, whole_demo=whole_demo)
    return detection_from_outputs(
        starts, p, location, signals.shape[0], model.window, threshold, min_windows
    )


def detection_from_outputs(
    starts: np.ndarray,
    p_insertion: np.ndarray,
    location: np.ndarray,
    n_samples: int,
    window: int,
    threshold: float = DETECTION_THRESHOLD,
    min_windows: int = MIN_WINDOWS,
) -> Detection:
    """Steps 2-4 of the module docstring on already computed window outputs."""
    n = int(n_samples)
    bounds = starts[:, None] + np.rint(np.clip(location, 0.0, 1.0) * window).astype(np.int64)
    bounds[:, 0] = np.clip(bounds[:, 0], 0, n - 1)
    bounds[:, 1] = np.clip(bounds[:, 1], bounds[:, 0] + 1, n)
    segments = merge_window_segments(bounds[p_insertion > threshold], min_windows)
    return Detection(segments, starts, p_insertion, bounds)
