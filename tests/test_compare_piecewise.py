"""Complete vs piecewise GMM/GMR: sample counts, per-slot models, errors on like points."""

from __future__ import annotations

import numpy as np
import pytest
from _synthetic_logs import pick_place_log

from segdmp.compare import GMR, compare_complete_vs_piecewise, resample_on_phase
from segdmp.data import Demonstration
from segdmp.segment import segment_at_pauses


def _demo(seed: int) -> Demonstration:
    """A 20 Hz pick-and-place with 2 s logging gaps at grasp and release, varied by ``seed``."""
    log = pick_place_log(
        seed, scatter_m=0.01, demo_speed=(0.85, 1.15), noise_m=0.0005, return_home=False
    )
    return log.demonstration()


@pytest.fixture(scope="module")
def demos_and_segments():
    demos = [_demo(k) for k in range(5)]
    return demos, [segment_at_pauses(d).segments for d in demos]


@pytest.fixture(scope="module")
def comparison(demos_and_segments):
    demos, segments = demos_and_segments
    return compare_complete_vs_piecewise(demos, segments, k_range=range(1, 16), seed=0)


def test_sample_counts_follow_the_report(demos_and_segments, comparison):
    demos, segments = demos_and_segments
    assert [len(s) for s in segments] == [1] * 5
    assert comparison.n_samples_complete == 5 * 200
    assert comparison.n_samples_piecewise == 5 * 100
    assert len(comparison.k_piecewise) == 1 and 1 <= comparison.k_piecewise[0] <= 15
    assert comparison.k_complete == comparison.bic_complete.k
    assert comparison.excluded_segments == 0


def test_errors_are_what_the_models_predict(demos_and_segments, comparison):
    demos, segments = demos_and_segments
    per_demo = []
    for demo in demos:
        s, p = resample_on_phase(demo.t_s, demo.position_m, 200)
        mean, _ = comparison.complete_model.predict(s)
        per_demo.append(np.mean(np.linalg.norm(mean - p, axis=1)) * 1000)
    np.testing.assert_allclose(comparison.complete_error_per_demo_mm, per_demo)
    assert comparison.complete_error_mm == pytest.approx(np.mean(per_demo))

    model = comparison.piecewise_models[0]
    errors = []
    for demo, [seg] in zip(demos, segments, strict=True):
        window = (demo.t_s[seg.start], demo.t_s[seg.stop - 1])
        s, p = resample_on_phase(demo.t_s, demo.position_m, 100, window)
        mean, _ = model.predict(s)
        errors.append(np.mean(np.linalg.norm(mean - p, axis=1)) * 1000)
    assert comparison.piecewise_error_mm == pytest.approx(np.mean(errors))


def test_models_are_close_to_the_pointwise_mean(demos_and_segments, comparison):
    # The pointwise mean of the resampled demonstrations is the best curve of phase one can
    # hope for (it minimises the squared error); a sound GMR comes within 30 % of it.
    demos, segments = demos_and_segments
    whole = np.array([resample_on_phase(d.t_s, d.position_m, 200)[1] for d in demos])
    pieces = np.array(
        [
            resample_on_phase(d.t_s, d.position_m, 100, (d.t_s[s.start], d.t_s[s.stop - 1]))[1]
            for d, [s] in zip(demos, segments, strict=True)
        ]
    )
    for samples, error in (
        (whole, comparison.complete_error_mm),
        (pieces, comparison.piecewise_error_mm),
    ):
        floor = np.mean(np.linalg.norm(samples - samples.mean(axis=0), axis=2)) * 1000
        assert 0.8 * floor < error < 1.3 * floor


def test_slots_reached_by_one_demo_are_not_modelled(demos_and_segments):
    demos, segments = demos_and_segments
    extra = [list(s) for s in segments]
    extra[0].append((10, 40))  # a second segment only demo 0 has
    result = compare_complete_vs_piecewise(demos, extra, k_range=range(1, 4), seed=0)
    assert result.excluded_segments == 1 and len(result.piecewise_models) == 1


def test_no_shared_slot_gives_nan(demos_and_segments):
    demos, _ = demos_and_segments
    result = compare_complete_vs_piecewise(demos, [[]] * 5, k_range=range(1, 3), seed=0)
    assert np.isnan(result.piecewise_error_mm) and result.k_piecewise == []
    assert isinstance(result.complete_model, GMR)


def test_bad_segments_are_refused(demos_and_segments):
    demos, segments = demos_and_segments
    with pytest.raises(ValueError, match="one segment list per"):
        compare_complete_vs_piecewise(demos, segments[:2])
    with pytest.raises(ValueError, match=r"segment \[5, 6\) is not a range of >= 2"):
        compare_complete_vs_piecewise(demos, [[(5, 6)]] * 5)
