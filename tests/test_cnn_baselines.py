"""The baselines: release window, tuned force threshold, gradient boosting on window statistics."""

from __future__ import annotations

import numpy as np
import pytest

import segdmp.cnn as cnn
import segdmp.datasets as ds
from segdmp.data import DemonstrationError
from segdmp.datasets import synthetic_teach


@pytest.fixture(scope="module")
def demos():
    tasks = ("usb", "pipe", "put-down", "square-peg", "pick-place")
    return [synthetic_teach(t, seed=s) for s in range(3) for t in tasks]


def test_hysteresis_by_hand():
    signal = np.array([0, 5, 11, 7, 4, 6, 2, 0, 12, 12, 1], dtype=float)
    assert cnn.hysteresis_segments(signal, on=10, off=3).tolist() == [[2, 6], [8, 10]]
    assert cnn.hysteresis_segments(np.zeros(5), 1, 0.5).shape == (0, 2)
    with pytest.raises(ValueError, match="off < on"):
        cnn.hysteresis_segments(signal, on=3, off=3)


def test_release_window_by_hand(demos):
    demo = demos[0]
    releases = cnn.gripper_releases(demo)
    closed = np.asarray(demo.gripper_command)
    assert len(releases) and np.all(closed[releases] == 0) and np.all(closed[releases - 1] == 1)
    segments = cnn.ReleaseWindowDetector(window_s=2.0).detect(demo)
    assert segments[:, 1].tolist() == releases.tolist()
    assert np.all(segments[:, 1] - segments[:, 0] == np.minimum(250, releases))
    with pytest.raises(DemonstrationError, match="gripper_command"):
        cnn.ReleaseWindowDetector().detect(demo.replace(gripper_command=None))
    with pytest.raises(ValueError, match="window_s"):
        cnn.ReleaseWindowDetector(window_s=0)


def test_release_window_fit_picks_the_best_length(demos):
    grid = (0.5, 2.0, 4.0, 8.0)
    fitted = cnn.fit_release_window(demos, windows_s=grid)
    truth = [d.insertion_intervals for d in demos]
    f1 = {
        w: cnn.score_detections([cnn.ReleaseWindowDetector(w).detect(d) for d in demos], truth)
        for w in grid
    }
    best = max(grid, key=lambda w: (np.nan_to_num(f1[w].iou_f1), np.nan_to_num(f1[w].f1), -w))
    assert fitted.window_s == best


def test_force_threshold_subtracts_the_motion(demos):
    demo = demos[0]
    plain = cnn.ForceThresholdDetector(smoothing_s=0.0).contact_signal(demo)
    assert np.allclose(plain, np.linalg.norm(demo.force_N, axis=1))
    damped = cnn.ForceThresholdDetector(damping_Nspm=50.0, smoothing_s=0.0).contact_signal(demo)
    expected = plain - 50.0 * np.linalg.norm(demo.linear_velocity_mps, axis=1)
    assert np.allclose(damped, expected)
    joined = cnn.ForceThresholdDetector(on_N=10, off_N=3, merge_gap_s=0.02, min_duration_s=0)
    signal = np.array([0, 12, 12, 0, 12, 12, 0, 0, 0, 0, 0, 12, 0], dtype=float)
    assert joined._runs(signal, rate_hz=100.0).tolist() == [[1, 6], [11, 12]]
    with pytest.raises(DemonstrationError, match="linear_velocity_mps"):
        cnn.ForceThresholdDetector(damping_Nspm=50.0).detect(demo.replace(linear_velocity_mps=None))
    with pytest.raises(ValueError, match="merge_gap_s"):
        cnn.ForceThresholdDetector(merge_gap_s=-1)


def test_force_threshold_fit_beats_a_blind_detector_and_is_deterministic(demos):
    small = dict(damping_grid_Nspm=(0.0, 80.0), on_grid_N=(3.0, 6.0, 12.0), min_durations_s=(0.5,))
    fitted = cnn.fit_force_threshold(demos, **small)
    assert fitted == cnn.fit_force_threshold(demos, **small)
    truth = [d.insertion_intervals for d in demos]
    scores = cnn.score_detections([fitted.detect(d) for d in demos], truth)
    blind = cnn.ForceThresholdDetector(on_N=1000.0, off_N=500.0)
    assert cnn.score_detections([blind.detect(d) for d in demos], truth).tp == 0
    assert scores.iou_tp > 0
    # the chosen point is the best of the grid under the rule it is fitted by
    keys = []
    for damping in small["damping_grid_Nspm"]:
        for on in small["on_grid_N"]:
            for fraction in (0.25, 0.5, 0.75):
                for gap in (0.0, 0.5, 1.5):
                    d = cnn.ForceThresholdDetector(on, fraction * on, damping, 0.5, gap)
                    s = cnn.score_detections([d.detect(x) for x in demos], truth)
                    keys.append((np.nan_to_num(s.iou_f1), np.nan_to_num(s.f1)))
    assert (np.nan_to_num(scores.iou_f1), np.nan_to_num(scores.f1)) == max(keys)


def test_window_features_by_hand():
    rng = np.random.default_rng(0)
    signals = rng.normal(size=(1200, 9))
    starts = np.array([0, 10, 200])
    features = cnn.window_features(signals, starts, window=1000, n_blocks=10)
    assert features.shape == (3, 12 * 10 * 4)
    block = signals[200 + 300 : 200 + 400, 4]  # window 2, channel Ty, block 3
    got = features[2].reshape(12, 10, 4)[4, 3]
    assert got == pytest.approx([block.mean(), block.std(), block.min(), block.max()])
    force = np.linalg.norm(signals[10:110, :3], axis=1)  # window 1, |F|, block 0
    assert features[1].reshape(12, 10, 4)[9, 0] == pytest.approx(
        [force.mean(), force.std(), force.min(), force.max()]
    )
    with pytest.raises(ValueError, match="inside"):
        cnn.window_features(signals, np.array([300]))
    with pytest.raises(ValueError, match="multiple"):
        cnn.window_features(signals, starts, n_blocks=7)


def test_gradient_boosting_is_seeded_deterministic_and_finds_insertions(demos):
    first = cnn.fit_window_features(demos, seed=1, max_iter=60)
    again = cnn.fit_window_features(demos, seed=1, max_iter=60)
    demo = demos[0]
    a, b = first.detection(demo), again.detection(demo)
    assert np.array_equal(a.p_insertion, b.p_insertion)
    assert np.array_equal(a.segments, b.segments)
    assert isinstance(first, cnn.Detector)
    truth = [d.insertion_intervals for d in demos]
    scores = cnn.score_detections([first.detect(d) for d in demos], truth)
    assert scores.tp > 0  # in-sample: it has learnt the windows it was fitted on
    assert first.settings()["n_fit_windows"] == first.n_fit_windows > 0
    with pytest.raises(ValueError, match="0 positive"):
        cnn.fit_window_features([d for d in demos if len(d.insertion_intervals) == 0])


def test_fit_baselines_gives_three_detectors_scored_alike(demos):
    spec = ds.demonstration_spec(ds.INSERTION_V1, "val", 0, 0)
    assert spec.split == "val"
    baselines = cnn.fit_baselines(demos[:10], seed=0, boosting_iterations=10)
    assert [type(b).__name__ for b in baselines] == [
        "ReleaseWindowDetector",
        "ForceThresholdDetector",
        "WindowFeatureDetector",
    ]
    scores = cnn.evaluate_detectors(baselines, demos[10:])
    assert list(scores) == [b.name for b in baselines]
    assert all(s.n_demonstrations == 5 for s in scores.values())
