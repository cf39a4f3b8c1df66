"""Baselines the CNN must beat, each tuned on validation data. Pure numpy.

:class:`ReleaseWindowDetector`
    An insertion is the fixed window ``[r - L, r)`` before every gripper release ``r`` (the
    first sample after ``gripper_command`` goes from 1 to 0). It needs no wrench at all, and it
    is strong wherever the label ends at the release; its weakness is every release that is not
    an insertion (a pick-and-place, a put-down). :func:`fit_release_window` chooses ``L``.

:class:`ForceThresholdDetector`
    A hysteresis switch on the wrist force that motion does not explain. Under admittance
    control the hand's force moves the robot, ``F ≈ D v`` in free motion, so the contact signal
    is ``c = |F| - D_c |v|`` (frame-free: both are magnitudes), smoothed by a centred moving
    average. An "insertion" switches on when ``c`` rises above ``on_N`` and off when it falls
    below ``off_N`` (``off_N < on_N``: noise near one threshold does not chatter); runs closer
    than ``merge_gap_s`` are joined, runs shorter than ``min_duration_s`` dropped. With
    ``D_c = 0`` it is the plain ``|F|`` threshold. :func:`fit_force_threshold` chooses
    ``D_c``, both thresholds, the gap and the duration.

Both fits search a fixed grid for the best IoU F1 (the headline rule), ties broken by the
paper-rule F1 and then by the grid order; no randomness, so the same demonstrations always give
the same detector. The third baseline, gradient boosting on window features, is
:class:`segdmp.cnn.WindowFeatureDetector`.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Sequence

import numpy as np

from segdmp.cnn._evaluation import _scores_of
from segdmp.data import SAMPLE_RATE_HZ, Demonstration, DemonstrationError

__all__ = [
    "ReleaseWindowDetector",
    "ForceThresholdDetector",
    "gripper_releases",
    "hysteresis_segments",
    "fit_release_window",
    "fit_force_threshold",
    "fit_baselines",
]


def gripper_releases(demo: Demonstration) -> np.ndarray:
    """Sample indices where the gripper opens: the first 0 after a 1 in ``gripper_command``."""
    if demo.gripper_command is None:
        raise DemonstrationError(f"{demo.source}: this detector needs 'gripper_command'")
    closed = np.asarray(demo.gripper_command) == 1
    return np.flatnonzero(closed[:-1] & ~closed[1:]).astype(np.int64) + 1


@dataclasses.dataclass(frozen=True)
class ReleaseWindowDetector:
    """An insertion is the ``window_s`` seconds before every gripper release.

    Attributes
    ----------
    window_s : float
        Length of the window that ends at the release, seconds (> 0).
    name : str
    """

    window_s: float = 6.0
    name: str = "release window"

    def __post_init__(self) -> None:
        if not self.window_s > 0:
            raise ValueError(f"window_s must be > 0, got {self.window_s}")

    def detect(self, demo: Demonstration, rate_hz: float = SAMPLE_RATE_HZ) -> np.ndarray:
        """(K, 2) int64 ``[release - window, release)`` per release (clipped at 0)."""
        releases = gripper_releases(demo)
        length = max(1, int(round(self.window_s * rate_hz)))
        starts = np.maximum(releases - length, 0)
        return np.stack([starts, releases], axis=1).astype(np.int64).reshape(-1, 2)

    def settings(self) -> dict:
        """JSON-ready parameters."""
        return {"window_s": self.window_s}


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


def _join_close(segments: np.ndarray, gap: int) -> np.ndarray:
    """Join runs separated by fewer than ``gap`` samples."""
    if len(segments) < 2 or gap <= 0:
        return segments
    new = np.concatenate([[True], segments[1:, 0] - segments[:-1, 1] >= gap])
    first = np.flatnonzero(new)
    last = np.concatenate([first[1:], [len(segments)]]) - 1
    return np.stack([segments[first, 0], segments[last, 1]], axis=1)


@dataclasses.dataclass(frozen=True)
class ForceThresholdDetector:
    """Insertion = a run of the contact signal ``|F| - D_c |v|`` between two thresholds.

    Attributes
    ----------
    on_N, off_N : float
        Switch-on and switch-off thresholds, newtons (``0 <= off_N < on_N``).
    damping_Nspm : float
        ``D_c``, N s/m: the part of ``|F|`` that the motion explains is subtracted (0: plain
        ``|F|``; needs ``linear_velocity_mps`` when > 0).
    min_duration_s : float
        Shorter runs are ignored.
    merge_gap_s : float
        Runs closer than this are one insertion.
    smoothing_s : float
        Width of the centred moving average applied to the signal first.
    name : str
    """

    on_N: float = 8.0
    off_N: float = 3.0
    damping_Nspm: float = 0.0
    min_duration_s: float = 0.3
    merge_gap_s: float = 0.0
    smoothing_s: float = 0.1
    name: str = "force threshold"

    def __post_init__(self) -> None:
        if not 0 <= self.off_N < self.on_N:
            raise ValueError(f"need 0 <= off_N < on_N, got {self.off_N}, {self.on_N}")
        for field in ("damping_Nspm", "min_duration_s", "merge_gap_s", "smoothing_s"):
            if not getattr(self, field) >= 0:
                raise ValueError(f"{field} must be >= 0, got {getattr(self, field)}")

    def contact_signal(self, demo: Demonstration, rate_hz: float = SAMPLE_RATE_HZ) -> np.ndarray:
        """Smoothed ``|F| - D_c |v|`` (N) per sample."""
        return _smooth(_contact(demo, self.damping_Nspm), self.smoothing_s, rate_hz)

    def detect(self, demo: Demonstration, rate_hz: float = SAMPLE_RATE_HZ) -> np.ndarray:
        """(K, 2) int64 detected insertions ``[start, end)``."""
        return self._runs(self.contact_signal(demo, rate_hz), rate_hz)

    def _runs(self, signal: np.ndarray, rate_hz: float) -> np.ndarray:
        segments = hysteresis_segments(signal, self.on_N, self.off_N)
        segments = _join_close(segments, int(round(self.merge_gap_s * rate_hz)))
        keep = (segments[:, 1] - segments[:, 0]) >= self.min_duration_s * rate_hz
        return segments[keep].reshape(-1, 2)

    def settings(self) -> dict:
        """JSON-ready parameters."""
        return {k: v for k, v in dataclasses.asdict(self).items() if k != "name"}


def _contact(demo: Demonstration, damping_Nspm: float) -> np.ndarray:
    if demo.force_N is None:
        raise DemonstrationError(f"{demo.source}: the force-threshold detector needs 'force_N'")
    signal = np.linalg.norm(demo.force_N, axis=1)
    if damping_Nspm > 0:
        if demo.linear_velocity_mps is None:
            raise DemonstrationError(f"{demo.source}: damping_Nspm > 0 needs 'linear_velocity_mps'")
        signal = signal - damping_Nspm * np.linalg.norm(demo.linear_velocity_mps, axis=1)
    return signal


def _smooth(signal: np.ndarray, width_s: float, rate_hz: float) -> np.ndarray:
    width = max(1, int(round(width_s * rate_hz)))
    if width == 1:
        return signal
    padded = np.pad(signal, (width // 2, width - 1 - width // 2), mode="edge")
    return np.convolve(padded, np.ones(width) / width, mode="valid")


def _truth(demos: Sequence[Demonstration]) -> list[np.ndarray]:
    if not demos:
        raise ValueError("a baseline needs at least one demonstration to be fitted on")
    truth = []
    for demo in demos:
        if demo.insertion_intervals is None:
            raise DemonstrationError(f"{demo.source}: no 'insertion_intervals' to fit against")
        truth.append(demo.insertion_intervals)
    return truth


def _fit_key(predicted: list[np.ndarray], truth: list[np.ndarray]) -> tuple[float, float]:
    scores = _scores_of(predicted, truth, SAMPLE_RATE_HZ)
    return (np.nan_to_num(scores.iou_f1), np.nan_to_num(scores.f1))


def fit_release_window(
    demos: Sequence[Demonstration],
    windows_s: Sequence[float] = tuple(np.round(np.arange(0.5, 12.01, 0.25), 2)),
) -> ReleaseWindowDetector:
    """The window length with the best IoU F1 on ``demos`` (ties: the shorter window)."""
    truth = _truth(demos)
    releases = [gripper_releases(demo) for demo in demos]
    best, best_key = None, (-1.0, -1.0)
    for window_s in windows_s:
        detector = ReleaseWindowDetector(float(window_s))
        length = max(1, int(round(window_s * SAMPLE_RATE_HZ)))
        predicted = [
            np.stack([np.maximum(r - length, 0), r], axis=1).reshape(-1, 2) for r in releases
        ]
        key = _fit_key(predicted, truth)
        if key > best_key:
            best, best_key = detector, key
    return best


def fit_force_threshold(
    demos: Sequence[Demonstration],
    damping_grid_Nspm: Sequence[float] = (0.0, 40.0, 80.0, 120.0),
    on_grid_N: Sequence[float] = (2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0),
    off_fractions: Sequence[float] = (0.25, 0.5, 0.75),
    merge_gaps_s: Sequence[float] = (0.0, 0.5, 1.5),
    min_durations_s: Sequence[float] = (0.0, 0.5, 1.0, 2.0),
    smoothing_s: float = 0.1,
) -> ForceThresholdDetector:
    """The grid point with the best IoU F1 on ``demos`` (module docstring); ``off = f * on``."""
    truth = _truth(demos)
    best, best_key = None, (-1.0, -1.0)
    for damping in damping_grid_Nspm:
        signals = [_smooth(_contact(d, damping), smoothing_s, SAMPLE_RATE_HZ) for d in demos]
        for on, fraction in itertools.product(on_grid_N, off_fractions):
            raw = [hysteresis_segments(s, on, fraction * on) for s in signals]
            for gap_s, min_s in itertools.product(merge_gaps_s, min_durations_s):
                detector = ForceThresholdDetector(
                    on_N=on,
                    off_N=fraction * on,
                    damping_Nspm=damping,
                    min_duration_s=min_s,
                    merge_gap_s=gap_s,
                    smoothing_s=smoothing_s,
                )
                gap, min_n = int(round(gap_s * SAMPLE_RATE_HZ)), min_s * SAMPLE_RATE_HZ
                predicted = []
                for segments in raw:
                    joined = _join_close(segments, gap)
                    predicted.append(joined[(joined[:, 1] - joined[:, 0]) >= min_n])
                key = _fit_key(predicted, truth)
                if key > best_key:
                    best, best_key = detector, key
    return best


def fit_baselines(
    demos: Sequence[Demonstration], seed: int = 0, boosting_iterations: int = 100
) -> list:
    """The three baselines, each fitted on ``demos`` (deterministic; ``seed`` for boosting).

    Returns ``[ReleaseWindowDetector, ForceThresholdDetector, WindowFeatureDetector]``.
    """
    from segdmp.cnn._window_features import fit_window_features

    demos = list(demos)
    return [
        fit_release_window(demos),
        fit_force_threshold(demos),
        fit_window_features(demos, seed, max_iter=boosting_iterations),
    ]
