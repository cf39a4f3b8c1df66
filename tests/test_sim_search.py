"""Force-controlled search on a stalled insertion: the spiral, the stall detector, the tilt."""

from __future__ import annotations

import functools
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp import quaternion, sim
from segdmp.sim._cell import TOOL_DOWN
from segdmp.sim._robot import CONTROL_HZ

T = 1.0 / CONTROL_HZ


# -- the spiral's waypoints -------------------------------------------------------------------
def _arc_length(theta, b):
    """Arc length of r = b theta from the centre (closed form)."""
    return 0.5 * b * (theta * np.sqrt(1.0 + theta**2) + np.arcsinh(theta))


_spirals = dict(
    pitch=st.floats(1e-4, 1e-3),
    speed=st.floats(1e-3, 1e-2),
    radius=st.floats(5e-4, 3e-3),
)


@settings(deadline=None, max_examples=30)
@given(**_spirals)
def test_the_spiral_is_archimedean_bounded_and_walked_at_constant_speed(pitch, speed, radius):
    offsets = sim.spiral_offsets(pitch, speed, radius)
    np.testing.assert_array_equal(offsets[0], [0.0, 0.0])
    r = np.hypot(offsets[:, 0], offsets[:, 1])
    assert np.all(r <= radius * (1 + 1e-12)) and r[-1] == pytest.approx(radius, rel=1e-9)
    # r = p theta / 2 pi on the unwrapped angle: the radius grows by one pitch a turn
    theta = np.unwrap(np.arctan2(offsets[1:, 1], offsets[1:, 0]))
    theta += 2 * np.pi * np.round((r[1:] * 2 * np.pi / pitch - theta)[0] / (2 * np.pi))
    np.testing.assert_allclose(r[1:], pitch * theta / (2 * np.pi), rtol=1e-9, atol=1e-15)
    # every tick but the clipped last one covers v T of the arc
    s = _arc_length(r * 2 * np.pi / pitch, pitch / (2 * np.pi))
    steps = np.diff(s)
    np.testing.assert_allclose(steps[:-1], speed * T, rtol=1e-6)
    assert 0 < steps[-1] <= speed * T * (1 + 1e-6)


def test_the_spiral_leaves_no_point_of_its_disc_farther_than_half_a_pitch():
    pitch, speed, radius = 3.6e-4, 4e-3, 3e-3
    offsets = sim.spiral_offsets(pitch, speed, radius)
    rng = np.random.default_rng(0)
    ring = radius - pitch  # the outermost turn has nothing beyond it
    angle, rad = rng.uniform(0, 2 * np.pi, 400), ring * np.sqrt(rng.uniform(0, 1, 400))
    points = np.column_stack([rad * np.cos(angle), rad * np.sin(angle)])
    nearest = np.min(np.linalg.norm(points[:, None, :] - offsets[None, :, :], axis=2), axis=1)
    # half a pitch, and half a tick's step between the waypoints
    assert np.max(nearest) <= pitch / 2 + speed * T / 2
    # a pitch twice as wide leaves gaps the USB socket's capture width would fall through
    wide = sim.spiral_offsets(2 * pitch, speed, radius)
    nearest_wide = np.min(np.linalg.norm(points[:, None, :] - wide[None, :, :], axis=2), axis=1)
    assert np.max(nearest_wide) > pitch * 0.8


def test_a_spiral_that_would_step_over_its_pitch_is_refused():
    with pytest.raises(ValueError, match="longer than the pitch"):
        sim.spiral_offsets(1e-4, 0.05, 2e-3)
    with pytest.raises(ValueError, match="pitch_m"):
        sim.spiral_offsets(0.0, 4e-3, 2e-3)


# -- the stall detector -----------------------------------------------------------------------
def _feed(detector, pushes, depths, references):
    return [
        detector.update(k * T, push, depth, ref)
        for k, (push, depth, ref) in enumerate(zip(pushes, depths, references, strict=True))
    ]


