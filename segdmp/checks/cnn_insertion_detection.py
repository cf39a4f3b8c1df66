"""Checkers for notebook 04, CNN insertion detection."""

from __future__ import annotations

import numpy as np

from segdmp.checks._core import Mismatch, checker
from segdmp.cnn import (
    NEGATIVE_COVERAGE,
    POSITIVE_COVERAGE,
    insertion_coverage,
    intersection_over_union,
    window_labels,
)

__all__ = [
    "check_window_label",
    "reference_window_label",
    "window_label_cases",
    "check_hysteresis_switch",
    "reference_hysteresis_switch",
    "check_segment_iou",
    "reference_segment_iou",
]


def reference_window_label(window_start, window_length, insertion_start, insertion_end):
    """Eq. 15 for one window ``[n, n + W)`` and one insertion ``[s, e)`` (or none).

    ``r = |[n, n + W) ∩ [s, e)| / (e - s)``; 1 when ``r >= 0.7``, 0 when ``r <= 0.3``, ``None``
    (unused for training) in between; 0 when there is no insertion (``s`` is ``None``).
    """
    if insertion_start is None:
        return 0
    overlap = max(
        0, min(window_start + window_length, insertion_end) - max(window_start, insertion_start)
    )
    r = overlap / (insertion_end - insertion_start)
    if r >= POSITIVE_COVERAGE:
        return 1
    if r <= NEGATIVE_COVERAGE:
        return 0
    return None


def window_label_cases() -> list[tuple[int, int, int | None, int | None]]:
    """``(window_start, window_length, insertion_start, insertion_end)`` cases of the checker.

    Insertions inside, across either edge, around and outside the window; the exact
    boundaries r = 0.3 and r = 0.7 from both sides; windows that just touch an insertion; and
    windows of demonstrations without insertion (``None, None``).
    """
    cases: list[tuple[int, int, int | None, int | None]] = [
        (0, 1000, 200, 500),  # inside: r = 1
        (500, 1000, 0, 1000),  # right half of the insertion: r = 0.5
        (0, 1000, 900, 1100),  # across the right edge: r = 0.5
        (1000, 1000, 900, 1100),  # across the left edge: r = 0.5
        (0, 1000, 1000, 1300),  # touches the window's end: r = 0
        (1300, 1000, 1000, 1300),  # touches the window's start: r = 0
        (5000, 1000, 100, 400),  # far before the window
        (0, 1000, 4000, 4600),  # far after the window
        (0, 1000, 800, 1100),  # 200 of 300 samples: r = 0.667
        (0, 1000, 700, 1000),  # at the very end, inside: r = 1
        # the exact eq. 15 boundaries, from the right and from the left of the window
        (0, 1000, 930, 1030),  # 70 of 100: r = 0.7 exactly -> positive
        (0, 1000, 970, 1070),  # 30 of 100: r = 0.3 exactly -> negative
        (100, 1000, 70, 170),  # 70 of 100 at the window's start -> positive
        (100, 1000, 30, 130),  # 30 of 100 at the window's start -> negative
        (0, 1000, 931, 1031),  # 69 of 100 -> unused
        (0, 1000, 929, 1029),  # 71 of 100 -> positive
        (0, 1000, 969, 1069),  # 31 of 100 -> unused
        (0, 1000, 971, 1071),  # 29 of 100 -> negative
        # insertions longer than the window: the window holds only part of them
        (100, 1000, 0, 1200),  # 1000 of 1200: r = 0.833 -> positive
        (100, 1000, 0, 2000),  # 1000 of 2000: r = 0.5 -> unused
        (0, 1000, 0, 4000),  # 1000 of 4000: r = 0.25 -> negative
        # another window length
        (10, 50, 40, 60),  # 20 of 20 -> positive
        (10, 50, 50, 70),  # 10 of 20: r = 0.5 -> unused
        (10, 50, 0, 40),  # 30 of 40: r = 0.75 -> positive
        # demonstrations without an insertion
        (0, 1000, None, None),
        (370, 1000, None, None),
    ]
    rng = np.random.default_rng(15)
    for _ in range(40):
        length = int(rng.integers(20, 2500))
        start = int(rng.integers(0, 4000))
        window_start = int(rng.integers(max(0, start - 1200), start + length + 200)) // 10 * 10
        cases.append((window_start, 1000, start, start + length))
    return cases


