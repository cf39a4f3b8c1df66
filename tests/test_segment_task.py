"""The paper's five-phase segmentation (segment_task) and the approach-point rule."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp.data import Demonstration, Phase
from segdmp.segment._task import (
    PHASE_NAMES,
    SegmentationError,
    advance_along_path,
    retreat_along_path,
    retreat_vertically,
    segment_task,
)

RATE_HZ = 125.0


def _move(a, b, seconds):
    n = int(round(seconds * RATE_HZ))
    s = np.linspace(0.0, 1.0, n, endpoint=False)[:, None]
    shape = 10 * s**3 - 15 * s**4 + 6 * s**5  # minimum jerk
    return a + (b - a) * shape


def insertion_demo(source="synthetic.npz"):
    """Approach, grasp (pause), lift, transfer, insert 30 mm, release (pause), retract."""
    home, pick = np.array([0.4, -0.2, 0.3]), np.array([0.4, -0.2, 0.05])
    above_hole, seated = np.array([0.55, 0.1, 0.12]), np.array([0.55, 0.1, 0.02])
    pieces = [
        _move(home, pick, 2.0),
        _move(pick, pick, 1.0),  # gripper closes
        _move(pick, above_hole, 3.0),
        _move(above_hole, seated, 2.0),
        _move(seated, seated, 1.0),  # gripper opens
        _move(seated, home, 2.0),
    ]
    position = np.vstack(pieces)
    n = len(position)
    starts = np.cumsum([0] + [len(p) for p in pieces])
    gripper = np.zeros(n, dtype=int)
    gripper[starts[1] + 10 : starts[4] + 60] = 1
    # Ground truth: the insertion is the last 30 mm of the descent.
    insertion = [int(starts[3] + 0.5 * len(pieces[3])), int(starts[4] + 5)]
    return Demonstration(
        t_s=np.arange(n) / RATE_HZ,
        position_m=position,
        quaternion_wxyz=np.tile([1.0, 0, 0, 0], (n, 1)),
        gripper_command=gripper,
        insertion_intervals=[insertion],
        source=source,
    )


def test_phases_tile_the_demo_in_order():
    demo = insertion_demo()
    seg = segment_task(demo)
    ranges = [seg.phases[name] for name in PHASE_NAMES]
    assert ranges[0][0] == 0 and ranges[-1][1] == demo.n_samples
    assert all(a[1] == b[0] for a, b in pairwise(ranges))
    assert seg.phases["pickup"][0] == seg.grasp_index == int(np.argmax(demo.gripper_command))
    # The approach point is 50 mm of path before the insertion end.
    start, end = seg.phases["insertion"]
    steps = np.linalg.norm(np.diff(demo.position_m[start : end + 1], axis=0), axis=1).sum()
    assert 0.05 <= steps < 0.05 + 0.01
    codes = seg.phase_codes(demo.n_samples)
    assert codes[0] == Phase.INITIAL_APPROACH and codes[-1] == Phase.RETRACTION
    assert set(np.unique(codes)) == {1, 2, 3, 4, 5}


def test_split_pieces_share_their_boundary_samples():
    demo = insertion_demo()
    pieces = segment_task(demo).split(demo)
    assert list(pieces) == list(PHASE_NAMES)
    for a, b in pairwise(pieces.values()):
        np.testing.assert_array_equal(a.position_m[-1], b.position_m[0])


def test_clear_errors_name_the_phase_and_file():
    demo = insertion_demo()
    never_closed = demo.replace(gripper_command=np.zeros(demo.n_samples, dtype=int))
    with pytest.raises(SegmentationError, match="synthetic.npz: no gripper close"):
        segment_task(never_closed)
    with pytest.raises(SegmentationError, match="no insertion detected"):
        segment_task(demo, detector=lambda d: np.zeros((0, 2), dtype=int))
    with pytest.raises(SegmentationError, match=r"2 insertions detected \(samples \[1000, 1010\)"):
        segment_task(demo, detector=lambda d: np.array([[1000, 1010], [1100, 1120]]))
    with pytest.raises(SegmentationError, match="before the gripper closes"):
        segment_task(demo, detector=lambda d: np.array([[10, 50]]))
    with pytest.raises(SegmentationError, match="phase insertion_approach spans"):
        segment_task(demo, approach_distance_m=0.6)
    grasp = int(np.argmax(demo.gripper_command))
    with pytest.raises(SegmentationError, match="synthetic.npz: phase insertion_approach spans"):
        segment_task(
            demo, detector=lambda d: np.array([[grasp + 1, grasp + 5]]), approach_rule="height"
        )


def test_no_ground_truth_is_an_error():
    demo = insertion_demo().replace(insertion_intervals=None)
    with pytest.raises(SegmentationError, match="no ground-truth insertion_intervals"):
        segment_task(demo)


paths = st.integers(3, 60).flatmap(
    lambda n: st.lists(
        st.tuples(*[st.floats(-0.01, 0.01, allow_nan=False)] * 3), min_size=n, max_size=n
    )
)


@settings(deadline=None, max_examples=60)
@given(steps=paths, distance=st.floats(0.0, 0.2))
def test_retreat_is_the_last_sample_at_least_the_distance_back(steps, distance):
    positions = np.cumsum(np.asarray(steps), axis=0)
    end = len(positions) - 1
    k = retreat_along_path(positions, end, distance)
    length = lambda i: np.linalg.norm(np.diff(positions[i : end + 1], axis=0), axis=1).sum()  # noqa: E731
    if k > 0 or length(0) >= distance:
        assert length(k) >= distance - 1e-12
        assert k == end or length(k + 1) < distance + 1e-12
    j = advance_along_path(positions, 0, distance)
    assert (
        j == end
        or np.linalg.norm(np.diff(positions[: j + 1], axis=0), axis=1).sum() >= distance - 1e-12
    )


@settings(deadline=None, max_examples=80)
@given(
    heights=st.lists(st.floats(-0.1, 0.1, allow_nan=False), min_size=2, max_size=60),
    height=st.floats(0.0, 0.1),
    data=st.data(),
)
def test_retreat_vertically_is_the_last_sample_high_enough_or_the_highest(heights, height, data):
    z = np.asarray(heights)
    positions = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    end = len(z) - 1
    start = data.draw(st.integers(0, end))
    k = retreat_vertically(positions, end, height, start)
    assert start <= k <= end
    rise = z - z[end]
    if np.any(rise[start : end + 1] >= height):
        assert rise[k] >= height
        assert not np.any(rise[k + 1 : end + 1] >= height)
    else:
        assert rise[k] == rise[start : end + 1].max()
        assert not np.any(rise[k + 1 : end + 1] == rise[k])


def bouncing_demo():
    """insertion_demo, then 60 mm of path in 2 mm bounces on the seat before the release."""
    demo = insertion_demo()
    seg = segment_task(demo)
    end = seg.insertion_interval[1]
    bounce = 0.001 * (1.0 - np.cos(np.linspace(0.0, 30.0 * np.pi, 250)))  # 15 bounces
    n = demo.n_samples
    position = np.vstack(
        [demo.position_m[:end], demo.position_m[end] + np.outer(bounce, [0, 0, 1])]
    )
    position = np.vstack([position, demo.position_m[end:]])
    gripper = np.concatenate(
        [demo.gripper_command[:end], np.ones(250, int), demo.gripper_command[end:]]
    )
    start, _ = demo.insertion_intervals[0]
    return Demonstration(
        t_s=np.arange(n + 250) / RATE_HZ,
        position_m=position,
        quaternion_wxyz=np.tile([1.0, 0, 0, 0], (n + 250, 1)),
        gripper_command=gripper,
        insertion_intervals=[[start, end + 250]],
        source="bouncing.npz",
    )


def test_bounces_on_the_seat_use_up_the_path_not_the_height():
    demo = bouncing_demo()
    by_path = segment_task(demo)
    by_height = segment_task(demo, approach_rule="height")
    z = demo.position_m[:, 2]
    end = by_path.phases["insertion"][1]
    assert by_height.phases["insertion"][1] == end
    # The paper's 50 mm of path lie within the bounces, 2 mm above the seat at most.
    assert z[by_path.approach_point_index] - z[end] <= 0.002 + 1e-9
    # The height rule's approach point is 50 mm up, the last sample that high.
    k = by_height.approach_point_index
    assert z[k] - z[end] >= 0.05 and z[k + 1] - z[end] < 0.05
    assert by_height.phases["insertion_approach"] == (by_path.phases["insertion_approach"][0], k)


def test_height_rule_without_a_sample_that_high_takes_the_highest_after_the_pickup():
    demo = insertion_demo()
    seg = segment_task(demo, approach_rule="height", approach_distance_m=0.5)
    lift_end = seg.phases["pickup"][1]
    z = demo.position_m[:, 2]
    k = seg.approach_point_index
    assert k > lift_end and z[k] == z[lift_end : seg.phases["insertion"][1]].max()


def test_an_unknown_approach_rule_is_refused():
    with pytest.raises(ValueError, match="approach_rule must be one of"):
        segment_task(insertion_demo(), approach_rule="vertical")
