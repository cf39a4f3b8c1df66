"""Scoring detected insertions against the ground truth (paper Sec. VI-A, Table I). Pure numpy.

Two rules decide whether a detection ``P`` finds a true insertion ``T``:

- **IoU** (the headline): ``|P ∩ T| / |P ∪ T| >= 0.5``. A detection must be about as long as
  the insertion and in the right place.
- **The paper's rule**: ``|P ∩ T| / |T| > 0.5``. Lenient: a detection that covers the whole
  demonstration finds its insertion.

Under each rule, each true insertion is matched to at most one detection and vice versa, with
as many matches as the rule allows (:func:`match_segments`). Then ``tp``: true insertions
matched; ``fn``: true insertions left; ``fp``: detections left; recall ``tp / (tp + fn)`` and
precision ``tp / (tp + fp)``, each with a 95 % Wilson interval. Start and end errors (seconds)
are measured on the paper-rule matches (the insertions the detector found at all): mean, median
and 90th percentile of the absolute error.

Breakdowns: per task (the demonstration's ``metadata["task"]``), and, for demonstrations without
any insertion, per *negative kind*: ``metadata["negative_kind"]`` (or ``negative_kind`` in
``metadata["dataset_spec"]``) when the dataset records one, else the task. On a negative every
detection is a false positive under both rules.

Usable for any detector (:class:`segdmp.cnn.Detector`): the CNN, the baselines, a student's.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np

from segdmp.data import SAMPLE_RATE_HZ, Demonstration, DemonstrationError

__all__ = [
    "IOU_THRESHOLD",
    "PAPER_COVERAGE",
    "DetectionScores",
    "NegativeScores",
    "wilson_interval",
    "coverage_ratio",
    "intersection_over_union",
    "match_segments",
    "demonstration_groups",
    "score_detections",
    "evaluate_detectors",
    "comparison_table",
]

IOU_THRESHOLD = 0.5
"""A detection finds an insertion when their IoU is at least this (the headline rule)."""
PAPER_COVERAGE = 0.5
"""The paper's rule: a detection finds an insertion when it covers more than this share of it."""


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

    from segdmp._stats import wilson_interval as wilson

    return wilson(int(successes), int(trials), float(norm.ppf(0.5 + confidence / 2.0)))


def _as_segments(segments, name: str) -> np.ndarray:
    seg = np.asarray(segments)
    seg = np.zeros((0, 2), dtype=np.int64) if seg.size == 0 else seg.reshape(-1, 2)
    if seg.dtype.kind not in "iu":
        if seg.dtype.kind != "f" or not np.all(np.isfinite(seg)) or np.any(seg != np.round(seg)):
            raise ValueError(f"{name}: segments must be integer sample indices, got {seg.tolist()}")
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