def _expected(window_start, window_length, insertion_start, insertion_end):
    """The library's eq. 15 label (``segdmp.cnn.window_labels``) as 1 / 0 / None, and r."""
    if insertion_start is None:
        intervals = np.zeros((0, 2), dtype=np.int64)
        coverage = 0.0
    else:
        intervals = np.array([[insertion_start, insertion_end]], dtype=np.int64)
        coverage = float(insertion_coverage([window_start], intervals, window_length)[0, 0])
    label = int(window_labels([window_start], intervals, window_length)[0][0])
    return (None if label == -1 else label), coverage


def _same(got, want) -> bool:
    if want is None:
        return got is None
    if not isinstance(got, int | float | np.integer | np.floating) or np.isnan(got):
        return False
    try:
        return int(got) == want and float(got) == float(want)
    except (TypeError, ValueError):
        return False


def _variant(kind: str):
    """Wrong versions of eq. 15 that students write, to name the mistake."""

    def label(window_start, window_length, insertion_start, insertion_end):
        if insertion_start is None:
            return 0
        end = window_start + window_length + (-1 if kind == "inclusive_end" else 0)
        overlap = max(0, min(end, insertion_end) - max(window_start, insertion_start))
        length = window_length if kind == "window_length" else insertion_end - insertion_start
        r = overlap / length
        unused = {"unused_as_zero": 0, "unused_as_minus_one": -1}.get(kind)
        if kind == "strict":
            return 1 if r > POSITIVE_COVERAGE else 0 if r < NEGATIVE_COVERAGE else None
        if kind == "swapped":
            return 0 if r >= POSITIVE_COVERAGE else 1 if r <= NEGATIVE_COVERAGE else None
        return 1 if r >= POSITIVE_COVERAGE else 0 if r <= NEGATIVE_COVERAGE else unused

    return label


_MISTAKES = {
    "window_length": (
        "you divide the overlap by the window length",
        "eq. 15's r is the share of the INSERTION inside the window: overlap / (insertion_end - "
        "insertion_start). A 100-sample insertion fully inside a 1000-sample window has r = 1, "
        "not 0.1",
    ),
    "strict": (
        "the exact boundaries are wrong (r = 0.7 must be positive and r = 0.3 negative)",
        "eq. 15 uses r >= 0.7 for positives and r <= 0.3 for negatives: use >= and <=, not > and <",
    ),
    "unused_as_zero": (
        "windows with 0.3 < r < 0.7 come back as 0 (negative)",
        "those windows are unused (neither class): return None for them",
    ),
    "unused_as_minus_one": (
        "windows with 0.3 < r < 0.7 come back as -1",
        "the library stores them as -1, but this function must return None for them",
    ),
    "inclusive_end": (
        "the window's end is off by one",
        "the window covers samples window_start ... window_start + window_length - 1, i.e. the "
        "half-open [window_start, window_start + window_length); overlap = min(window_start + "
        "window_length, insertion_end) - max(window_start, insertion_start)",
    ),
    "swapped": (
        "positives and negatives are swapped",
        "a window that holds (almost) all of the insertion (r >= 0.7) is positive: return 1",
    ),
}


def _describe(label) -> str:
    return {1: "1 (positive)", 0: "0 (negative)", None: "None (unused)"}.get(label, repr(label))