def test_the_detector_fires_a_dwell_after_the_push_rises_with_no_progress():
    detector = sim.StallDetector()
    n = 125
    t = np.arange(n) * T
    pushes = 40.0 * t  # rising against the rim, about as fast as in a stalled replay
    depths = 0.05 + 0.001 * t  # creeping 1 mm/s as the contact and the grasp give
    references = 0.05 + 0.0064 * t  # the reference goes on at 6.4 mm/s
    fired = _feed(detector, pushes, depths, references)
    above = int(np.argmax(pushes > detector.force_N))
    first = fired.index(True)
    assert first == above + math.ceil(detector.dwell_s * CONTROL_HZ)
    assert not any(fired[:first])


def test_the_detector_does_not_fire_on_steady_progress_in_free_space_or_at_the_seat():
    n = 250
    t = np.arange(n) * T
    rng = np.random.default_rng(1)
    moving = 0.05 + 0.0064 * t
    # pressing through a tight fit, the part follows the reference
    assert not any(_feed(sim.StallDetector(), np.full(n, 30.0), moving - 0.003, moving))
    # free space: sensor noise only, the part lagging far behind makes no difference
    noise = rng.normal(0.0, 0.3, n)
    assert not any(_feed(sim.StallDetector(), noise, np.full(n, 0.05), moving))
    # seated: pressing hard, the reference stands at the seat too
    assert not any(_feed(sim.StallDetector(), np.full(n, 40.0), np.full(n, 0.06), np.full(n, 0.06)))


def test_a_push_that_drops_below_the_threshold_restarts_the_dwell():
    detector = sim.StallDetector()
    n = 100
    t = np.arange(n) * T
    pushes = np.full(n, 30.0)
    pushes[20] = 1.0  # contact lost for one tick
    fired = _feed(detector, pushes, np.full(n, 0.05), 0.05 + 0.0064 * t)
    assert fired.index(True) == 21 + math.ceil(detector.dwell_s * CONTROL_HZ)


@settings(deadline=None, max_examples=50)
@given(
    pushes=st.lists(st.floats(-50.0, 19.99), min_size=2, max_size=200),
    seed=st.integers(0, 2**32 - 1),
)
def test_the_detector_never_fires_below_its_force_threshold(pushes, seed):
    rng = np.random.default_rng(seed)
    n = len(pushes)
    depths = rng.uniform(0.0, 0.1, n)
    references = np.cumsum(rng.uniform(0.0, 1e-3, n))
    assert not any(_feed(sim.StallDetector(force_N=20.0), pushes, depths, references))


def test_a_guarded_wait_without_progress_is_a_stall_and_one_with_progress_is_not():
    # the guard holds the reference's clock, so the reference does not lead: the wait stands in
    n = 40
    pushes, references = np.full(n, 25.0), np.full(n, 0.05)
    stuck = np.full(n, 0.05)
    detector = sim.StallDetector()
    waits = [detector.update(k * T, 25.0, 0.05, 0.05, True) for k in range(n)]
    assert not any(waits[: int(0.25 * CONTROL_HZ)]) and all(waits[int(0.25 * CONTROL_HZ) + 1 :])
    assert not any(_feed(sim.StallDetector(), pushes, stuck, references))  # no wait, no lead
    moving = 0.05 + 0.05 * np.arange(n) * T  # 50 mm/s: the part goes in
    detector = sim.StallDetector()
    assert not any(detector.update(k * T, 25.0, d, 0.05, True) for k, d in enumerate(moving))
    # a wait that was not one throughout the dwell does not count
    detector = sim.StallDetector()
    flags = [k % 10 != 0 for k in range(n)]
    assert not any(detector.update(k * T, 25.0, 0.05, 0.05, f) for k, f in enumerate(flags))


def test_the_detector_refuses_bad_parameters():
    with pytest.raises(ValueError, match="dwell_s"):
        sim.StallDetector(dwell_s=0.0)
    with pytest.raises(ValueError, match="force_N"):
        sim.StallDetector(force_N=float("nan"))


# -- the held tracker and the tilt ------------------------------------------------------------
def _reference(window=(0.5, 1.5)):
    n = 250
    t = np.arange(n) * T
    pos = np.column_stack([np.full(n, 0.45), np.zeros(n), 0.1 - 0.01 * t])
    quat = np.tile(quaternion.from_matrix(TOOL_DOWN), (n, 1))
    return sim.ReferenceTrajectory.of((t, pos, quat), [(0.1, "close")], insertion_window_s=window)


