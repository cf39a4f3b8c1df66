"""Scoring detected insertions against the ground truth (paper Sec. VI-A, Table I).

The paper's rule: a detection is correct when ``|predicted ∩ true| / |true| > 0.5``. Each true
insertion is matched to at most one detection and vice versa (greedy, best ratio first). Then

- ``tp``: true insertions matched; ``fn``: true insertions left; ``fp``: detections left;
- recall ``tp / (tp + fn)``, precision ``tp / (tp + fp)``, each with a 95 % Wilson interval;
- the same again with the stricter intersection-over-union rule ``IoU >= 0.5``;
- start and end errors (seconds) of the matched pairs: mean absolute and median absolute.

Pure numpy: usable for any detector (the CNN, the force-threshold baseline, a student's).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from segdmp.data import SAMPLE_RATE_HZ

__all__ = [
    "DetectionScores",
    "wilson_interval",
    "coverage_ratio",
    "intersection_over_union",
    "match_segments",
    "score_detections",
]


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion ``successes / trials``.

    ``(p + z^2/2n ± z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)``; ``(nan, nan)`` when
    ``trials == 0``. With 55 of 58 it gives (0.859, 0.982).
    """
    if trials < 0 or not 0 <= successes <= max(trials, 0):
        raise ValueError(f"need 0 <= successes <= trials, got {successes}, {trials}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    if trials == 0:
        return (math.nan, math.nan)
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = successes / trials
    denom = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def _as_segments(segments, name: str) -> np.ndarray:
    seg = np.asarray(segments, dtype=np.int64).reshape(-1, 2) if len(segments) else np.zeros((0, 2))
    seg = seg.astype(np.int64)
    if np.any(seg[:, 1] <= seg[:, 0]):
        raise ValueError(
            f"{name}: segments must be [start, end) with end > start, got {seg.tolist()}"
        )
    return seg


def _intersection(pred: np.ndarray, true: np.ndarray) -> np.ndarray:
    lo = np.maximum(pred[:, None, 0], true[None, :, 0])
    hi = np.minimum(pred[:, None, 1], true[None, :, 1])
    return np.clip(hi - lo, 0, None).astype(float)


def coverage_ratio(pred: np.ndarray, true: np.ndarray) -> np.ndarray:
    """(P, T) ``|pred ∩ true| / |true|``: the paper's correctness ratio."""
    pred, true = _as_segments(pred, "pred"), _as_segments(true, "true")
    return _intersection(pred, true) / (true[:, 1] - true[:, 0])[None, :]


def intersection_over_union(pred: np.ndarray, true: np.ndarray) -> np.ndarray:
    """(P, T) ``|pred ∩ true| / |pred ∪ true|``."""
    pred, true = _as_segments(pred, "pred"), _as_segments(true, "true")
    inter = _intersection(pred, true)
    union = (pred[:, 1] - pred[:, 0])[:, None] + (true[:, 1] - true[:, 0])[None, :] - inter
    return inter / union


def match_segments(score: np.ndarray, accept) -> list[tuple[int, int]]:
    """Greedy one-to-one matching of (P, T) scores, best first; pairs where ``accept(score)``."""
    pairs = []
    used_p, used_t = set(), set()
    order = np.argsort(-score, axis=None, kind="stable")
    for flat in order:
        i, j = np.unravel_index(flat, score.shape)
        if i in used_p or j in used_t or not accept(score[i, j]):
            continue
        pairs.append((int(i), int(j)))
        used_p.add(i)
        used_t.add(j)
    return pairs


@dataclasses.dataclass(frozen=True)
class DetectionScores:
    """Table I and friends for one detector on one set of demonstrations.

    Attributes
    ----------
    tp, fp, fn : int
        Paper rule (``|pred ∩ true| / |true| > 0.5``).
    recall, precision : float
        With ``recall_ci``, ``precision_ci``: 95 % Wilson intervals.
    iou_tp, iou_fp, iou_fn : int
        The same counts under ``IoU >= 0.5``.
    iou_recall, iou_precision : float
    start_error_s, end_error_s : float
        Mean absolute start / end error of the paper-rule matches, seconds.
    median_start_error_s, median_end_error_s : float
    n_demonstrations, n_true : int
    """

    tp: int
    fp: int
    fn: int
    recall: float
    precision: float
    recall_ci: tuple[float, float]
    precision_ci: tuple[float, float]
    iou_tp: int
    iou_fp: int
    iou_fn: int
    iou_recall: float
    iou_precision: float
    start_error_s: float
    end_error_s: float
    median_start_error_s: float
    median_end_error_s: float
    n_demonstrations: int
    n_true: int

    def to_dict(self) -> dict:
        """JSON-ready; NaN becomes None."""
        out = {}
        for key, value in dataclasses.asdict(self).items():
            if isinstance(value, tuple):
                value = [None if math.isnan(v) else round(v, 6) for v in value]
            elif isinstance(value, float):
                value = None if math.isnan(value) else round(value, 6)
            out[key] = value
        return out

    def table(self, title: str = "CNN") -> str:
        """A plain-text Table I (the paper's layout) with the rates and intervals."""
        lo_r, hi_r = self.recall_ci
        lo_p, hi_p = self.precision_ci
        return "\n".join(
            [
                f"{title}: insertion detection on {self.n_demonstrations} demonstrations",
                f"{'':17}{'predicted +':>12}{'predicted -':>12}",
                f"{'actual +':17}{self.tp:>12d}{self.fn:>12d}",
                f"{'actual -':17}{self.fp:>12d}{'-':>12}",
                f"recall     {_pct(self.recall)}  (95 % CI {_pct(lo_r)} - {_pct(hi_r)})",
                f"precision  {_pct(self.precision)}  (95 % CI {_pct(lo_p)} - {_pct(hi_p)})",
                f"at IoU >= 0.5: recall {_pct(self.iou_recall)}, "
                f"precision {_pct(self.iou_precision)}",
                f"start error {self.start_error_s:.2f} s, end error {self.end_error_s:.2f} s "
                "(mean absolute, correct detections)",
            ]
        )


def _pct(x: float) -> str:
    return "  n/a" if math.isnan(x) else f"{100 * x:5.1f} %"


def _ratio(k: int, n: int) -> float:
    return k / n if n else math.nan


def score_detections(
    predicted: Sequence[np.ndarray],
    truth: Sequence[np.ndarray],
    rate_hz: float = SAMPLE_RATE_HZ,
) -> DetectionScores:
    """Score per-demonstration detections against ground-truth insertion intervals.

    Parameters
    ----------
    predicted, truth : sequences of (K, 2) int arrays
        One entry per demonstration, ``[start, end)`` sample indices.
    rate_hz : float
        Sample rate, for the errors in seconds.
    """
    if len(predicted) != len(truth):
        raise ValueError(
            f"predicted has {len(predicted)} demonstrations but truth has {len(truth)}"
        )
    if rate_hz <= 0:
        raise ValueError(f"rate_hz must be > 0, got {rate_hz}")
    tp = fp = fn = itp = ifp = ifn = 0
    start_err, end_err = [], []
    for k, (pred, true) in enumerate(zip(predicted, truth, strict=True)):
        pred = _as_segments(pred, f"predicted[{k}]")
        true = _as_segments(true, f"truth[{k}]")
        pairs = match_segments(coverage_ratio(pred, true), lambda r: r > 0.5)
        tp += len(pairs)
        fp += len(pred) - len(pairs)
        fn += len(true) - len(pairs)
        for i, j in pairs:
            start_err.append(abs(pred[i, 0] - true[j, 0]) / rate_hz)
            end_err.append(abs(pred[i, 1] - true[j, 1]) / rate_hz)
        iou_pairs = match_segments(intersection_over_union(pred, true), lambda r: r >= 0.5)
        itp += len(iou_pairs)
        ifp += len(pred) - len(iou_pairs)
        ifn += len(true) - len(iou_pairs)

    def stat(values, fn_):
        return float(fn_(values)) if values else math.nan

    return DetectionScores(
        tp=tp,
        fp=fp,
        fn=fn,
        recall=_ratio(tp, tp + fn),
        precision=_ratio(tp, tp + fp),
        recall_ci=wilson_interval(tp, tp + fn),
        precision_ci=wilson_interval(tp, tp + fp),
        iou_tp=itp,
        iou_fp=ifp,
        iou_fn=ifn,
        iou_recall=_ratio(itp, itp + ifn),
        iou_precision=_ratio(itp, itp + ifp),
        start_error_s=stat(start_err, np.mean),
        end_error_s=stat(end_err, np.mean),
        median_start_error_s=stat(start_err, np.median),
        median_end_error_s=stat(end_err, np.median),
        n_demonstrations=len(truth),
        n_true=tp + fn,
    )
