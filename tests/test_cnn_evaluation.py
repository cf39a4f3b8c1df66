"""Scoring detections: both rules, Wilson intervals, timing errors, breakdowns."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st

import segdmp.cnn as cnn
from segdmp.data import Demonstration

# -- the two rules by hand -----------------------------------------------------------------------


def test_paper_rule_is_strictly_more_than_half():
    true = [np.array([[100, 200]])]
    half = cnn.score_detections([np.array([[150, 260]])], true)  # covers exactly 50 %
    assert (half.tp, half.fp, half.fn) == (0, 1, 1)
    more = cnn.score_detections([np.array([[149, 260]])], true)
    assert (more.tp, more.fp, more.fn) == (1, 0, 0)
    assert (more.iou_tp, more.iou_fp, more.iou_fn) == (0, 1, 1)  # IoU = 51 / 111 < 0.5
    assert more.start_error_s == pytest.approx(49 / 125)
    assert more.end_error_s == pytest.approx(60 / 125)


def test_iou_rule_includes_one_half():
    true = [np.array([[0, 100]])]
    exactly = cnn.score_detections([np.array([[0, 50]])], true)  # IoU = 50 / 100
    assert exactly.iou_tp == 1 and exactly.tp == 0  # paper: 50 % is not more than half
    below = cnn.score_detections([np.array([[0, 49]])], true)
    assert below.iou_tp == 0


def test_whole_demonstration_detector_is_lenient_only_under_the_papers_rule():
    # Four demonstrations of 2500 samples with one 500-sample insertion each, two negatives.
    truth = [np.array([[1000, 1500]])] * 4 + [np.zeros((0, 2), dtype=int)] * 2
    everything = [np.array([[0, 2500]])] * 6
    scores = cnn.score_detections(everything, truth)
    assert scores.recall == 1.0 and scores.precision == pytest.approx(4 / 6)
    assert scores.iou_recall == 0.0 and scores.iou_precision == 0.0  # IoU = 0.2
    assert scores.iou_f1 == 0.0 and scores.f1 == pytest.approx(0.8)


def test_matching_is_one_to_one():
    scores = cnn.score_detections(
        [np.array([[100, 200], [120, 190]]), np.zeros((0, 2)), np.array([[0, 10]])],
        [np.array([[100, 200]]), np.array([[5, 50]]), np.zeros((0, 2))],
    )
    assert (scores.tp, scores.fp, scores.fn) == (1, 2, 1)
    assert scores.recall == pytest.approx(0.5) and scores.precision == pytest.approx(1 / 3)
    assert scores.n_predicted == 3 and scores.n_true == 2
    table = scores.table("CNN")
    assert "IoU >= 0.5 (headline)" in table and "recall" in table


def test_timing_errors_median_and_p90():
    truth = [np.array([[1000, 2000]])] * 10
    shifts = np.arange(10) * 10  # starts late by 0, 10, ..., 90 samples; ends exact
    predicted = [np.array([[1000 + s, 2000]]) for s in shifts]
    scores = cnn.score_detections(predicted, truth)
    assert scores.median_start_error_s == pytest.approx(np.median(shifts) / 125)
    assert scores.p90_start_error_s == pytest.approx(np.percentile(shifts, 90) / 125)
    assert scores.start_error_s == pytest.approx(shifts.mean() / 125)
    assert scores.median_end_error_s == 0.0 and scores.p90_end_error_s == 0.0


def test_no_insertions_and_no_detections_give_nan_not_errors():
    scores = cnn.score_detections([np.zeros((0, 2))], [np.zeros((0, 2))])
    assert math.isnan(scores.recall) and math.isnan(scores.iou_precision)
    assert math.isnan(scores.median_start_error_s)
    assert json.loads(json.dumps(scores.to_dict()))["recall"] is None


# -- invariants ----------------------------------------------------------------------------------

_segments = st.lists(
    st.tuples(st.integers(0, 5000), st.integers(1, 800)).map(lambda t: (t[0], t[0] + t[1])),
    max_size=4,
)


@settings(deadline=None, max_examples=60)
@given(st.lists(_segments, min_size=1, max_size=6))
def test_a_perfect_detector_scores_one(truth_lists):
    truth = [np.array(t, dtype=np.int64).reshape(-1, 2) for t in truth_lists]
    truth = [t[np.argsort(t[:, 0])] for t in truth]
    scores = cnn.score_detections(truth, truth)
    if scores.n_true:
        assert scores.recall == scores.iou_recall == 1.0
        assert scores.precision == scores.iou_precision == 1.0
        assert scores.median_start_error_s == scores.p90_end_error_s == 0.0


@settings(deadline=None, max_examples=60)
@given(st.lists(_segments, min_size=1, max_size=6), st.lists(_segments, min_size=6, max_size=6))
def test_counts_add_up_and_iou_is_stricter(truth_lists, predicted_lists):
    truth = [np.array(t, dtype=np.int64).reshape(-1, 2) for t in truth_lists]
    predicted = [np.array(p, dtype=np.int64).reshape(-1, 2) for p in predicted_lists[: len(truth)]]
    s = cnn.score_detections(predicted, truth)
    n_true, n_pred = sum(map(len, truth)), sum(map(len, predicted))
    assert s.tp + s.fn == s.iou_tp + s.iou_fn == n_true
    assert s.tp + s.fp == s.iou_tp + s.iou_fp == n_pred
    # IoU >= 0.5 implies the detection covers >= 50 % of the insertion; only "= 50 %" differs
    boundary = any(
        np.any(np.isclose(cnn.coverage_ratio(p, t), 0.5))
        for p, t in zip(predicted, truth, strict=True)
    )
    if not boundary:
        assert s.iou_tp <= s.tp


@settings(deadline=None, max_examples=40)
@given(st.lists(_segments, min_size=1, max_size=6))
def test_marking_the_whole_demonstration_finds_everything_under_the_papers_rule(truth_lists):
    truth = [np.array(t, dtype=np.int64).reshape(-1, 2) for t in truth_lists]
    everything = [np.array([[0, 6000]]) for _ in truth]
    s = cnn.score_detections(everything, truth)
    # one detection can find only one insertion (one-to-one matching)
    assert s.tp == sum(1 for t in truth if len(t))


@pytest.mark.parametrize("k, n", [(55, 58), (55, 62), (0, 10), (10, 10), (3, 7)])
def test_wilson_interval_matches_scipy(k, n):
    ref = scipy.stats.binomtest(k, n).proportion_ci(0.95, method="wilson")
    assert cnn.wilson_interval(k, n) == pytest.approx((ref.low, ref.high), abs=1e-9)


def test_paper_table_i_intervals():
    # Table I of the paper: 55 of 58 found, 55 of 62 detections correct
    assert cnn.wilson_interval(55, 58) == pytest.approx((0.859, 0.982), abs=1e-3)
    assert np.isnan(cnn.wilson_interval(0, 0)[0])
    with pytest.raises(ValueError):
        cnn.wilson_interval(5, 3)


def test_scores_carry_intervals_for_both_rules():
    truth = [np.array([[0, 100]])] * 10
    predicted = [np.array([[0, 100]])] * 7 + [np.array([[0, 40]])] * 3
    s = cnn.score_detections(predicted, truth)
    assert s.iou_tp == 7 and s.tp == 7
    assert s.iou_recall_ci == pytest.approx(cnn.wilson_interval(7, 10))
    assert s.precision_ci == pytest.approx(cnn.wilson_interval(7, 10))


def test_scoring_rejects_bad_input():
    with pytest.raises(ValueError, match="2 demonstrations but truth has 1"):
        cnn.score_detections([np.zeros((0, 2))] * 2, [np.zeros((0, 2))])
    with pytest.raises(ValueError, match="end > start"):
        cnn.score_detections([np.array([[5, 5]])], [np.zeros((0, 2))])
    with pytest.raises(ValueError, match="integer sample indices"):
        cnn.score_detections([np.array([[0.5, 5]])], [np.zeros((0, 2))])
    with pytest.raises(ValueError, match="tasks has 1 entries"):
        cnn.score_detections([np.zeros((0, 2))] * 2, [np.zeros((0, 2))] * 2, tasks=["a"])


# -- breakdowns ----------------------------------------------------------------------------------


def _demo(task: str, intervals, kind: str | None = None, in_spec: bool = False) -> Demonstration:
    n = 3000
    meta = {"task": task}
    if kind is not None:
        if in_spec:
            meta["dataset_spec"] = {"negative_kind": kind}
        else:
            meta["negative_kind"] = kind
    return Demonstration(
        t_s=np.arange(n) / 125.0,
        position_m=np.zeros((n, 3)),
        quaternion_wxyz=np.tile([1.0, 0, 0, 0], (n, 1)),
        insertion_intervals=np.asarray(intervals, dtype=np.int64).reshape(-1, 2),
        metadata=meta,
    )


class _Fixed:
    """A detector that returns given segments, in order."""

    def __init__(self, name, answers):
        self.name, self.answers = name, list(answers)

    def detect(self, demo):
        return np.asarray(self.answers.pop(0), dtype=np.int64).reshape(-1, 2)


def test_groups_come_from_the_metadata():
    assert cnn.demonstration_groups(_demo("usb", [[10, 20]])) == ("usb", None)
    assert cnn.demonstration_groups(_demo("put-down", [])) == ("put-down", "put-down")
    assert cnn.demonstration_groups(_demo("usb", [], "press")) == ("usb", "press")
    assert cnn.demonstration_groups(_demo("usb", [], "slide", in_spec=True)) == ("usb", "slide")


def test_evaluate_detectors_breaks_down_by_task_and_negative_kind():
    demos = [
        _demo("usb", [[1000, 1500]]),
        _demo("usb", [[1000, 1500]]),
        _demo("pipe", [[500, 900]]),
        _demo("put-down", []),
        _demo("put-down", [], "press"),
        _demo("put-down", [], "press"),
    ]
    answers = [[[1000, 1500]], [[0, 3000]], [], [[10, 50]], [], [[1, 2], [5, 9]]]
    assert isinstance(_Fixed("x", []), cnn.Detector)
    scores = cnn.evaluate_detectors([_Fixed("mine", answers)], demos)["mine"]
    assert scores.n_demonstrations == 6 and scores.n_true == 3
    usb = scores.by_task["usb"]
    assert (usb.tp, usb.iou_tp, usb.fn, usb.fp) == (2, 1, 0, 0)
    assert scores.by_task["pipe"].fn == 1
    kinds = scores.by_negative_kind
    assert set(kinds) == {"put-down", "press"}
    assert (kinds["press"].n_demonstrations, kinds["press"].demonstrations_with_fp) == (2, 1)
    assert kinds["press"].fp == 2 and kinds["press"].fp_rate == 0.5
    assert kinds["put-down"].fp == 1
    assert scores.by_task["put-down"].fp == 3
    report = json.loads(json.dumps(scores.to_dict()))
    assert report["by_negative_kind"]["press"]["fp"] == 2
    assert report["by_task"]["usb"]["iou_tp"] == 1
    assert "press 1 of 2" in scores.table()


def test_comparison_table_has_a_row_per_detector():
    demos = [_demo("usb", [[1000, 1500]])]
    scores = cnn.evaluate_detectors([_Fixed("a", [[[1000, 1500]]]), _Fixed("b", [[]])], demos)
    table = cnn.comparison_table(scores)
    assert table.splitlines()[2].startswith("a") and table.splitlines()[3].startswith("b")
    with pytest.raises(ValueError, match="names must differ"):
        cnn.evaluate_detectors([_Fixed("a", []), _Fixed("a", [])], demos)


def test_matching_finds_the_most_pairs():
    # P0 covers both insertions, P1 is exactly the first: the best matching pairs P1-T0, P0-T1
    predicted, truth = np.array([[0, 100], [0, 40]]), np.array([[0, 40], [40, 100]])
    assert sorted(cnn.match_segments(cnn.coverage_ratio(predicted, truth), lambda r: r > 0.5)) == [
        (0, 1),
        (1, 0),
    ]
    s = cnn.score_detections([predicted], [truth])
    assert s.tp == s.iou_tp == 2
