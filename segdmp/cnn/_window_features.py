"""A classical learner on the CNN's own windows: gradient boosting on per-channel statistics.

The same stride-10, 1000-sample windows and eq. 15 labels the CNN is trained on
(:func:`segdmp.cnn.window_labels`). Each window is described by statistics of its 9 signals
and of three magnitudes (``|F|``, ``|T|``, ``|v|``): over each of ``n_blocks`` equal blocks
of the window (10 blocks of 0.8 s by default), the mean, standard deviation, minimum and
maximum; 12 x 10 x 4 = 480 features. The blocks keep coarse timing, so the regressors can say
where in the window an insertion starts and ends.

Three scikit-learn ``HistGradientBoosting`` models are fitted (:func:`fit_window_features`): a
classifier (insertion or not) on the labelled windows, and two regressors for the insertion's
start and end (fractions of the window) on the positive windows. The window outputs are merged
exactly as the CNN's (:func:`segdmp.cnn.detection_from_outputs`: ``p > 0.95``, at least 3
windows, medians).

Seeded and deterministic: fixed hyper-parameters, no early stopping, a fixed ``random_state``,
and fitting and prediction on one thread (histogram sums in another thread order would change
the last bits).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from segdmp._threads import single_threaded
from segdmp.cnn._detection import (
    DETECTION_THRESHOLD,
    MIN_WINDOWS,
    Detection,
    check_merge_settings,
    demonstration_signals,
    detection_from_outputs,
)
from segdmp.cnn._windows import WINDOW_SAMPLES, WINDOW_STRIDE, pad_signals, window_labels
from segdmp.cnn._windows import window_starts as _window_starts
from segdmp.data import Demonstration, DemonstrationError

__all__ = ["N_BLOCKS", "window_features", "WindowFeatureDetector", "fit_window_features"]

N_BLOCKS = 10
"""Blocks per window whose statistics are features (100 samples each for 1000-sample windows)."""
_STATISTICS = ("mean", "std", "min", "max")


def _channels(signals: np.ndarray) -> np.ndarray:
    """(N, 12): the 9 signals and ``|F|``, ``|T|``, ``|v|``."""
    magnitudes = [np.linalg.norm(signals[:, k : k + 3], axis=1) for k in (0, 3, 6)]
    return np.column_stack([signals, *magnitudes]).astype(np.float64)


def window_features(
    signals: np.ndarray,
    starts: np.ndarray,
    window: int = WINDOW_SAMPLES,
    n_blocks: int = N_BLOCKS,
) -> np.ndarray:
    """Per-block statistics of the windows ``[n, n + window)`` of (already padded) signals.

    Parameters
    ----------
    signals : (T, 9) array
        ``Fx Fy Fz Tx Ty Tz Vx Vy Vz``, padded so every window lies inside.
    starts : (M,) int
        Window starts.
    window, n_blocks : int
        ``window`` must be a multiple of ``n_blocks``.

    Returns
    -------
    (M, 12 * n_blocks * 4) float64
        Ordered as (channel, block, statistic), statistics ``mean std min max``.
    """
    if n_blocks < 1 or window % n_blocks:
        raise ValueError(f"window {window} must be a multiple of n_blocks {n_blocks}")
    starts = np.asarray(starts, dtype=np.int64)
    x = _channels(np.asarray(signals))
    if len(starts) and (starts.min() < 0 or starts.max() + window > len(x)):
        raise ValueError(f"windows must lie inside the {len(x)} samples of signals")
    block = window // n_blocks
    block_starts = (starts[:, None] + block * np.arange(n_blocks)[None, :]).ravel()
    total = np.concatenate([np.zeros((1, x.shape[1])), np.cumsum(x, axis=0)])
    total_sq = np.concatenate([np.zeros((1, x.shape[1])), np.cumsum(x * x, axis=0)])
    mean = (total[block_starts + block] - total[block_starts]) / block
    mean_sq = (total_sq[block_starts + block] - total_sq[block_starts]) / block
    std = np.sqrt(np.maximum(mean_sq - mean * mean, 0.0))
    # windows share blocks (stride 10, blocks of 100): min and max once per distinct block
    unique, inverse = np.unique(block_starts, return_inverse=True)
    views = np.lib.stride_tricks.sliding_window_view(x, block, axis=0)  # (T - block + 1, C, block)
    lo = views[unique].min(axis=-1)[inverse]
    hi = views[unique].max(axis=-1)[inverse]
    stats = np.stack([mean, std, lo, hi], axis=-1)  # (M * blocks, C, 4)
    stats = stats.reshape(len(starts), n_blocks, x.shape[1], len(_STATISTICS))
    return stats.transpose(0, 2, 1, 3).reshape(len(starts), -1)


def _demo_windows(demo, window: int) -> tuple[np.ndarray, np.ndarray, int]:
    signals = demonstration_signals(demo)
    starts = _window_starts(len(signals), window, WINDOW_STRIDE)
    padded = pad_signals(signals, window, WINDOW_STRIDE)
    return window_features(padded, starts, window), starts, len(signals)


@dataclasses.dataclass(frozen=True)
class WindowFeatureDetector:
    """Gradient boosting on window statistics, as a :class:`segdmp.cnn.Detector`.

    Build it with :func:`fit_window_features`.

    Attributes
    ----------
    classifier, start_regressor, end_regressor : fitted scikit-learn estimators
    threshold, min_windows : float, int
        The merge settings (the CNN's by default).
    window : int
        Window length, samples.
    seed : int
        The ``random_state`` the models were fitted with.
    n_fit_windows : int
        Labelled windows the classifier was fitted on.
    name : str
    """

    classifier: Any
    start_regressor: Any
    end_regressor: Any
    threshold: float = DETECTION_THRESHOLD
    min_windows: int = MIN_WINDOWS
    window: int = WINDOW_SAMPLES
    seed: int = 0
    n_fit_windows: int = 0
    max_iter: int = 100
    name: str = "gradient boosting (window statistics)"

    def __post_init__(self) -> None:
        check_merge_settings(self.threshold, self.min_windows)

    @single_threaded
    def window_outputs(self, demo) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """``starts``, ``p_insertion``, ``location`` (M, 2) and the demonstration's length."""
        features, starts, n = _demo_windows(demo, self.window)
        p = self.classifier.predict_proba(features)[:, 1]
        location = np.column_stack(
            [self.start_regressor.predict(features), self.end_regressor.predict(features)]
        )
        return starts, p, location, n

    def detection(self, demo) -> Detection:
        """Segments, their confidence and every window's output."""
        starts, p, location, n = self.window_outputs(demo)
        return detection_from_outputs(
            starts, p, location, n, self.window, self.threshold, self.min_windows
        )

    def detect(self, demo) -> np.ndarray:
        """(K, 2) int64 detected insertions ``[start, end)``."""
        return self.detection(demo).segments

    def settings(self) -> dict:
        """JSON-ready description."""
        return {
            "features": f"{N_BLOCKS} blocks x 12 channels x {'/'.join(_STATISTICS)}",
            "model": f"HistGradientBoosting, {self.max_iter} iterations, learning rate 0.1, "
            "31 leaves, 63 bins",
            "seed": self.seed,
            "n_fit_windows": self.n_fit_windows,
            "threshold": self.threshold,
            "min_windows": self.min_windows,
        }


def fit_window_features(
    demos: Sequence[Demonstration],
    seed: int = 0,
    window: int = WINDOW_SAMPLES,
    max_iter: int = 100,
) -> WindowFeatureDetector:
    """Fit the classifier and the two regressors on the eq. 15 windows of ``demos``.

    Raises
    ------
    ValueError
        When the windows hold no positive or no negative window.
    """
    # loaded before the thread limit is taken, so that it covers scikit-learn's OpenMP
    import sklearn.ensemble  # noqa: F401

    return _fit_window_features(demos, seed, window, max_iter)


@single_threaded
def _fit_window_features(
    demos: Sequence[Demonstration], seed: int, window: int, max_iter: int
) -> WindowFeatureDetector:
    from sklearn.ensemble import HistGradientBoostingClassifier, HistGradientBoostingRegressor

    if not demos:
        raise ValueError("fit_window_features needs at least one demonstration")
    if int(seed) != seed or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed}")
    if int(max_iter) != max_iter or max_iter < 1:
        raise ValueError(f"max_iter must be an integer >= 1, got {max_iter}")
    features, labels, targets = [], [], []
    for demo in demos:
        if demo.insertion_intervals is None:
            raise DemonstrationError(f"{demo.source}: no 'insertion_intervals' to fit against")
        x, starts, _ = _demo_windows(demo, window)
        y, t = window_labels(starts, demo.insertion_intervals, window)
        used = y >= 0
        features.append(x[used])
        labels.append(y[used])
        targets.append(t[used])
    x, y, t = np.concatenate(features), np.concatenate(labels), np.concatenate(targets)
    n_pos, n_neg = int(np.sum(y == 1)), int(np.sum(y == 0))
    if n_pos == 0 or n_neg == 0:
        raise ValueError(
            f"the windows hold {n_pos} positive and {n_neg} negative windows; eq. 15 needs both"
        )
    common = dict(
        max_iter=max_iter,
        learning_rate=0.1,
        max_leaf_nodes=31,
        max_bins=63,  # split finding costs bins x features per node; 63 bins: 4x faster
        early_stopping=False,
        random_state=int(seed),
    )
    # no class weights: weighted binning costs minutes, and the classes are 1 : 2 at most
    classifier = HistGradientBoostingClassifier(**common).fit(x, y)
    positive = y == 1
    start = HistGradientBoostingRegressor(**common).fit(x[positive], t[positive, 0])
    end = HistGradientBoostingRegressor(**common).fit(x[positive], t[positive, 1])
    return WindowFeatureDetector(
        classifier,
        start,
        end,
        window=window,
        seed=int(seed),
        n_fit_windows=len(y),
        max_iter=max_iter,
    )
