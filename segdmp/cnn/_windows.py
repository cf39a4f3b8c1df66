"""Windows over a demonstration and their labels (paper Sec. IV-A, eq. 15). Pure numpy.

A demonstration's signals ``X`` (N x 9: ``Fx Fy Fz Tx Ty Tz Vx Vy Vz``) are cut into windows of
``W = 1000`` samples (8 s at 125 Hz) with a stride of 10 samples. Window ``i`` starts at
``n_i = 10 i`` and covers samples ``[n_i, n_i + W)``.

Short and ragged demonstrations. The demonstration is first padded at its end by repeating its
last sample (edge replication) up to the smallest length ``L >= max(N, W)`` with
``(L - W) % stride == 0``. So a demonstration shorter than one window gives exactly one window
(its signals followed by a constant hold), and every sample of a longer one is covered by a
window. Predicted segments are clipped back to ``[0, N)``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "SIGNAL_NAMES",
    "N_SIGNALS",
    "WINDOW_SAMPLES",
    "WINDOW_STRIDE",
    "POSITIVE_COVERAGE",
    "NEGATIVE_COVERAGE",
    "padded_length",
    "pad_signals",
    "window_starts",
    "insertion_coverage",
    "window_labels",
]

SIGNAL_NAMES = ("Fx", "Fy", "Fz", "Tx", "Ty", "Tz", "Vx", "Vy", "Vz")
"""Input channels: tool-frame force (N) and torque (N m), base-frame TCP velocity (m/s)."""
N_SIGNALS = len(SIGNAL_NAMES)
WINDOW_SAMPLES = 1000
"""Window length, samples (8 s at 125 Hz), the CNN's input length."""
WINDOW_STRIDE = 10
"""Distance between consecutive window starts, samples."""
POSITIVE_COVERAGE = 0.7
"""Eq. 15: a window covering at least this share of an insertion is positive."""
NEGATIVE_COVERAGE = 0.3
"""Eq. 15: a window covering at most this share of every insertion is negative."""


def padded_length(n_samples: int, window: int = WINDOW_SAMPLES, stride: int = WINDOW_STRIDE) -> int:
    """Padded length: the smallest ``L >= max(n, window)`` with ``(L - window) % stride == 0``."""
    if n_samples < 1 or window < 1 or stride < 1:
        raise ValueError(
            f"need n_samples, window, stride >= 1, got {n_samples}, {window}, {stride}"
        )
    if n_samples <= window:
        return window
    return window + -(-(n_samples - window) // stride) * stride


def pad_signals(
    signals: np.ndarray, window: int = WINDOW_SAMPLES, stride: int = WINDOW_STRIDE
) -> np.ndarray:
    """``signals`` (N, C) padded at the end by repeating the last row to :func:`padded_length`."""
    signals = np.asarray(signals)
    if signals.ndim != 2 or signals.shape[0] < 1:
        raise ValueError(f"signals must be a non-empty (N, C) array, got shape {signals.shape}")
    extra = padded_length(signals.shape[0], window, stride) - signals.shape[0]
    if extra == 0:
        return signals
    return np.concatenate([signals, np.repeat(signals[-1:], extra, axis=0)])


def window_starts(
    n_samples: int, window: int = WINDOW_SAMPLES, stride: int = WINDOW_STRIDE
) -> np.ndarray:
    """Start indices of the windows of a demonstration of ``n_samples`` (after padding)."""
    length = padded_length(n_samples, window, stride)
    return np.arange(0, length - window + 1, stride, dtype=np.int64)


def insertion_coverage(
    starts: np.ndarray, intervals: np.ndarray, window: int = WINDOW_SAMPLES
) -> np.ndarray:
    """Ratio ``r`` of each insertion covered by each window (eq. 15's ``r_i``).

    Parameters
    ----------
    starts : (M,) int
        Window start indices.
    intervals : (K, 2) int
        Insertions as half-open ``[start, end)`` sample intervals.

    Returns
    -------
    (M, K) float
        ``|[n, n + W) ∩ [s, e)| / (e - s)``.
    """
    starts = np.asarray(starts, dtype=np.int64)
    iv = np.asarray(intervals, dtype=np.int64).reshape(-1, 2)
    if np.any(iv[:, 1] <= iv[:, 0]):
        raise ValueError(f"insertion intervals must have end > start, got {iv.tolist()}")
    lo = np.maximum(starts[:, None], iv[None, :, 0])
    hi = np.minimum(starts[:, None] + window, iv[None, :, 1])
    return np.clip(hi - lo, 0, None) / (iv[:, 1] - iv[:, 0])[None, :]


def window_labels(
    starts: np.ndarray, intervals: np.ndarray, window: int = WINDOW_SAMPLES
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 15 labels and localisation targets of windows.

    ``y = 1`` when the window covers ``r >= 0.7`` of some insertion, ``y = 0`` when it covers
    ``r <= 0.3`` of every insertion, and ``y = -1`` (undefined, not used for training) otherwise.
    A positive window's target is the best-covered insertion's ``[start, end)`` clipped to the
    window, as fractions of the window length (``0`` = first sample, ``1`` = one past the last).

    Returns
    -------
    labels : (M,) int8
        1, 0 or -1.
    targets : (M, 2) float32
        ``[start, end]`` fractions for positives; ``nan`` elsewhere.
    """
    starts = np.asarray(starts, dtype=np.int64)
    iv = np.asarray(intervals, dtype=np.int64).reshape(-1, 2)
    labels = np.zeros(len(starts), dtype=np.int8)
    targets = np.full((len(starts), 2), np.nan, dtype=np.float32)
    if len(iv) == 0:
        return labels, targets
    coverage = insertion_coverage(starts, iv, window)
    best = np.argmax(coverage, axis=1)
    best_r = coverage[np.arange(len(starts)), best]
    positive = best_r >= POSITIVE_COVERAGE
    labels[(best_r > NEGATIVE_COVERAGE) & ~positive] = -1
    labels[positive] = 1
    chosen = iv[best[positive]]
    n = starts[positive]
    targets[positive, 0] = (np.maximum(chosen[:, 0], n) - n) / window
    targets[positive, 1] = (np.minimum(chosen[:, 1], n + window) - n) / window
    return labels, targets
