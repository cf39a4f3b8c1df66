"""The eq. 15 checker of notebook 04: passes the reference, names the usual mistakes."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp.checks import cnn_insertion_detection as nb04
from segdmp.cnn import window_labels


def test_reference_passes():
    result = nb04.check_window_label(nb04.reference_window_label)
    assert result.passed, str(result)
    assert str(result).startswith("PASSED")


def test_cases_hold_the_exact_boundaries_and_windows_without_insertion():
    cases = nb04.window_label_cases()
    ratios = {
        round(max(0, min(n + w, e) - max(n, s)) / (e - s), 12)
        for n, w, s, e in cases
        if s is not None
    }
    assert {0.3, 0.7, 0.0, 1.0} <= ratios
    assert any(s is None for _, _, s, _ in cases)
    labels = [nb04.reference_window_label(*case) for case in cases]
    assert {1, 0, None} <= set(labels)


def test_dividing_by_the_window_length_is_named():
    def by_window(n, w, s, e):
        if s is None:
            return 0
        r = max(0, min(n + w, e) - max(n, s)) / w
        return 1 if r >= 0.7 else 0 if r <= 0.3 else None

    result = nb04.check_window_label(by_window)
    assert result.status == "failed"
    assert "window length" in result.message
    assert "insertion_end - insertion_start" in result.hint


def test_strict_inequalities_fail_at_the_boundaries():
    def strict(n, w, s, e):
        if s is None:
            return 0
        r = max(0, min(n + w, e) - max(n, s)) / (e - s)
        return 1 if r > 0.7 else 0 if r < 0.3 else None

    result = nb04.check_window_label(strict)
    assert result.status == "failed"
    assert "boundaries" in result.message and ">=" in result.hint


def test_unused_windows_must_be_none():
    def as_zero(n, w, s, e):
        label = nb04.reference_window_label(n, w, s, e)
        return 0 if label is None else label

    def as_minus_one(n, w, s, e):
        label = nb04.reference_window_label(n, w, s, e)
        return -1 if label is None else label

    assert "0 (negative)" in nb04.check_window_label(as_zero).message
    assert "-1" in nb04.check_window_label(as_minus_one).message


def test_off_by_one_window_end_and_swapped_classes_are_named():
    def inclusive(n, w, s, e):
        return nb04.reference_window_label(n, w - 1, s, e)

    def swapped(n, w, s, e):
        return {1: 0, 0: 1, None: None}[nb04.reference_window_label(n, w, s, e)]

    assert "off by one" in nb04.check_window_label(inclusive).message
    # without insertion the swapped answer says 1: the generic report names a window
    result = nb04.check_window_label(swapped)
    assert result.status == "failed" and "expected" in result.message


def test_no_insertion_crash_gets_a_specific_hint():
    def ignores_none(n, w, s, e):
        r = max(0, min(n + w, e) - max(n, s)) / (e - s)
        return 1 if r >= 0.7 else 0 if r <= 0.3 else None

    result = nb04.check_window_label(ignores_none)
    assert result.status == "failed"
    assert "without insertion" in result.message and "return 0" in result.hint


def test_other_wrong_answers_report_a_window_and_strings_are_refused():
    result = nb04.check_window_label(lambda n, w, s, e: 0)
    assert result.status == "failed"
    assert "expected 1 (positive), got 0 (negative)" in result.message
    as_text = nb04.check_window_label(
        lambda n, w, s, e: str(nb04.reference_window_label(n, w, s, e))
    )
    assert as_text.status == "failed"


def test_stub_is_not_done_and_crash_is_a_failure():
    def stub(n, w, s, e):
        raise NotImplementedError()

    assert nb04.check_window_label(stub).status == "not_done"
    crash = nb04.check_window_label(lambda n, w, s, e: 1 / 0)
    assert crash.status == "failed" and "ZeroDivisionError" in crash.message


@settings(deadline=None, max_examples=200)
@given(
    window_start=st.integers(0, 5000),
    window_length=st.integers(1, 1500),
    insertion_start=st.integers(0, 6000),
    insertion_length=st.integers(1, 3000),
)
def test_reference_equals_the_library(
    window_start, window_length, insertion_start, insertion_length
):
    interval = np.array([[insertion_start, insertion_start + insertion_length]])
    label = int(window_labels([window_start], interval, window_length)[0][0])
    want = None if label == -1 else label
    got = nb04.reference_window_label(
        window_start, window_length, insertion_start, insertion_start + insertion_length
    )
    assert got == want


def test_hysteresis_reference_and_a_loop_pass():
    assert nb04.check_hysteresis_switch(nb04.reference_hysteresis_switch).passed

    def loop(signal, on, off):
        state, out = False, []
        for value in signal:
            state = value > on or (state and not value < off)
            out.append(state)
        return np.array(out)

    assert nb04.check_hysteresis_switch(loop).passed


def test_hysteresis_wrong_answers_fail_with_hints():
    plain = nb04.check_hysteresis_switch(lambda s, on, off: s > on)
    assert "plain threshold" in plain.hint
    low = nb04.check_hysteresis_switch(lambda s, on, off: s > off)
    assert "above `off`" in low.message


def _student_iou(predicted, true):
    overlap = max(0, min(predicted[1], true[1]) - max(predicted[0], true[0]))
    return overlap / ((predicted[1] - predicted[0]) + (true[1] - true[0]) - overlap)


def test_iou_reference_and_a_student_answer_pass():
    assert nb04.check_segment_iou(nb04.reference_segment_iou).passed
    result = nb04.check_segment_iou(_student_iou)
    assert result.passed and str(result).startswith("PASSED"), str(result)


def test_iou_mistakes_are_named():
    named = {
        "paper_rule": "paper's rule",
        "over_predicted": "predicted segment's length",
        "over_sum": "counted twice",
        "unclipped": "negative IoU",
        "inclusive_end": "off by one",
    }
    for kind, words in named.items():
        result = nb04.check_segment_iou(nb04._iou_variant(kind))
        assert result.status == "failed" and words in result.message, (kind, str(result))
    other = nb04.check_segment_iou(lambda p, t: 0.5)
    assert other.status == "failed" and "expected" in other.message and other.hint


def test_iou_cases_tell_every_mistake_from_the_answer():
    # each wrong version differs from the reference on at least one case
    for kind in nb04._IOU_MISTAKES:
        variant = nb04._iou_variant(kind)
        assert any(
            abs(variant(p, t) - nb04.reference_segment_iou(p, t)) > 1e-6 for p, t in nb04._IOU_CASES
        ), kind


@settings(deadline=None, max_examples=60)
@given(
    a=st.integers(0, 500),
    la=st.integers(1, 500),
    c=st.integers(0, 500),
    lc=st.integers(1, 500),
)
def test_iou_reference_is_symmetric_and_at_most_the_paper_ratio(a, la, c, lc):
    predicted, true = (a, a + la), (c, c + lc)
    iou = nb04.reference_segment_iou(predicted, true)
    assert 0.0 <= iou <= 1.0
    assert iou == nb04.reference_segment_iou(true, predicted)
    paper = max(0, min(a + la, c + lc) - max(a, c)) / lc
    assert iou <= paper + 1e-12  # the union is at least the true segment