def test_a_held_tracker_repeats_its_pose_and_presses_nothing():
    tracker = sim.TrajectoryTracker(_reference())
    for _ in range(5):
        tracker.act(None)
    tracker.held = True
    held = [tracker.act(None) for _ in range(30)]  # over the gripper event at 0.1 s
    assert all(np.array_equal(c.position_m, held[0].position_m) for c in held)
    assert all(c.gripper_closed is None for c in held) and tracker.scheduled_gripper() is None
    tracker.held = False
    moved = [tracker.act(None) for _ in range(10)]
    assert moved[-1].position_m[2] < held[0].position_m[2]
    assert any(c.gripper_closed for c in moved)  # the event falls due once the clock runs


def test_the_tilt_starts_at_zero_stays_within_its_amplitude_and_decays():
    search = sim.TiltSearch(_reference())
    a0 = search.amplitude_rad
    t = np.arange(0.0, 12.0, T)
    angles = np.array([search.tilt_angles_rad(v) for v in t])
    assert np.all(angles[0] == 0.0)
    tilt = np.hypot(angles[:, 0], angles[:, 1])
    assert np.max(tilt) <= a0 and np.max(np.abs(np.diff(tilt))) < a0 * 2 * T
    np.testing.assert_allclose(tilt, angles[:, 2], atol=1e-15)
    late = t >= 1.0 / search.frequency_hz
    np.testing.assert_allclose(tilt[late], a0 * np.exp(-t[late] / search.decay_s), rtol=1e-9)


def _pressed_ticks(controller, reference, push_N: float, max_ticks: int) -> int:
    """Feed ``controller`` ticks of a part pressing back along tool z until it is done."""
    from segdmp.sim._episode import Observation

    zeros = np.zeros(6)
    wrench = np.array([0.0, 0.0, push_N, 0.0, 0.0, 0.0])
    for tick in range(max_ticks):
        if controller.done():
            return tick
        position = reference.position_m[0]
        controller.act(
            Observation(
                tick * T, tick, zeros, zeros, position, TOOL_DOWN, np.eye(6), zeros, wrench, True
            )
        )
    return max_ticks


def test_a_guarded_search_ends_on_the_guards_wait_as_a_guarded_replay_does():
    # a stall the detector is not allowed to see (a 10 s dwell): the guard's wait ends it
    reference = _reference(window=(0.5, 1.9))
    guard = sim.InsertionGuard(max_wait_s=0.2)
    never = sim.StallDetector(dwell_s=10.0)
    search = sim.SpiralSearch(reference, centre_in_tool_m=np.zeros(3), detector=never, guard=guard)
    ticks = _pressed_ticks(search, reference, -30.0, 200)
    window_on = int(round((0.5 - sim.WINDOW_LEAD_S) * CONTROL_HZ))
    assert ticks <= window_on + round(0.2 * CONTROL_HZ) + 1
    notes = search.episode_notes()
    assert notes["state"] == "tracking" and notes["guard"] == "gave_up"
    unguarded = sim.SpiralSearch(reference, centre_in_tool_m=np.zeros(3), detector=never)
    assert _pressed_ticks(unguarded, reference, -30.0, 200) == 200
    assert "guard" not in unguarded.episode_notes()


def test_a_search_needs_an_insertion_window():
    with pytest.raises(ValueError, match="insertion window"):
        sim.SpiralSearch(_reference(window=None))
    # the registered factories track such a reference by position, as force control does
    for factory in (sim.spiral_search, sim.tilt_search):
        assert type(factory(_reference(window=None))) is sim.TrajectoryTracker
        assert isinstance(factory(_reference()), (sim.SpiralSearch, sim.TiltSearch))
    with pytest.raises(ValueError, match="amplitude_rad"):
        sim.TiltSearch(_reference(), amplitude_rad=math.radians(20.0))


def test_the_searches_are_listed_by_the_cli():
    listed = subprocess.run(
        [sys.executable, "-m", "segdmp", "replay", "--list-controllers"],
        capture_output=True,
        text=True,
    )
    assert listed.returncode == 0, listed.stderr
    assert {
        "spiral-search",
        "tilt-search",
        "force-control",
        "guarded-force-control",
        "guarded-spiral-search",
        "guarded-tilt-search",
    } <= set(listed.stdout.split())


