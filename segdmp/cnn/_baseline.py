"""The baseline the CNN must beat: a force threshold with hysteresis.

The wrist force magnitude ``|F|`` (N), smoothed by a centred moving average, switches an
"insertion" state on when it rises above ``on_N`` and off when it falls below ``off_N``
(``off_N < on_N``: hysteresis, so noise near one threshold does not chatter). Runs shorter than
``min_duration_s`` are dropped. :func:`fit_force_threshold` picks the three numbers by grid
search on training demonstrations (best F1 under the paper's rule), so the comparison with the
CNN is fair: both learn from the same data. Pure numpy.

It fails where the CNN should not: a guiding hand pushes with ``D v`` (about 5 N at 0.1 m/s
under 50 N s/m admittance), so fast free moves cross any threshold that a gentle insertion
crosses, and putting an object down on the bench gives the same spike as seating a peg.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Sequence

import numpy as np

from segdmp.cnn._evaluation import score_detections
from segdmp.data import SAMPLE_RATE_HZ, Demonstration, DemonstrationError

__all__ = ["ForceThresholdDetector", "hysteresis_segments", "fit_force_threshold"]


def hysteresis_segments(signal: np.ndarray, on: float, off: float) -> np.ndarray:
    """``[start, end)`` runs where a hysteresis switch on ``signal`` is on.

    On at the first sample ``> on``; off again at the first later sample ``< off``. Vectorised:
    the state at each sample is that of the last sample that crossed either threshold.
    """
    signal = np.asarray(signal, dtype=float)
    if signal.ndim != 1:
        raise ValueError(f"signal must be 1-D, got shape {signal.shape}")
    if not off < on:
        raise ValueError(f"need off < on for hysteresis, got on={on}, off={off}")
    above, below = signal > on, signal < off
    index = np.where(above | below, np.arange(len(signal)), -1)
    last = np.maximum.accumulate(index)
    state = np.where(last >= 0, above[np.maximum(last, 0)], False)
    edges = np.diff(np.concatenate([[False], state, [False]]).astype(np.int8))
    return np.stack([np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)], axis=1).astype(
        np.int64
    )


@dataclasses.dataclass(frozen=True)
class ForceThresholdDetector:
    """Insertion = a run of smoothed ``|F|`` between an on- and an off-threshold.

    Attributes
    ----------
    on_N, off_N : float
        Switch-on and switch-off thresholds on ``|F|``, newtons (``off_N < on_N``).
    min_duration_s : float
        Shorter runs are ignored.
    smoothing_s : float
        Width of the centred moving average applied to ``|F|`` first.
    """

    on_N: float = 8.0
    off_N: float = 3.0
    min_duration_s: float = 0.3
    smoothing_s: float = 0.1

    def __post_init__(self) -> None:
        if not 0 <= self.off_N < self.on_N:
            raise ValueError(f"need 0 <= off_N < on_N, got {self.off_N}, {self.on_N}")
        if self.min_duration_s < 0 or self.smoothing_s < 0:
            raise ValueError("min_duration_s and smoothing_s must be >= 0")

    def force_magnitude(self, demo: Demonstration, rate_hz: float = SAMPLE_RATE_HZ) -> np.ndarray:
        """Smoothed ``|F|`` (N) per sample."""
        if demo.force_N is None:
            raise DemonstrationError(f"{demo.source}: the threshold baseline needs 'force_N'")
        magnitude = np.linalg.norm(demo.force_N, axis=1)
        width = max(1, int(round(self.smoothing_s * rate_hz)))
        if width == 1:
            return magnitude
        padded = np.pad(magnitude, (width // 2, width - 1 - width // 2), mode="edge")
        return np.convolve(padded, np.ones(width) / width, mode="valid")

    def detect(self, demo: Demonstration, rate_hz: float = SAMPLE_RATE_HZ) -> np.ndarray:
        """(K, 2) int64 detected insertions ``[start, end)``."""
        segments = hysteresis_segments(self.force_magnitude(demo, rate_hz), self.on_N, self.off_N)
        keep = (segments[:, 1] - segments[:, 0]) >= self.min_duration_s * rate_hz
        return segments[keep]


def fit_force_threshold(
    demos: Sequence[Demonstration],
    on_grid_N: Sequence[float] = (3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0),
    off_fractions: Sequence[float] = (0.25, 0.5, 0.75),
    min_durations_s: Sequence[float] = (0.0, 0.2, 0.5, 1.0),
    smoothing_s: float = 0.1,
) -> ForceThresholdDetector:
    """The grid point with the best F1 (paper rule) on ``demos``; ties keep the first.

    ``off_N = fraction * on_N``. Deterministic: no randomness.
    """
    if not demos:
        raise ValueError("fit_force_threshold needs at least one demonstration")
    truth = []
    for demo in demos:
        if demo.insertion_intervals is None:
            raise DemonstrationError(f"{demo.source}: no 'insertion_intervals' to fit against")
        truth.append(demo.insertion_intervals)
    smoother = ForceThresholdDetector(smoothing_s=smoothing_s)
    magnitudes = [smoother.force_magnitude(demo) for demo in demos]
    best, best_f1 = None, -1.0
    for on, fraction in itertools.product(on_grid_N, off_fractions):
        raw = [hysteresis_segments(m, on, fraction * on) for m in magnitudes]
        for min_s in min_durations_s:
            min_n = min_s * SAMPLE_RATE_HZ
            predicted = [s[(s[:, 1] - s[:, 0]) >= min_n] for s in raw]
            scores = score_detections(predicted, truth)
            f1 = 2 * scores.tp / max(1, 2 * scores.tp + scores.fp + scores.fn)
            if f1 > best_f1:
                best_f1 = f1
                best = ForceThresholdDetector(on, fraction * on, min_s, smoothing_s)
    return best
