"""The report's gap cleaning and uniform resampling, and the velocity caveat they carry."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from segdmp.data import DemonstrationError
from segdmp.preprocess import clean_gaps, resample_uniform

steps = st.lists(st.floats(0.001, 5.0), min_size=1, max_size=60)


def test_gaps_become_the_nominal_step():
    t = np.array([10.0, 10.05, 10.10, 13.10, 13.15, 13.20, 15.0])
    pos = np.zeros((7, 3))
    pos[3:, 0] = 0.005  # 5 mm across the 3 s gap
    cleaned = clean_gaps(t, pos)
    np.testing.assert_allclose(cleaned.t_s, [0, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30], atol=1e-12)
    np.testing.assert_array_equal(cleaned.gap_index, [2, 5])
    np.testing.assert_allclose(cleaned.raw_step_s, [3.0, 1.8])
    assert cleaned.removed_s == pytest.approx(3.0 + 1.8 - 0.1)
    # The caveat: 5 mm in 3 s (1.7 mm/s) becomes 5 mm in 50 ms (100 mm/s).
    np.testing.assert_allclose(cleaned.speed_before_mps[0], 0.005 / 3.0)
    np.testing.assert_allclose(cleaned.speed_after_mps[0], 0.1)


@settings(deadline=None, max_examples=60)
@given(steps)
@example([1.0, 3.0, 0.15])
def test_cleaned_steps_never_exceed_the_threshold(dts):
    t = np.concatenate([[0.0], np.cumsum(dts)])
    cleaned = clean_gaps(t)
    step = np.diff(cleaned.t_s)
    assert np.all(step > 0) and np.all(step <= 0.15)
    # the steps the function sees are those of the summed times, not the drawn ones
    # (0.15 after 4.0 is 0.15000000000000036)
    raw = np.diff(t)
    kept = raw <= 0.15
    np.testing.assert_allclose(step[kept], raw[kept], rtol=1e-9, atol=1e-12)
    assert cleaned.t_s[-1] == pytest.approx(t[-1] - cleaned.removed_s, abs=1e-9)


@settings(deadline=None, max_examples=60)
@given(steps, st.floats(-2, 2), st.floats(-1, 1))
def test_resampling_reproduces_a_linear_motion(dts, slope, offset):
    t = np.concatenate([[0.0], np.cumsum(dts)])
    grid, y = resample_uniform(t, slope * t + offset, step_s=0.01)
    assert grid[0] == t[0] and grid[-1] == t[-1]
    assert grid.size >= 100
    np.testing.assert_allclose(y, slope * grid + offset, atol=1e-9)
    if grid.size > 100:
        np.testing.assert_allclose(np.diff(grid), 0.01, rtol=0.01)


def test_resampling_keeps_columns_apart():
    t = np.array([0.0, 0.5, 2.0])
    values = np.array([[0.0, 1.0], [1.0, 1.0], [1.0, 4.0]])
    grid, out = resample_uniform(t, values, step_s=0.5, min_samples=2)
    np.testing.assert_allclose(grid, [0, 0.5, 1.0, 1.5, 2.0])
    np.testing.assert_allclose(out, [[0, 1], [1, 1], [1, 2], [1, 3], [1, 4]])


@pytest.mark.parametrize(
    ("t", "pattern"),
    [([0.0, 1.0, 1.0], "strictly increase"), ([0.0, np.nan], "NaN"), ([0.0], "at least 2")],
)
def test_bad_times_are_refused(t, pattern):
    with pytest.raises(DemonstrationError, match=pattern):
        clean_gaps(np.array(t))


def test_bad_values_are_refused():
    with pytest.raises(DemonstrationError, match=r"shape \(3,\) or \(3, D\)"):
        resample_uniform(np.arange(3.0), np.zeros((4, 2)))
    with pytest.raises(DemonstrationError, match="NaN or inf at sample 1"):
        resample_uniform(np.arange(3.0), np.array([0.0, np.inf, 1.0]))
    with pytest.raises(DemonstrationError, match="positive"):
        clean_gaps(np.arange(3.0), gap_threshold_s=0)
