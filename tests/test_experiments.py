"""The task primitives of the paper's method: learning, generalization, timing, the path metric.

The pure parts run on a synthetic demonstration; the cell is exercised in
``tests/test_experiments_sim.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_segment_task import bouncing_demo, insertion_demo

from segdmp.experiments import (
    insertion_path_error_m,
    learn_regular,
    learn_segmented,
    learn_segmented_height,
)
from segdmp.segment import PHASE_NAMES, segment_task


@pytest.fixture(scope="module")
def demo():
    return insertion_demo()


@pytest.fixture(scope="module")
def segmented(demo):
    return learn_segmented(demo, segment_task(demo))


@pytest.fixture(scope="module")
def regular(demo):
    return learn_regular(demo, segment_task(demo))


def _window(primitive, rollout, name, speed=None):
    start, end = primitive.phase_windows_s(speed)[name]
    return (rollout.t >= start - 1e-9) & (rollout.t <= end + 1e-9)


def test_segmented_primitive_reproduces_the_demonstration(demo, segmented):
    rollout = segmented.rollout()
    n = min(len(rollout.t), demo.n_samples)
    error = np.linalg.norm(rollout.positions[:n] - demo.position_m[:n], axis=1)
    assert error.max() < 1e-3
    assert segmented.dmp.n_segments == 5 and segmented.phase_names == PHASE_NAMES


@settings(deadline=None, max_examples=15)
@given(offset=st.tuples(*[st.floats(-0.03, 0.03, allow_nan=False)] * 2).map(lambda v: (*v, 0.0)))
def test_a_moved_insertion_is_translated_exactly(segmented, offset):
    base = segmented.rollout()
    moved = segmented.generalized(offset).rollout()
    inside = _window(segmented, base, "insertion")
    # The insertion segment's own samples move rigidly; its first sample is the junction.
    shift = moved.positions[inside] - base.positions[inside]
    np.testing.assert_allclose(shift, np.broadcast_to(offset, shift.shape), atol=1e-9)
    # The phases before the insertion approach are untouched, bit for bit.
    before = _window(segmented, base, "pickup") | _window(segmented, base, "initial_approach")
    np.testing.assert_array_equal(moved.positions[before], base.positions[before])


def test_regular_primitive_ends_its_first_segment_at_the_insertion_end(demo, regular, segmented):
    segmentation = segment_task(demo)
    _, end = segmentation.phases["insertion"]
    # The paper's regular DMP: one primitive up to the insertion end (the release), its goal
    # the demonstrated pose there, then the retraction; the kernel total is the segmented one's.
    assert regular.dmp.n_segments == 2
    np.testing.assert_allclose(regular.dmp.goals[0], demo.pose[end], atol=1e-9)
    np.testing.assert_allclose(regular.dmp.goals[0], segmented.dmp.goals[3], atol=1e-9)
    np.testing.assert_allclose(regular.dmp.goals[1], demo.pose[-1], atol=1e-9)
    per_segment = regular.dmp.settings.kernels.n_kernels
    assert 2 * per_segment == 5 * segmented.dmp.settings.kernels.n_kernels
    # The joined primitive reproduces the demonstration (the refit of eqs. 10-12).
    rollout = regular.rollout()
    n = min(len(rollout.t), demo.n_samples)
    assert np.linalg.norm(rollout.positions[:n] - demo.position_m[:n], axis=1).max() < 2e-3


@settings(deadline=None, max_examples=10)
@given(offset=st.tuples(*[st.floats(-0.03, 0.03, allow_nan=False)] * 2).map(lambda v: (*v, 0.0)))
def test_a_moved_regular_goal_is_the_moved_insertion_end(regular, offset):
    base = regular.rollout()
    moved_primitive = regular.generalized(offset)
    moved = moved_primitive.rollout()
    goal = regular.dmp.goals[0]
    np.testing.assert_allclose(moved_primitive.dmp.goals[0, :3], goal[:3] + offset, atol=1e-12)
    np.testing.assert_allclose(moved_primitive.dmp.goals[0, 3:], goal[3:], atol=1e-12)
    # The retraction keeps its own goal and starts at the moved insertion end.
    np.testing.assert_allclose(moved_primitive.dmp.goals[1], regular.dmp.goals[1], atol=1e-12)
    np.testing.assert_allclose(
        moved_primitive.dmp.system.starts[1], moved_primitive.dmp.system.goals[0]
    )
    start_s, end_s = regular.phase_windows_s()["insertion"]
    at_end = int(np.argmin(np.abs(moved.t - end_s)))
    shift = moved.positions[at_end] - base.positions[at_end]
    np.testing.assert_allclose(shift, offset, atol=1.5e-3)
    # The ramped goal spreads the move over the whole first segment: the grasp moves too, and
    # the insertion is not carried over rigidly (the paper's failure mechanism).
    inside = _window(regular, base, "insertion")
    shifts = moved.positions[inside] - base.positions[inside]
    if np.linalg.norm(offset) > 0.005:
        assert np.linalg.norm(shifts - offset, axis=1).max() > 0.01 * np.linalg.norm(offset)


def test_a_turned_regular_goal_turns_the_insertion_end_orientation(regular):
    from segdmp import quaternion as quat

    yaw = np.radians(10.0)
    moved = regular.generalized((0.0, 0.0, 0.0), yaw)
    turned = quat.multiply(
        quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), yaw), regular.dmp.goals[0, 3:]
    )
    assert quat.angle_between(moved.dmp.goals[0, 3:], turned) < 1e-9
    np.testing.assert_allclose(moved.dmp.goals[0, :3], regular.dmp.goals[0, :3], atol=1e-12)


def test_rotating_the_insertion_about_the_hole_keeps_its_shape(segmented):
    yaw = np.radians(10.0)
    base = segmented.rollout()
    moved = segmented.generalized((0.0, 0.0, 0.0), yaw).rollout()
    inside = _window(segmented, base, "insertion")
    hole = segmented.dmp.goals[3, :3]
    c, s = np.cos(yaw), np.sin(yaw)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    expected = hole + (base.positions[inside] - hole) @ rotation.T
    np.testing.assert_allclose(moved.positions[inside], expected, atol=1e-6)


def _yaw_deg(quaternions):
    from segdmp import quaternion as quat

    m = np.array([quat.to_matrix(q) for q in quaternions])
    return np.degrees(np.unwrap(np.arctan2(m[:, 1, 0], m[:, 0, 0])))


def test_a_turn_changes_the_approach_orientation_not_its_positions(segmented):
    # Notebook 07 and bench/turn_effect.py: the turned primitive lowers the part along the
    # unturned path while still turning it; the new yaw is reached at the approach point.
    offset, yaw_deg = np.array([0.01, 0.0, 0.0]), 12.0
    turned = segmented.generalized(offset, np.radians(yaw_deg)).rollout()
    straight = segmented.generalized(offset, 0.0).rollout()
    approach = _window(segmented, straight, "insertion_approach")
    gap = np.linalg.norm(turned.positions[approach] - straight.positions[approach], axis=1)
    assert gap.max() < 2e-4  # the positions hardly change
    lag = _yaw_deg(turned.quaternions) - _yaw_deg(straight.quaternions)
    during = lag[approach]
    assert abs(during[-1] - yaw_deg) < 0.1  # complete at the approach point
    middle = during[len(during) // 2]
    assert middle < 0.9 * yaw_deg, middle  # still turning halfway through the approach


def test_the_height_rule_puts_the_descent_into_the_rigid_insertion():
    demo = bouncing_demo()
    segmentation = segment_task(demo)
    by_path = learn_segmented(demo, segmentation)
    by_height = learn_segmented_height(demo, segmentation)
    seat_z = demo.position_m[segmentation.phases["insertion"][1], 2]
    # The path rule's insertion is the bounces; the height rule's starts 50 mm up.
    assert by_path.demonstration_insertion_m[:, 2].max() - seat_z <= 0.002 + 1e-9
    assert by_height.demonstration_insertion_m[0, 2] - seat_z >= 0.05
    assert by_height.method == "segmented"
    np.testing.assert_allclose(by_height.phase_durations_s.sum(), by_path.phase_durations_s.sum())
    # Moved, the whole descent keeps its shape: it is inside the rigid segment.
    offset = np.array([0.01, -0.005, 0.0])
    rollout = by_height.rollout()
    moved = by_height.generalized(offset).rollout()
    window = _window(by_height, rollout, "insertion")
    np.testing.assert_allclose(
        moved.positions[window], rollout.positions[window] + offset, atol=1e-9
    )


def test_event_times_follow_the_speed_factors(segmented):
    assert segmented.event_times() == list(segmented.gripper_events)
    speed = {"initial_approach": 2.0, "insertion": 0.5}
    windows = segmented.phase_windows_s(speed)
    durations = segmented.phase_durations_s
    assert windows["initial_approach"] == (0.0, pytest.approx(durations[0] / 2))
    assert windows["insertion"][1] - windows["insertion"][0] == pytest.approx(2 * durations[3])
    (close_demo, _), (open_demo, _) = segmented.gripper_events
    (close_run, kind_close), (open_run, kind_open) = segmented.event_times(speed)
    assert (kind_close, kind_open) == ("close", "open")
    # The close happens at the start of the pickup phase, which now begins after half the
    # initial approach's demonstrated time.
    pickup_start_demo = durations[0]
    assert close_run == pytest.approx(windows["pickup"][0] + (close_demo - pickup_start_demo))
    assert open_run > windows["insertion"][0]
    with pytest.raises(ValueError, match="unknown phases"):
        segmented.taus({"lunch": 2.0})
    with pytest.raises(ValueError, match="must be > 0"):
        segmented.taus({"pickup": 0.0})


def test_regular_primitive_has_one_timing_up_to_the_insertion_end(regular):
    with pytest.raises(ValueError, match="one timing up to the insertion end"):
        regular.rollout({"insertion": 0.5})
    assert len(regular.rollout({name: 2.0 for name in PHASE_NAMES}).t) < len(regular.rollout().t)
    # The retraction is its own segment: its speed alone changes only its window.
    speed = {"retraction": 2.0}
    np.testing.assert_allclose(regular.segment_taus(speed), [1.0, 0.5])
    windows, plain = regular.phase_windows_s(speed), regular.phase_windows_s()
    assert windows["insertion"] == plain["insertion"]
    rollout = regular.rollout(speed)
    assert rollout.t[-1] == pytest.approx(windows["retraction"][1], abs=0.008)
    np.testing.assert_allclose(rollout.positions[-1], regular.dmp.goals[1, :3], atol=2e-3)
    # The events keep their place in their phase, on that phase's clock.
    taus = dict(zip(PHASE_NAMES, regular.taus(speed), strict=True))
    for (demo_s, kind), (run_s, run_kind) in zip(
        regular.gripper_events, regular.event_times(speed), strict=True
    ):
        name = next(n for n, (a, b) in plain.items() if a <= demo_s < b)
        assert run_kind == kind
        assert run_s == pytest.approx(windows[name][0] + taus[name] * (demo_s - plain[name][0]))


def test_insertion_path_error():
    path = np.column_stack([np.zeros(50), np.zeros(50), np.linspace(0.05, 0.0, 50)])
    assert insertion_path_error_m(path, path, (0, 0, 0)) == pytest.approx(0.0, abs=1e-15)
    offset = np.array([0.01, -0.02, 0.0])
    assert insertion_path_error_m(path + offset, path, offset) == pytest.approx(0.0, abs=1e-12)
    # 1 mm beside the moved path, every point: the error is 1 mm.
    assert insertion_path_error_m(path + offset + [0.001, 0, 0], path, offset) == pytest.approx(
        0.001
    )
    # Executed points between demonstrated samples are measured to the polyline, not the points.
    coarse = path[::7]  # keeps both ends (indices 0, 7, ..., 49)
    assert insertion_path_error_m(path, coarse, (0, 0, 0)) < 1e-12
    # A phase window cut a tick early or late runs past the ends: not a path error...
    longer = np.vstack([[[0.0, 0.0, 0.051]], path, [[0.0, 0.0, -0.001]]])
    assert insertion_path_error_m(longer, path, (0, 0, 0)) < 1e-12
    # ...but a path beside the demonstrated one still is, overhang or not.
    assert insertion_path_error_m(longer + [0.0005, 0, 0], path, (0, 0, 0)) == pytest.approx(0.0005)
    with pytest.raises(ValueError, match="needs executed points"):
        insertion_path_error_m(np.zeros((0, 3)), path, (0, 0, 0))


def test_phases_plot_has_a_title_and_legends_outside_the_axes():
    import matplotlib

    matplotlib.use("Agg")
    from segdmp import sim
    from segdmp.experiments import plot_phases
    from segdmp.segment import segment_task

    demo = sim.teach("usb", seed=0)
    fig = plot_phases(demo, segment_task(demo))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    assert "five phases" in fig._suptitle.get_text()
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes]
    assert len(legends) == 4 and all(legend is not None for legend in legends)
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), "a legend covers a plot"
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "initial approach",
        "pickup",
        "insertion approach",
        "insertion",
        "retraction",
    ]


def test_execution_recording_is_labelled_by_phase_window():
    from segdmp.data import Demonstration, Phase
    from segdmp.experiments._pipeline import _with_phases

    t = np.arange(0, 10.0, 0.008)
    recording = Demonstration(
        t_s=t,
        position_m=np.zeros((t.size, 3)),
        quaternion_wxyz=np.tile([1.0, 0.0, 0.0, 0.0], (t.size, 1)),
    )
    windows = {"initial_approach": (0.0, 4.0), "pickup": (4.0, 6.0), "insertion": (6.0, 9.0)}
    phase = _with_phases(recording, windows).phase
    assert phase[t < 4.0].tolist() == [int(Phase.INITIAL_APPROACH)] * int(np.sum(t < 4.0))
    assert set(phase[(t > 4.01) & (t < 5.99)]) == {int(Phase.PICKUP)}
    assert set(phase[(t > 6.01) & (t < 8.99)]) == {int(Phase.INSERTION)}
    assert set(phase[t > 9.01]) == {int(Phase.OTHER)}