def _ratios(pred: np.ndarray, true: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(P, T) coverage ``|pred ∩ true| / |true|`` and IoU of checked segment arrays."""
    inter = _intersection(pred, true)
    true_length = (true[:, 1] - true[:, 0])[None, :]
    union = (pred[:, 1] - pred[:, 0])[:, None] + true_length - inter
    return inter / true_length, inter / union


def coverage_ratio(pred: np.ndarray, true: np.ndarray) -> np.ndarray:
    """(P, T) ``|pred ∩ true| / |true|``: the paper's correctness ratio."""
    return _ratios(_as_segments(pred, "pred"), _as_segments(true, "true"))[0]


def intersection_over_union(pred: np.ndarray, true: np.ndarray) -> np.ndarray:
    """(P, T) ``|pred ∩ true| / |pred ∪ true|``."""
    return _ratios(_as_segments(pred, "pred"), _as_segments(true, "true"))[1]


def match_segments(score: np.ndarray, accept: Callable[[float], bool]) -> list[tuple[int, int]]:
    """One-to-one matching of (P, T) scores: as many accepted pairs as possible.

    Among the matchings with the most pairs where ``accept(score)``, the one with the largest
    total score (``scipy.optimize.linear_sum_assignment`` on ``1 + score / (K + 1)`` per
    accepted pair, ``K = min(P, T)``: the count dominates, the score breaks ties). A greedy
    best-first matching can lose a pair to a detection that covers two insertions.

    Returns
    -------
    list of (i, j)
        Row ``i`` of ``score`` matched to column ``j``, sorted by ``i``.
    """
    from scipy.optimize import linear_sum_assignment

    score = np.asarray(score, dtype=float)
    if score.size == 0:
        return []
    ok = np.vectorize(accept, otypes=[bool])(score)
    if not ok.any():
        return []
    weight = np.where(ok, 1.0 + np.clip(score, 0.0, 1.0) / (min(score.shape) + 1), 0.0)
    rows, cols = linear_sum_assignment(weight, maximize=True)
    return [(int(i), int(j)) for i, j in zip(rows, cols, strict=True) if ok[i, j]]


@dataclasses.dataclass(frozen=True)
class NegativeScores:
    """False detections on the demonstrations of one negative kind (no insertion in them).

    Attributes
    ----------
    n_demonstrations : int
    fp : int
        Detections on them (all false, under either rule).
    demonstrations_with_fp : int
        How many of them got at least one detection.
    fp_rate : float
        ``demonstrations_with_fp / n_demonstrations``, with ``fp_rate_ci`` (95 % Wilson).
    """

    n_demonstrations: int
    fp: int
    demonstrations_with_fp: int
    fp_rate: float
    fp_rate_ci: tuple[float, float]


@dataclasses.dataclass(frozen=True)
class DetectionScores:
    """One detector on one set of demonstrations (see the module docstring for the rules).

    Attributes
    ----------
    tp, fp, fn : int
        The paper's rule (``|pred ∩ true| / |true| > 0.5``).
    recall, precision : float
        Paper rule, with ``recall_ci``, ``precision_ci``: 95 % Wilson intervals.
    iou_tp, iou_fp, iou_fn : int
        The same counts under ``IoU >= 0.5`` (the headline).
    iou_recall, iou_precision : float
        With ``iou_recall_ci``, ``iou_precision_ci``.
    start_error_s, end_error_s : float
        Mean absolute start / end error of the paper-rule matches, seconds.
    median_start_error_s, median_end_error_s, p90_start_error_s, p90_end_error_s : float
        Median and 90th percentile of the same errors, seconds.
    n_demonstrations, n_true, n_predicted : int
    by_task : mapping of str to DetectionScores
        The same scores on each task's demonstrations (empty when no tasks were given).
    by_negative_kind : mapping of str to NegativeScores
        False detections on the demonstrations without an insertion, per kind.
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
    iou_recall_ci: tuple[float, float]
    iou_precision_ci: tuple[float, float]
    start_error_s: float
    end_error_s: float
    median_start_error_s: float
    median_end_error_s: float
    p90_start_error_s: float
    p90_end_error_s: float
    n_demonstrations: int
    n_true: int
    n_predicted: int
    by_task: Mapping[str, DetectionScores] = dataclasses.field(default_factory=dict)
    by_negative_kind: Mapping[str, NegativeScores] = dataclasses.field(default_factory=dict)

    @property
    def f1(self) -> float:
        """F1 under the paper's rule (0 when nothing was found; nan without any insertion)."""
        return _f1(self.tp, self.fp, self.fn)

    @property
    def iou_f1(self) -> float:
        """F1 under ``IoU >= 0.5``."""
        return _f1(self.iou_tp, self.iou_fp, self.iou_fn)

    def to_dict(self) -> dict:
        """JSON-ready (rounded to 6 digits); NaN becomes None."""
        out = {}
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name in ("by_task", "by_negative_kind"):
                value = {k: _json_value(v) for k, v in value.items()}
            out[field.name] = _json_value(value)
        out["f1"] = _json_value(self.f1)
        out["iou_f1"] = _json_value(self.iou_f1)
        return out

    def table(self, title: str = "CNN") -> str:
        """Plain text: both rules side by side (IoU first), the timing errors, the breakdowns."""
        lines = [
            f"{title}: {self.n_demonstrations} demonstrations, {self.n_true} insertions, "
            f"{self.n_predicted} detections",
            f"{'':14}{'IoU >= 0.5 (headline)':>30}{'paper: covers > 50 % of true':>32}",
            f"{'found / false':14}{f'{self.iou_tp} of {self.n_true}, {self.iou_fp} false':>30}"
            f"{f'{self.tp} of {self.n_true}, {self.fp} false':>32}",
            f"{'recall':14}{_rate(self.iou_recall, self.iou_recall_ci):>30}"
            f"{_rate(self.recall, self.recall_ci):>32}",
            f"{'precision':14}{_rate(self.iou_precision, self.iou_precision_ci):>30}"
            f"{_rate(self.precision, self.precision_ci):>32}",
            f"{'F1':14}{_pct(self.iou_f1):>30}{_pct(self.f1):>32}",
            f"start error: median {_seconds(self.median_start_error_s)}, p90 "
            f"{_seconds(self.p90_start_error_s)}; end error: median "
            f"{_seconds(self.median_end_error_s)}, p90 {_seconds(self.p90_end_error_s)} "
            "(insertions found by the paper's rule)",
        ]
        if self.by_task:
            lines.append(
                f"{'task':>14}{'demos':>7}{'insertions':>12}{'IoU found':>11}{'paper found':>13}"
                f"{'false +':>9}"
            )
            for task, s in self.by_task.items():
                lines.append(
                    f"{task:>14}{s.n_demonstrations:>7d}{s.n_true:>12d}{s.iou_tp:>11d}"
                    f"{s.tp:>13d}{s.fp:>9d}"
                )
        if self.by_negative_kind:
            lines.append(
                "negatives: "
                + "; ".join(
                    f"{kind} {s.demonstrations_with_fp} of {s.n_demonstrations} with a false "
                    f"detection ({s.fp} in all)"
                    for kind, s in self.by_negative_kind.items()
                )
            )
        return "\n".join(lines)


def _f1(tp: int, fp: int, fn: int) -> float:
    if tp + fn == 0:
        return math.nan
    return 2 * tp / (2 * tp + fp + fn)


def _json_value(value):
    if dataclasses.is_dataclass(value):
        return (
            value.to_dict() if hasattr(value, "to_dict") else _json_value(dataclasses.asdict(value))
        )
    if isinstance(value, dict):
        return {k: _json_value(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_json_value(v) for v in value]
    if isinstance(value, float):
        return None if math.isnan(value) else round(value, 6)
    return value


def _pct(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{100 * x:.1f} %"


def _rate(x: float, ci: tuple[float, float]) -> str:
    if math.isnan(x):
        return "n/a"
    return f"{100 * x:5.1f} % ({100 * ci[0]:.1f}-{100 * ci[1]:.1f})"


def _seconds(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{x:.2f} s"


def _ratio(k: int, n: int) -> float:
    return k / n if n else math.nan


def demonstration_groups(demo: Demonstration) -> tuple[str, str | None]:
    """``(task, negative kind)`` of a demonstration for the breakdowns (module docstring).

    The kind is None when the demonstration holds an insertion.
    """
    meta = demo.metadata
    task = str(meta.get("task", "unknown"))
    if demo.insertion_intervals is not None and len(demo.insertion_intervals):
        return task, None
    spec = meta.get("dataset_spec") if isinstance(meta.get("dataset_spec"), dict) else {}
    kind = meta.get("negative_kind") or spec.get("negative_kind") or task
    return task, str(kind)


def _scores_of(
    predicted: list[np.ndarray], truth: list[np.ndarray], rate_hz: float
) -> DetectionScores:
    tp = fp = fn = itp = ifp = ifn = 0
    start_err, end_err = [], []
    for pred, true in zip(predicted, truth, strict=True):
        pairs, iou_pairs = [], []
        if len(pred) and len(true):
            coverage, iou = _ratios(pred, true)
            pairs = match_segments(coverage, lambda r: r > PAPER_COVERAGE)
            iou_pairs = match_segments(iou, lambda r: r >= IOU_THRESHOLD)
        tp += len(pairs)
        fp += len(pred) - len(pairs)
        fn += len(true) - len(pairs)
        for i, j in pairs:
            start_err.append(abs(int(pred[i, 0]) - int(true[j, 0])) / rate_hz)
            end_err.append(abs(int(pred[i, 1]) - int(true[j, 1])) / rate_hz)
        itp += len(iou_pairs)
        ifp += len(pred) - len(iou_pairs)
        ifn += len(true) - len(iou_pairs)

    def stat(values, fn_):
        return float(fn_(values)) if values else math.nan

    def p90(values):
        return np.percentile(values, 90)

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
        iou_recall_ci=wilson_interval(itp, itp + ifn),
        iou_precision_ci=wilson_interval(itp, itp + ifp),
        start_error_s=stat(start_err, np.mean),
        end_error_s=stat(end_err, np.mean),
        median_start_error_s=stat(start_err, np.median),
        median_end_error_s=stat(end_err, np.median),
        p90_start_error_s=stat(start_err, p90),
        p90_end_error_s=stat(end_err, p90),
        n_demonstrations=len(truth),
        n_true=tp + fn,
        n_predicted=sum(len(p) for p in predicted),
    )


def score_detections(
    predicted: Sequence[np.ndarray],
    truth: Sequence[np.ndarray],
    rate_hz: float = SAMPLE_RATE_HZ,
    tasks: Sequence[str] | None = None,
    negative_kinds: Sequence[str | None] | None = None,
) -> DetectionScores:
    """Score per-demonstration detections against ground-truth insertion intervals.

    Parameters
    ----------
    predicted, truth : sequences of (K, 2) int arrays
        One entry per demonstration, ``[start, end)`` sample indices.
    rate_hz : float
        Sample rate, for the errors in seconds.
    tasks : sequence of str, optional
        Task of each demonstration, for ``by_task``.
    negative_kinds : sequence of str or None, optional
        Kind of each demonstration without an insertion (None for the others), for
        ``by_negative_kind``; by default the task.
    """
    if len(predicted) != len(truth):
        raise ValueError(
            f"predicted has {len(predicted)} demonstrations but truth has {len(truth)}"
        )
    if not rate_hz > 0:
        raise ValueError(f"rate_hz must be > 0, got {rate_hz}")
    pred = [_as_segments(p, f"predicted[{k}]") for k, p in enumerate(predicted)]
    true = [_as_segments(t, f"truth[{k}]") for k, t in enumerate(truth)]
    scores = _scores_of(pred, true, rate_hz)
    for name, values in (("tasks", tasks), ("negative_kinds", negative_kinds)):
        if values is not None and len(values) != len(true):
            raise ValueError(f"{name} has {len(values)} entries for {len(true)} demonstrations")
    if tasks is None and negative_kinds is None:
        return scores
    by_task = {}
    if tasks is not None:
        for task in sorted(set(tasks)):
            rows = [k for k, t in enumerate(tasks) if t == task]
            by_task[task] = _scores_of([pred[k] for k in rows], [true[k] for k in rows], rate_hz)
    kinds = negative_kinds if negative_kinds is not None else tasks
    by_kind = {}
    negatives = [k for k in range(len(true)) if len(true[k]) == 0 and kinds[k] is not None]
    for kind in sorted({kinds[k] for k in negatives}):
        rows = [k for k in negatives if kinds[k] == kind]
        hit = sum(len(pred[k]) > 0 for k in rows)
        by_kind[kind] = NegativeScores(
            n_demonstrations=len(rows),
            fp=sum(len(pred[k]) for k in rows),
            demonstrations_with_fp=hit,
            fp_rate=hit / len(rows),
            fp_rate_ci=wilson_interval(hit, len(rows)),
        )
    return dataclasses.replace(scores, by_task=by_task, by_negative_kind=by_kind)


def evaluate_detectors(
    detectors: Sequence,
    demos: Iterable[Demonstration],
    rate_hz: float = SAMPLE_RATE_HZ,
    progress: bool = False,
    total: int | None = None,
) -> dict[str, DetectionScores]:
    """Score several :class:`segdmp.cnn.Detector` s on the same demonstrations, read once.

    Parameters
    ----------
    detectors : sequence of Detector
        Their ``name`` s must differ.
    demos : iterable of Demonstration
        With ground-truth ``insertion_intervals`` (a split's files can be streamed).
    progress : bool
        Show a tqdm bar over the demonstrations (``total`` sets its length).

    Returns
    -------
    dict
        ``{detector.name: DetectionScores}`` with the per-task and per-negative-kind breakdowns,
        in the order of ``detectors``.
    """
    names = [d.name for d in detectors]
    if len(set(names)) != len(names):
        raise ValueError(f"detector names must differ, got {names}")
    if progress:
        from tqdm.auto import tqdm

        demos = tqdm(demos, total=total, desc="evaluate", unit="demo", leave=False)
    predicted: dict[str, list[np.ndarray]] = {name: [] for name in names}
    truth, tasks, kinds = [], [], []
    for demo in demos:
        if demo.insertion_intervals is None:
            raise DemonstrationError(f"{demo.source}: no ground-truth 'insertion_intervals'")
        truth.append(demo.insertion_intervals)
        task, kind = demonstration_groups(demo)
        tasks.append(task)
        kinds.append(kind)
        for detector in detectors:
            predicted[detector.name].append(detector.detect(demo))
    return {name: score_detections(predicted[name], truth, rate_hz, tasks, kinds) for name in names}


def comparison_table(scores: Mapping[str, DetectionScores]) -> str:
    """One row per detector: IoU (headline) and paper-rule rates, F1 and timing errors."""
    width = max([len("detector"), *map(len, scores)]) + 2
    header = (
        f"{'detector':<{width}}{'IoU recall':>11}{'IoU prec.':>10}{'IoU F1':>8}"
        f"{'paper rec.':>11}{'paper prec.':>12}{'start err med/p90':>19}{'end err med/p90':>17}"
    )
    lines = [header, "-" * len(header)]

    def num(x: float) -> str:
        return "n/a" if math.isnan(x) else f"{x:.3f}"

    def pair(a: float, b: float) -> str:
        return "n/a" if math.isnan(a) else f"{a:.2f}/{b:.2f} s"

    for name, s in scores.items():
        lines.append(
            f"{name:<{width}}{num(s.iou_recall):>11}{num(s.iou_precision):>10}"
            f"{num(s.iou_f1):>8}{num(s.recall):>11}{num(s.precision):>12}"
            f"{pair(s.median_start_error_s, s.p90_start_error_s):>19}"
            f"{pair(s.median_end_error_s, s.p90_end_error_s):>17}"
        )
    return "\n".join(lines)