@checker("window labels (eq. 15)")
def check_window_label(window_label) -> str:
    """Check ``window_label(window_start, window_length, insertion_start, insertion_end)``.

    It must return 1 when the window ``[window_start, window_start + window_length)`` covers at
    least 70 % of the insertion ``[insertion_start, insertion_end)``, 0 when it covers at most
    30 % (or when there is no insertion: both ``None``) and ``None`` in between, as
    :func:`segdmp.cnn.window_labels` does.
    """
    cases = window_label_cases()
    results = []
    for case in cases:
        if case[2] is None:
            try:
                got = window_label(*case)
            except TypeError as err:
                raise Mismatch(
                    f"window {case[0]}..{case[0] + case[1]} of a demonstration without insertion "
                    f"(insertion_start = insertion_end = None): your code raised TypeError: {err}",
                    "when insertion_start is None there is no insertion to cover: return 0 "
                    "before computing the overlap",
                ) from None
        else:
            got = window_label(*case)
        results.append(got)
    wrong = [
        k
        for k, (case, got) in enumerate(zip(cases, results, strict=True))
        if not _same(got, _expected(*case)[0])
    ]
    if not wrong:
        return f"eq. 15 matches segdmp.cnn.window_labels on {len(cases)} windows"
    for kind, (message, hint) in _MISTAKES.items():
        variant = _variant(kind)
        if all(_same(got, variant(*case)) for case, got in zip(cases, results, strict=True)):
            raise Mismatch(message, hint)
    k = wrong[0]
    window_start, window_length, insertion_start, insertion_end = cases[k]
    want, r = _expected(*cases[k])
    if insertion_start is None:
        where = "and no insertion"
    else:
        where = f"and insertion [{insertion_start}, {insertion_end}) (r = {r:.3f})"
    raise Mismatch(
        f"{len(wrong)} of {len(cases)} windows wrong; e.g. window [{window_start}, "
        f"{window_start + window_length}) {where}: expected {_describe(want)}, got "
        f"{_describe(results[k])}",
        "r = overlap / (insertion_end - insertion_start) with overlap = max(0, min(window_start "
        "+ window_length, insertion_end) - max(window_start, insertion_start)); then 1 if r >= "
        "0.7, 0 if r <= 0.3, else None",
    )


def reference_hysteresis_switch(signal, on, off) -> np.ndarray:
    """The state of a hysteresis switch at every sample (the library's baseline rule).

    Off at the start; on at the first sample ``> on``; off again at the first later sample
    ``< off``; in between it keeps its state. :func:`segdmp.cnn.hysteresis_segments` returns
    the same switch as ``[start, end)`` runs.
    """
    from segdmp.cnn import hysteresis_segments

    signal = np.asarray(signal, dtype=float)
    state = np.zeros(signal.shape, dtype=bool)
    for start, end in hysteresis_segments(signal, on, off):
        state[start:end] = True
    return state


def _hysteresis_cases():
    # (signal in N, on, off): rises above `on`, dips between the thresholds, then falls below `off`
    plateau = np.array([0, 1, 3, 6, 4, 3.5, 6, 2, 0.5, 3, 4, 0.2, 7, 7], dtype=float)
    rng = np.random.default_rng(4)
    noisy = np.clip(
        np.repeat([0.0, 8.0, 3.0, 8.0, 0.0, 3.5, 0.0], 20) + rng.normal(0, 1, 140), 0, None
    )
    return [(plateau, 5.0, 1.0), (noisy, 5.0, 2.0), (plateau[::-1].copy(), 3.8, 3.0)]


@checker("a force switch with hysteresis")
def check_hysteresis_switch(hysteresis_switch) -> str:
    """Check ``hysteresis_switch(signal, on, off)``: a boolean array, True while switched on."""
    for n, (signal, on, off) in enumerate(_hysteresis_cases()):
        got = hysteresis_switch(signal.copy(), on, off)
        if got is None:
            raise Mismatch("your function returned None", "return one True/False per sample")
        got = np.asarray(got)
        want = reference_hysteresis_switch(signal, on, off)
        if got.shape != want.shape:
            raise Mismatch(
                f"case {n}: returned shape {got.shape}, expected {want.shape}",
                "one True/False per sample of the signal",
            )
        got = got.astype(bool)
        if np.array_equal(got, want):
            continue
        if np.array_equal(got, signal > on):
            raise Mismatch(
                f"case {n}: the switch goes off as soon as the force drops below `on`",
                "that is a plain threshold: once on, stay on until the force falls below `off`",
            )
        if np.array_equal(got, signal > off):
            raise Mismatch(
                f"case {n}: the switch goes on above `off`",
                "switch on only above `on`; `off` is only for switching off",
            )
        if np.array_equal(got, ~want):
            raise Mismatch(
                f"case {n}: True and False are swapped",
                "True while the switch is on (the force has been above `on` since it was last "
                "below `off`)",
            )
        k = int(np.flatnonzero(got != want)[0])
        raise Mismatch(
            f"case {n}: at sample {k} (signal {signal[k]:.2f}) the switch is "
            f"{'on' if got[k] else 'off'}, expected {'on' if want[k] else 'off'}",
            "keep a state: off -> on when signal > on; on -> off when signal < off; "
            "otherwise unchanged",
        )
    return f"the switch matches the library's baseline rule on {len(_hysteresis_cases())} signals"