# -- in the cell ------------------------------------------------------------------------------
OFFSET_M = (0.0, 0.0015, 0.0)
"""Sideways goal error (base y) at which the force-controlled replay of USB seed 0 stays on the
rim and presses on to the force limit (62 N); at 1.2 mm it still seats the plug."""


@pytest.fixture(scope="module")
def usb_demo():
    return sim.teach("usb", seed=0)


def _notes(outcome) -> dict:
    return outcome.recording.metadata["controller_notes"]


@pytest.mark.slow
def test_the_spiral_search_seats_the_plug_where_the_force_controlled_replay_fails(usb_demo):
    plain = sim.replay(usb_demo, goal_offset_m=OFFSET_M, controller="force-control")
    assert not plain.success and plain.failure in ("stuck_on_rim", "force_limit")
    searched = sim.replay(usb_demo, goal_offset_m=OFFSET_M, controller="spiral-search")
    notes = _notes(searched)
    assert searched.success, (searched.to_dict(), notes)
    assert searched.peak_force_N <= sim.PART_FORCE_LIMIT_N
    assert notes["state"] == "found" and notes["search_start_s"] < notes["search_end_s"]
    # the spiral took the part about the goal's error sideways
    assert 0.5 * OFFSET_M[1] <= np.hypot(*notes["shift_m"][:2]) <= 2 * OFFSET_M[1]
    assert searched.recording.metadata["controller"] == "spiral-search"
    # the spiral's motion is what finds the hole: one crawling out at 10 um/s does not, gives up
    # within its time limit, lifts the part clear of the rim and ends holding it
    crawl = functools.partial(sim.spiral_search, speed_m_per_s=1e-5, max_duration_s=10.0)
    stalled = sim.replay(usb_demo, goal_offset_m=OFFSET_M, controller=crawl)
    notes = _notes(stalled)
    assert notes["state"] == "gave_up" and notes["search_end_s"] - notes["search_start_s"] <= 10.1
    assert stalled.failure == "stuck_on_rim" and stalled.final_depth_m < -0.0005
    assert stalled.peak_force_N <= sim.PART_FORCE_LIMIT_N


@pytest.mark.slow
def test_the_tilt_search_leaves_a_good_replay_alone_and_gives_up_cleanly(usb_demo):
    at_goal = sim.replay(usb_demo, controller="tilt-search")
    assert at_goal.success and _notes(at_goal)["state"] == "tracking"
    # rocking about the tip cannot bridge a 1.5 mm sideways error: it searches, then lifts off
    off = sim.replay(usb_demo, goal_offset_m=OFFSET_M, controller="tilt-search")
    notes = _notes(off)
    assert notes["state"] == "gave_up" and notes["search_start_s"] is not None
    assert off.failure == "stuck_on_rim" and off.final_depth_m < -0.0005
    assert off.peak_force_N <= sim.PART_FORCE_LIMIT_N


@pytest.mark.slow
def test_a_guarded_tilt_search_frees_a_ring_that_wedged_at_the_bore_entry():
    # ring seed 4, taught and replayed in Bullet's own contact model: the guard keeps its replay
    # off the force limit, but the ring wedges just past the 1 mm chamfer, tilted in the grasp,
    # and the path waits; the wait without progress is the stall, and rocking the ring about its
    # lower face frees it
    demo = sim.teach(
        "ring", seed=4, contact_breaking_threshold_m=sim.BULLET_CONTACT_BREAKING_THRESHOLD_M
    )
    guarded = sim.replay(demo, controller="guarded-force-control")
    assert not guarded.success and guarded.failure != "force_limit", guarded.to_dict()
    searched = sim.replay(demo, controller="guarded-tilt-search")
    notes = _notes(searched)
    assert searched.success, (searched.to_dict(), notes)
    assert searched.peak_force_N <= sim.PART_FORCE_LIMIT_N
    assert notes["search"] == "tilt-search" and notes["state"] == "found"
    assert searched.recording.metadata["controller"] == "guarded-tilt-search"
