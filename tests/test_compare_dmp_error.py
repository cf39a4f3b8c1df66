"""The DMP reproduction error on one time base, and the report's two-time-base artefact."""

from __future__ import annotations

import numpy as np
import pytest

from segdmp.compare import dmp_reproduction_error  # noqa: E402
from segdmp.data import Demonstration
from segdmp.preprocess import clean_gaps, resample_uniform  # noqa: E402


def _segment(gaps: bool = True) -> Demonstration:
    """A 20 Hz lift-transfer-lower motion; with ``gaps`` the logger skipped 1.5 s twice."""
    t = np.arange(140) * 0.05
    if gaps:
        t[40:] += 1.5
        t[90:] += 1.5
    s = (t - t[0]) / (t[-1] - t[0])
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    pos = np.column_stack([0.25 + 0.3 * blend, -0.2 + 0.4 * blend, 0.03 + 0.1 * np.sin(np.pi * s)])
    return Demonstration(t_s=t, position_m=pos, quaternion_wxyz=np.tile([1.0, 0, 0, 0], (140, 1)))


def test_error_is_measured_on_the_grid_the_dmp_was_fitted_on():
    segment = _segment()
    result = dmp_reproduction_error(segment, n_kernels=50)
    cleaned = clean_gaps(segment.t_s)
    t, y = resample_uniform(cleaned.t_s, segment.position_m, step_s=0.01)
    np.testing.assert_array_equal(result.t_s, t)
    np.testing.assert_array_equal(result.demonstrated_m, y)
    distance = np.linalg.norm(result.reproduced_m - y, axis=1) * 1000
    assert result.error_mm == pytest.approx(distance.mean())
    assert result.max_error_mm == pytest.approx(distance.max())
    # Cleaning turns each gap into a jump (the velocity caveat), which no DMP follows exactly.
    assert result.max_error_mm > 5 * dmp_reproduction_error(_segment(gaps=False)).max_error_mm


def test_a_smooth_segment_is_reproduced_to_the_millimetre():
    assert dmp_reproduction_error(_segment(gaps=False), n_kernels=50).error_mm < 1.0


def test_the_reports_measure_inflates_the_same_fit():
    # The report compared the rollout (on cleaned time) with the demonstration interpolated on
    # the original clock's normalised time; the gaps shift one against the other.
    segment = _segment()
    result = dmp_reproduction_error(segment, n_kernels=50)
    raw_phase = (segment.t_s - segment.t_s[0]) / segment.duration_s
    rollout_phase = np.linspace(0.0, 1.0, result.t_s.size)
    original = np.column_stack(
        [np.interp(rollout_phase, raw_phase, segment.position_m[:, d]) for d in range(3)]
    )
    report_error_mm = np.mean(np.linalg.norm(result.reproduced_m - original, axis=1)) * 1000
    assert report_error_mm > 5 * result.error_mm