def reference_segment_iou(predicted, true) -> float:
    """``|predicted ∩ true| / |predicted ∪ true|`` of two ``[start, end)`` sample ranges.

    The library's :func:`segdmp.cnn.intersection_over_union` for one pair.
    """
    return float(intersection_over_union(np.array([predicted]), np.array([true]))[0, 0])


# (predicted, true): nested both ways, shifted, touching, disjoint, identical, one sample long
_IOU_CASES = (
    ((100, 300), (150, 250)),
    ((150, 250), (100, 300)),
    ((100, 200), (150, 350)),
    ((0, 100), (100, 200)),
    ((0, 50), (400, 500)),
    ((20, 80), (20, 80)),
    ((0, 1000), (600, 1100)),
    ((7, 8), (0, 10)),
)


def _iou_variant(kind: str):
    """Wrong versions students write, to name the mistake."""

    def iou(predicted, true):
        (a, b), (c, d) = predicted, true
        inclusive = 1 if kind == "inclusive_end" else 0
        overlap = min(b, d) - max(a, c) + inclusive
        if kind != "unclipped":
            overlap = max(0, overlap)
        if kind == "paper_rule":
            return overlap / (d - c + inclusive)
        if kind == "over_predicted":
            return overlap / (b - a + inclusive)
        if kind == "over_sum":
            return overlap / ((b - a) + (d - c))
        return overlap / ((b - a + inclusive) + (d - c + inclusive) - overlap)

    return iou


_IOU_MISTAKES = {
    "paper_rule": (
        "you divide the overlap by the true insertion's length: that is the paper's rule",
        "IoU divides by the UNION, |predicted| + |true| - overlap: a prediction much longer than "
        "the insertion covers all of it (the paper's ratio 1) but has a small IoU",
    ),
    "over_predicted": (
        "you divide the overlap by the predicted segment's length",
        "IoU divides by the union, |predicted| + |true| - overlap, so that too long and too "
        "short both cost",
    ),
    "over_sum": (
        "you divide by |predicted| + |true|: the overlap is counted twice there",
        "the union is |predicted| + |true| - overlap",
    ),
    "unclipped": (
        "two segments that do not meet give a negative IoU",
        "the overlap is max(0, min(end_p, end_t) - max(start_p, start_t))",
    ),
    "inclusive_end": (
        "the ends are off by one",
        "[start, end) is half-open: it holds end - start samples, and [0, 100) and [100, 200) "
        "do not overlap",
    ),
}


@checker("the IoU of two segments")
def check_segment_iou(segment_iou) -> str:
    """Check ``segment_iou(predicted, true)`` for ``(start, end)`` half-open sample ranges."""
    results = []
    for predicted, true in _IOU_CASES:
        got = segment_iou(predicted, true)
        if got is None:
            raise Mismatch("your function returned None", "return the IoU, a number in [0, 1]")
        results.append(float(got))
    want = [reference_segment_iou(p, t) for p, t in _IOU_CASES]
    if np.allclose(results, want, rtol=0, atol=1e-9):
        return f"matches segdmp.cnn.intersection_over_union on {len(_IOU_CASES)} pairs"
    for kind, (message, hint) in _IOU_MISTAKES.items():
        variant = _iou_variant(kind)
        if np.allclose(results, [variant(p, t) for p, t in _IOU_CASES], rtol=0, atol=1e-9):
            raise Mismatch(message, hint)
    k = int(np.flatnonzero(~np.isclose(results, want, rtol=0, atol=1e-9))[0])
    predicted, true = _IOU_CASES[k]
    raise Mismatch(
        f"predicted {list(predicted)}, true {list(true)}: expected {want[k]:.4f}, got "
        f"{results[k]:.4f}",
        "overlap = max(0, min(end_p, end_t) - max(start_p, start_t)); IoU = overlap / "
        "((end_p - start_p) + (end_t - start_t) - overlap)",
    )
