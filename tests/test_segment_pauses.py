"""Segmentation rules: the report's pauses and criteria, points of interest, gripper events."""

from __future__ import annotations

import numpy as np
import pytest
from _synthetic_logs import pick_place_log
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp.data import Demonstration, DemonstrationError
from segdmp.segment import (
    find_pauses,
    gripper_events,
    points_of_interest,
    segment_at_gripper_events,
    segment_at_pauses,
)

RATE_HZ = 20.0


def _pick_place(gap_s=2.0, pause_motion_m=0.002, transfer_s=3.0, with_gripper=False):
    """A 20 Hz pick-and-place log whose logger paused ``gap_s`` at the grasp and the release."""
    log = pick_place_log(
        rate_hz=RATE_HZ,
        pause_s=gap_s - 1 / RATE_HZ,
        pause_motion_m=pause_motion_m,
        transfer_s=transfer_s,
    )
    return log.demonstration(with_gripper=with_gripper)


def test_two_pauses_one_pick_to_place_segment():
    demo = _pick_place()
    result = segment_at_pauses(demo)
    assert len(result.pauses) == 2
    assert all(p.gap_s == pytest.approx(2.0) for p in result.pauses)
    [seg] = result.segments
    # From the first sample after the grasp gap to the last before the release gap.
    assert seg.start == result.pauses[0].index + 1
    assert seg.stop == result.pauses[1].index + 1
    assert np.all(np.diff(demo.t_s[seg.start : seg.stop]) < 0.5)
    assert seg.displacement_m == pytest.approx(np.hypot(0.3 - 0.002, 0.4), abs=1e-3)
    assert seg.z_range_m == pytest.approx(0.10)
    assert seg.duration_s == pytest.approx(5.85, abs=0.06)
    assert seg.of(demo).n_samples == seg.stop - seg.start


def test_a_gap_with_motion_is_not_a_pause():
    demo = _pick_place(pause_motion_m=0.02)  # 20 mm moved across the grasp gap
    pauses = segment_at_pauses(demo).pauses
    assert len(pauses) == 1
    assert segment_at_pauses(demo).segments == []
    assert len(segment_at_pauses(demo, max_motion_m=0.025).pauses) == 2


def test_short_gaps_are_not_pauses():
    demo = _pick_place(gap_s=0.4)
    assert find_pauses(demo.t_s, demo.position_m) == []
    assert len(find_pauses(demo.t_s, demo.position_m, min_gap_s=0.3)) == 2


@pytest.mark.parametrize(
    ("criterion", "value", "kept"),
    [
        ("min_duration_s", 5.0, True),
        ("min_duration_s", 6.0, False),
        ("min_displacement_m", 0.49, True),
        ("min_displacement_m", 0.51, False),
        ("min_z_range_m", 0.09, True),
        ("min_z_range_m", 0.11, False),
    ],
)
def test_each_criterion_can_reject(criterion, value, kept):
    result = segment_at_pauses(_pick_place(), **{criterion: value})
    assert len(result.candidates) == 1
    assert result.candidates[0].kept is kept
    assert len(result.segments) == int(kept)


@settings(deadline=None, max_examples=25)
@given(st.lists(st.floats(0.6, 4.0), min_size=0, max_size=6), st.integers(0, 2**31 - 1))
def test_pauses_are_exactly_the_long_still_gaps(gaps, seed):
    rng = np.random.default_rng(seed)
    n = 30 + 10 * len(gaps)
    dt = np.full(n - 1, 0.05)
    where = rng.choice(np.arange(5, n - 5), size=len(gaps), replace=False)
    dt[where] = gaps
    t = np.concatenate([[0.0], np.cumsum(dt)])
    pos = np.cumsum(rng.normal(scale=0.001, size=(n, 3)), axis=0)
    found = {p.index for p in find_pauses(t, pos)}
    motion = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    assert found == {int(k) for k in where if motion[k] < 0.015}


def test_points_of_interest_are_the_grasp_and_release():
    demo = _pick_place()
    found = points_of_interest(demo)
    assert len(found) == 2
    np.testing.assert_allclose([p.z_m for p in found], 0.03, atol=1e-9)
    pauses = find_pauses(demo.t_s, demo.position_m)
    # Each sits at the bottom, next to the logging gap of its pause.
    for poi, pause in zip(found, pauses, strict=True):
        assert abs(poi.index - pause.index) <= 1
        assert poi.speed_mps < 0.05


def test_points_of_interest_need_low_speed():
    t = np.arange(200) / RATE_HZ
    z = 0.2 + 0.1 * np.cos(2 * np.pi * t / 5.0)  # minima at 2.5 s and 7.5 s, moving 0.13 m/s
    pos = np.column_stack([0.5 * t, np.zeros_like(t), z])
    demo = Demonstration(t_s=t, position_m=pos, quaternion_wxyz=np.tile([1.0, 0, 0, 0], (200, 1)))
    assert points_of_interest(demo) == []
    assert len(points_of_interest(demo, max_speed_mps=1.0)) == 2


def test_gripper_events_and_segments():
    demo = _pick_place(with_gripper=True)
    events = gripper_events(demo)
    assert [e.kind for e in events] == ["close", "open"]
    segments = segment_at_gripper_events(demo)
    assert [(s.start, s.stop) for s in segments] == [
        (0, events[0].index),
        (events[0].index, events[1].index),
        (events[1].index, demo.n_samples),
    ]
    pauses = find_pauses(demo.t_s, demo.position_m)
    assert [e.index for e in events] == [p.index + 1 for p in pauses]


def test_gripper_segmentation_needs_a_gripper_channel():
    with pytest.raises(DemonstrationError, match="no gripper_command"):
        segment_at_gripper_events(_pick_place())


def test_one_sample_gripper_blips_merge():
    n = 10
    cmd = np.array([0, 1, 1, 1, 1, 0, 0, 0, 0, 1], dtype=np.int8)
    demo = Demonstration(
        t_s=np.arange(n) * 0.1,
        position_m=np.zeros((n, 3)),
        quaternion_wxyz=np.tile([1.0, 0, 0, 0], (n, 1)),
        gripper_command=cmd,
    )
    segments = segment_at_gripper_events(demo)
    assert [(s.start, s.stop) for s in segments] == [(0, 5), (5, 10)]
