"""Force control in execution: the force limit, the stability bound, the compliance centre."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from segdmp import quaternion, sim
from segdmp.data import Demonstration
from segdmp.dmp import ForceCoupling
from segdmp.sim import _robot
from segdmp.sim._cell import _Q_GUESS, TOOL_DOWN
from segdmp.sim._episode import Observation
from segdmp.sim._monitors import OutcomeMonitor
from segdmp.sim._outcome import classify
from segdmp.sim._robot import CONTROL_HZ

INSERTIONS = ("usb", "usb-b", "pipe", "ring", "square-peg")


# -- the force limit --------------------------------------------------------------------------
class _FakePiece:
    insertion = True
    seat_depth_m = 0.012
    clearance_m = 0.00015
    chamfer_m = 0.0003
    insertion_symmetry_rad = np.pi


class _FakeCell:
    """What the monitor and the classifier read of a cell: a part pressed on the rim."""

    piece = _FakePiece()
    part, fixture = 1, 2
    holding = True

    def __init__(self) -> None:
        self.force_N = 0.0

    def contact_force_N(self, a, b) -> float:
        return self.force_N

    def robot_contact_force_N(self) -> float:
        return 0.0

    def part_in_fixture(self):
        return np.array([0.0, 0.0, -0.0002]), np.eye(3)


def _observation(tick: int, position_m=None, rotation=None, wrench=None) -> Observation:
    """Tick ``tick`` at rest at ``position_m`` (origin) and ``rotation`` (identity), the wrist
    reading ``wrench`` (zero), the gripper closed."""
    zeros = np.zeros(6)
    return Observation(
        tick / CONTROL_HZ,
        tick,
        zeros,
        zeros,
        np.zeros(3) if position_m is None else np.asarray(position_m, dtype=float),
        np.eye(3) if rotation is None else rotation,
        np.eye(6),
        zeros,
        zeros if wrench is None else np.asarray(wrench, dtype=float),
        True,
    )


def test_the_monitor_books_the_first_tick_above_the_force_limit():
    cell, monitor = _FakeCell(), OutcomeMonitor(protective_stop=True)
    forces = [10.0, 40.0, sim.PART_FORCE_LIMIT_N, sim.PART_FORCE_LIMIT_N + 5.0, 200.0]
    for tick, force in enumerate(forces):
        cell.force_N = force
        monitor.observe(cell, _observation(tick), None, tick)
        # at the limit is allowed; above it stops the cell
        assert monitor.stop_requested == (force > sim.PART_FORCE_LIMIT_N)
    assert monitor.force_limit == pytest.approx((3 / CONTROL_HZ, sim.PART_FORCE_LIMIT_N + 5.0))
    assert monitor.peak_force_N == 200.0


def test_a_teaching_monitor_never_books_the_force_limit():
    cell, monitor = _FakeCell(), OutcomeMonitor(protective_stop=False)
    cell.force_N = 500.0
    monitor.observe(cell, _observation(0), None, 0)
    assert monitor.force_limit is None and not monitor.stop_requested


def test_a_run_above_the_limit_fails_as_force_limit_with_its_time_and_force():
    cell = _FakeCell()
    outcome = classify(cell, False, 80.0, [], 3.0, force_limit=(1.25, 61.5))
    assert not outcome.success and outcome.failure == "force_limit"
    summary = outcome.to_dict()
    assert summary["force_limit_time_s"] == 1.25 and summary["force_limit_N"] == 61.5
    # the same state without the limit crossed is judged by the part's position
    below = classify(cell, False, 50.0, [], 3.0)
    assert below.failure == "stuck_on_rim" and below.force_limit_time_s is None
    assert "force_limit_N" not in below.to_dict()  # what teaching records is unchanged
    assert "force_limit" in sim.FAILURES


# -- the stability bound ----------------------------------------------------------------------
def _goal_joints(task: str) -> np.ndarray:
    piece = sim.workpiece(task)
    tcp = np.array([*piece.fixture_xy_m, piece.fixture_top_m])
    tcp[2] += piece.grasp_in_part_m[2] - piece.seat_depth_m
    return _robot.solve_ik(tcp, TOOL_DOWN, _Q_GUESS, iterations=100)


@pytest.mark.parametrize("task", INSERTIONS)
def test_the_arm_stiffness_at_each_goal_is_what_the_docstrings_state(task):
    translation, rotation = sim.tcp_stiffness(_goal_joints(task), sim.EXECUTION_GAINS)
    assert 45e3 <= translation[-1] <= 63e3, translation
    assert 850.0 <= rotation[0] and rotation[-1] <= 2000.0 + 1e-6, rotation


@pytest.mark.parametrize("task", INSERTIONS)
def test_the_default_gains_stay_under_the_loop_bound(task):
    alpha = 1.0 - np.exp(-2.0 * np.pi * sim.ForceControlled.CUTOFF_HZ / CONTROL_HZ)
    translation, rotation = sim.tcp_stiffness(_goal_joints(task), sim.EXECUTION_GAINS)
    gains = ForceCoupling()
    assert gains.gain_m_per_N * translation[-1] * alpha <= 0.5
    assert gains.gain_rad_per_Nm * rotation[-1] * alpha <= 0.5
    # the first default (20 Hz filter, 5e-5 m/N) put it over 1, and it rang (pipe seed 1)
    assert 5e-5 * translation[-1] * (1.0 - np.exp(-2.0 * np.pi * 20.0 / CONTROL_HZ)) > 1.0


# -- the compliance centre --------------------------------------------------------------------
def _controller(centre) -> sim.ForceControlled:
    t = np.arange(200) / CONTROL_HZ
    pos = np.tile([0.45, 0.0, 0.1], (200, 1))
    quat = np.tile(quaternion.from_matrix(TOOL_DOWN), (200, 1))
    reference = sim.ReferenceTrajectory.of((t, pos, quat))
    return sim.ForceControlled(sim.TrajectoryTracker(reference), ForceCoupling(), centre)


def _act(controller, wrench, ticks=100):
    for tick in range(ticks):
        command = controller.act(_observation(tick, [0.45, 0.0, 0.1], TOOL_DOWN, wrench))
    return command


def test_a_torque_about_the_centre_turns_the_part_about_its_tip():
    centre = np.array([0.0, 0.0, 0.036])
    command = _act(_controller(centre), [0, 0, 0, 0.5, 0, 0])
    # the wrench is read about the sensor; a pure torque is the same about any point
    tip_reference = np.array([0.45, 0.0, 0.1]) + TOOL_DOWN @ centre
    tip_command = command.position_m + command.rotation @ centre
    assert np.allclose(tip_command, tip_reference, atol=1e-12)
    angle = np.linalg.norm(quaternion.log(quaternion.from_matrix(command.rotation @ TOOL_DOWN.T)))
    # 100 ticks of a 2 Hz filter: 1 - exp(-2 pi 2 * 0.8) = 99.996 % of K_M * 0.5 N m
    assert angle == pytest.approx(ForceCoupling().gain_rad_per_Nm * 0.5, rel=1e-3)


def test_a_force_at_the_tip_moves_the_part_without_turning_it():
    centre = np.array([0.0, 0.0, 0.036])
    force = np.array([2.0, 0.0, 0.0])
    # the sensor reads the force's moment about its own origin, above the tip
    lever = centre + _robot.TCP_IN_SENSOR_M
    command = _act(_controller(centre), [*force, *np.cross(lever, force)])
    assert np.allclose(command.rotation, TOOL_DOWN, atol=1e-12)
    shift = command.position_m - [0.45, 0.0, 0.1]
    assert shift == pytest.approx(ForceCoupling().gain_m_per_N * TOOL_DOWN @ force, rel=1e-3)


def test_no_wrench_leaves_the_tracked_pose_bit_for_bit():
    command = _act(_controller(np.array([0.0, 0.0, 0.036])), np.zeros(6), ticks=5)
    assert np.array_equal(command.position_m, [0.45, 0.0, 0.1])
    assert np.array_equal(command.rotation, TOOL_DOWN)


def test_compliance_centre_is_the_part_tip_for_insertions_and_the_tcp_otherwise():
    for task in sim.TASKS:
        centre = sim.compliance_centre_in_tool(task)
        piece = sim.workpiece(task)
        expected = [0.0, 0.0, piece.grasp_in_part_m[2]] if piece.insertion else [0.0] * 3
        assert np.allclose(centre, expected)


# -- the loop's helpers -----------------------------------------------------------------------
def test_the_filter_factor_is_the_exact_first_order_discretisation():
    alpha = sim.filter_factor(2.0)
    assert alpha == pytest.approx(1.0 - np.exp(-2.0 * np.pi * 2.0 / CONTROL_HZ), rel=1e-15)
    # a unit step through y += alpha (u - y) reaches 1 - 1/e after one time constant
    y, ticks = 0.0, int(round(CONTROL_HZ / (2.0 * np.pi * 2.0)))
    for _ in range(ticks):
        y += alpha * (1.0 - y)
    assert y == pytest.approx(1.0 - np.exp(-1.0), abs=0.01)
    assert sim.filter_factor(20.0) > sim.filter_factor(2.0)
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="cutoff_hz"):
            sim.filter_factor(bad)


def test_the_loop_gain_takes_the_stiffest_axis_and_the_filter():
    stiffness = np.array([5e3, 6e4, 2e4])
    g = sim.force_loop_gain(8e-5, stiffness, cutoff_hz=2.0)
    assert g == pytest.approx(8e-5 * 6e4 * sim.filter_factor(2.0))
    assert sim.force_loop_gain(8e-5, stiffness) == g  # 2 Hz is the controller's default
    assert sim.force_loop_gain(8e-5, stiffness, cutoff_hz=20.0) > 6 * g


def test_the_cutoff_sets_how_fast_the_correction_follows_the_force():
    force = np.array([2.0, 0.0, 0.0])
    lever = _robot.TCP_IN_SENSOR_M  # centre at the TCP: the force's moment about the sensor
    wrench = [*force, *np.cross(lever, force)]
    for cutoff in (2.0, 20.0):
        controller = _controller(np.zeros(3))
        controller = sim.ForceControlled(
            controller.tracker, ForceCoupling(), np.zeros(3), cutoff_hz=cutoff
        )
        assert controller.cutoff_hz == cutoff
        shift = _act(controller, wrench, ticks=1).position_m - [0.45, 0.0, 0.1]
        expected = sim.filter_factor(cutoff) * ForceCoupling().gain_m_per_N * TOOL_DOWN @ force
        assert shift == pytest.approx(expected, rel=1e-9)
    with pytest.raises(ValueError, match="cutoff_hz"):
        sim.ForceControlled(controller.tracker, ForceCoupling(), None, cutoff_hz=100.0)


def test_force_controlled_passes_its_cutoff_on_and_defaults_to_2_hz():
    t = np.arange(50) / CONTROL_HZ
    quat = np.tile(quaternion.from_matrix(TOOL_DOWN), (50, 1))
    reference = sim.ReferenceTrajectory.of(
        (t, np.tile([0.45, 0.0, 0.1], (50, 1)), quat), insertion_window_s=(0.1, 0.3)
    )
    assert sim.force_controlled(reference).cutoff_hz == sim.ForceControlled.CUTOFF_HZ == 2.0
    assert sim.force_controlled(reference, cutoff_hz=20.0).cutoff_hz == 20.0


def _recording(force_N):
    n = len(force_N)
    return Demonstration(
        np.arange(n) / CONTROL_HZ,
        np.tile([0.45, 0.0, 0.1], (n, 1)),
        np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
        force_N=np.asarray(force_N, dtype=float),
    )


def test_ringing_is_the_rms_force_step_inside_the_window_only():
    n = 250
    force = np.zeros((n, 3))
    force[:, 2] = 10.0  # steady: no ringing
    force[125:, 0] = 3.0 * (-1.0) ** np.arange(n - 125)  # a two-tick oscillation from 1 s on
    recording = _recording(force)
    assert sim.force_ringing_N(recording, (0.0, 0.99)) == 0.0
    # every step inside [1.0, 1.99] s is 6 N
    assert sim.force_ringing_N(recording, (1.0, 1.99)) == pytest.approx(6.0, rel=1e-12)
    # the window is on the trajectory's clock: a replay starting at 5 s of its demonstration
    assert sim.force_ringing_N(recording, (6.0, 6.99), start_s=5.0) == pytest.approx(6.0)
    assert sim.force_ringing_N(recording, (50.0, 60.0)) == 0.0
    with pytest.raises(ValueError, match="force_N"):
        sim.force_ringing_N(dataclasses.replace(recording, force_N=None), (0.0, 1.0))


# -- the insertion guard: a clock that waits for the part ------------------------------------
_SPEEDS = st.floats(0.0, 1.0, allow_nan=False)
_FORCES = st.floats(-200.0, 200.0, allow_nan=False)


@given(speed=_SPEEDS, force=_FORCES, other=_FORCES)
def test_the_guard_caps_the_speed_and_slows_with_the_push(speed, force, other):
    guard = sim.InsertionGuard()
    rate = guard.clock_rate(speed, force)
    assert 0.0 <= rate <= 1.0
    assert rate * speed <= guard.max_speed_mps * (1.0 + 1e-12)
    if abs(force) >= guard.stop_force_N:
        assert rate == 0.0
    if abs(force) <= guard.slow_force_N and speed <= guard.max_speed_mps:
        assert rate == 1.0
    if abs(other) >= abs(force):
        assert guard.clock_rate(speed, other) <= rate


def test_the_guard_refuses_settings_that_cannot_work():
    with pytest.raises(ValueError, match="max_speed_mps"):
        sim.InsertionGuard(max_speed_mps=0.0)
    with pytest.raises(ValueError, match="stop_force_N"):
        sim.InsertionGuard(slow_force_N=30.0, stop_force_N=20.0)
    with pytest.raises(ValueError, match="force limit"):
        sim.InsertionGuard(stop_force_N=sim.PART_FORCE_LIMIT_N + 1.0)
    with pytest.raises(ValueError, match="finite"):
        sim.InsertionGuard(slow_force_N=float("nan"))
    with pytest.raises(TypeError, match="number"):
        sim.InsertionGuard(max_speed_mps="fast")
    with pytest.raises(ValueError, match="max_wait_s"):
        sim.InsertionGuard(max_wait_s=0.0)
    with pytest.raises(TypeError, match="InsertionGuard"):
        sim.ForceControlled(_controller(np.zeros(3)).tracker, ForceCoupling(), guard=0.02)


def _descent(n=100, speed_mps=0.01):
    t = np.arange(n) / CONTROL_HZ
    pos = np.column_stack([np.full(n, 0.45), np.zeros(n), 0.1 - speed_mps * t])
    quat = np.tile(quaternion.from_matrix(TOOL_DOWN), (n, 1))
    return sim.ReferenceTrajectory.of((t, pos, quat), [(0.2, "close")])


def test_a_tracker_at_half_rate_interpolates_and_takes_twice_as_long():
    reference = _descent()
    full, half = sim.TrajectoryTracker(reference), sim.TrajectoryTracker(reference)
    half.rate = 0.5
    on_grid = [full.act(None) for _ in range(40)]
    slowed = [half.act(None) for _ in range(80)]
    for k, command in enumerate(on_grid):
        assert np.array_equal(command.position_m, reference.position_m[k])  # bit for bit
        assert np.array_equal(slowed[2 * k].position_m, reference.position_m[k])
    midway = 0.5 * (reference.position_m[3] + reference.position_m[4])
    np.testing.assert_allclose(slowed[7].position_m, midway, rtol=0, atol=1e-15)
    assert half.clock_time_s == full.clock_time_s == reference.t_s[40]
    # the event at 0.2 s falls due at the same trajectory time, once
    full_presses = [k for k, c in enumerate(on_grid) if c.gripper_closed]
    half_presses = [k for k, c in enumerate(slowed) if c.gripper_closed]
    assert full_presses == [25] and half_presses == [50]
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        half.rate = 1.5


def _guarded(reference, push_N, ticks: int, guard=None):
    """A guarded controller fed ``ticks`` ticks of a push along tool z (N, or one per tick)."""
    controller = sim.ForceControlled(
        sim.TrajectoryTracker(reference),
        ForceCoupling(),
        np.zeros(3),
        guard=sim.InsertionGuard() if guard is None else guard,
    )
    pushes = np.broadcast_to(np.asarray(push_N, dtype=np.float64), (ticks,))
    commands = []
    for tick in range(ticks):
        wrench = [0.0, 0.0, pushes[tick], 0.0, 0.0, 0.0]
        commands.append(
            controller.act(_observation(tick, reference.position_m[0], TOOL_DOWN, wrench))
        )
    return controller, commands


def test_the_guard_stops_the_clock_while_the_part_pushes_back():
    reference = _descent()
    stopped, _ = _guarded(reference, -30.0, 50)
    assert stopped.tracker.clock_time_s == reference.t_s[0]
    # a push between the thresholds: the clock runs at the interpolated rate
    guard = sim.InsertionGuard()
    slowed, _ = _guarded(reference, -17.5, 40)
    assert slowed.tracker.clock_time_s == pytest.approx(40 * 0.5 / CONTROL_HZ)
    free, _ = _guarded(reference, 0.0, 40)
    assert free.tracker.clock_time_s == pytest.approx(40 / CONTROL_HZ)
    # a plunge faster than the cap is followed at the cap
    plunge = _descent(speed_mps=0.1)
    capped, _ = _guarded(plunge, 0.0, 40)
    expected = 40 * guard.max_speed_mps / 0.1 / CONTROL_HZ
    assert capped.tracker.clock_time_s == pytest.approx(expected)


def test_a_wait_as_long_as_max_wait_gives_the_insertion_up():
    reference = _descent(n=2000)
    guard = sim.InsertionGuard(max_wait_s=0.2)  # 25 ticks
    waited, _ = _guarded(reference, -30.0, 24, guard)
    assert not waited.done()
    assert waited.episode_notes() == {"guard": "finished", "longest_wait_s": 24 / CONTROL_HZ}
    given_up, _ = _guarded(reference, -30.0, 25, guard)
    assert given_up.done() and given_up.gave_up
    assert given_up.episode_notes() == {"guard": "gave_up", "longest_wait_s": 0.2}
    # waits broken by a free tick do not add up; without a limit the wait goes on
    broken = np.where(np.arange(60) % 20 == 19, 0.0, -30.0)
    interrupted, _ = _guarded(reference, broken, 60, guard)
    assert not interrupted.done()
    assert interrupted.episode_notes()["longest_wait_s"] == 19 / CONTROL_HZ
    endless, _ = _guarded(reference, -30.0, 500, sim.InsertionGuard(max_wait_s=None))
    assert not endless.done() and endless.episode_notes()["longest_wait_s"] == 4.0
    # without a guard there is nothing to note
    assert _controller(np.zeros(3)).episode_notes() is None


def test_outside_its_window_the_guard_leaves_the_clock_alone():
    reference = _descent()
    controller = sim.ForceControlled(
        sim.TrajectoryTracker(reference),
        ForceCoupling(start_s=10.0),
        np.zeros(3),
        guard=sim.InsertionGuard(),
    )
    for tick in range(20):
        wrench = [0.0, 0.0, -50.0, 0.0, 0.0, 0.0]
        controller.act(_observation(tick, reference.position_m[0], TOOL_DOWN, wrench))
    assert controller.tracker.clock_time_s == pytest.approx(20 / CONTROL_HZ)


@pytest.fixture(scope="module")
def pipe_seed_3() -> Demonstration:
    # taught in Bullet's own cell, where this teaching recorded a plunge and its replays jam
    return sim.teach(
        "pipe", seed=3, contact_breaking_threshold_m=sim.BULLET_CONTACT_BREAKING_THRESHOLD_M
    )


@pytest.mark.slow
def test_the_guard_keeps_a_replay_that_meets_a_recorded_plunge_off_the_force_limit(pipe_seed_3):
    # pipe seed 3: the part stuck on the rim at 35 N in the teaching, then gave way, and the
    # recorded path plunges at over 100 mm/s; eq. 13 alone follows the plunge into a part that
    # has not given way and the cell stops at the force limit
    demo = pipe_seed_3
    start, end = sim.insertion_window_of(demo)
    inside = (demo.t_s >= start) & (demo.t_s <= end)
    step_mps = np.linalg.norm(np.diff(demo.position_m[inside], axis=0), axis=1) * CONTROL_HZ
    assert step_mps.max() > 0.1
    plain = sim.replay(demo, controller="force-control")
    guarded = sim.replay(demo, controller="guarded-force-control")
    assert plain.failure == "force_limit", plain.to_dict()
    assert guarded.failure != "force_limit", guarded.to_dict()
    assert guarded.peak_force_N < sim.PART_FORCE_LIMIT_N
    assert guarded.recording.metadata["controller"] == "guarded-force-control"
    assert guarded.recording.metadata["guard"] == dataclasses.asdict(sim.InsertionGuard())
    assert "guard" not in plain.recording.metadata
    # the part does not move under the stop force: the guard gives up after max_wait_s
    notes = guarded.recording.metadata["controller_notes"]
    assert notes == {"guard": "gave_up", "longest_wait_s": sim.InsertionGuard().max_wait_s}


@pytest.mark.slow
def test_contacts_that_let_go_seat_the_pipe_that_bullets_threshold_holds(pipe_seed_3):
    # The same replay with a contact breaking threshold below the parts' features: the point
    # Bullet kept from the chamfer no longer holds the pipe at the bore's entry.
    cell = sim.CellConfig.from_metadata(pipe_seed_3.metadata).replace(
        gains=sim.EXECUTION_GAINS, seed=0
    )
    assert cell.contact_breaking_threshold_m == sim.BULLET_CONTACT_BREAKING_THRESHOLD_M
    held = sim.replay(pipe_seed_3, config=cell, controller="guarded-force-control")
    let_go = sim.replay(
        pipe_seed_3,
        config=cell.replace(contact_breaking_threshold_m=sim.CONTACT_BREAKING_THRESHOLD_M),
        controller="guarded-force-control",
    )
    assert held.failure == "jammed" and held.final_depth_m < 0.002, held.to_dict()
    assert held.peak_force_N > 40.0
    assert let_go.success and let_go.peak_force_N < 10.0, let_go.to_dict()
    recorded = sim.CellConfig.from_metadata(let_go.recording.metadata)
    assert recorded.contact_breaking_threshold_m == sim.CONTACT_BREAKING_THRESHOLD_M


@pytest.mark.parametrize(
    "name", ["guarded-force-control", "spiral-search", "tilt-search", sim.REPLAY_CONTROLLER]
)
def test_a_force_controlled_controller_refuses_force_control_off(name):
    t = np.arange(50) / CONTROL_HZ
    pos = np.tile([0.45, 0.15, 0.1], (50, 1))
    quat = np.tile(quaternion.from_matrix(TOOL_DOWN), (50, 1))
    with pytest.raises(ValueError, match="force_control=False"):
        sim.execute(
            (t, pos, quat),
            task="usb",
            force_control=False,
            controller=name,
            insertion_window_s=(0.1, 0.3),
        )
    assert name in sim.CONTROLLERS


def test_past_the_last_pose_the_guard_lets_the_settle_run_out():
    # a window that lasts beyond the path: a part pressed at the end cannot hold the episode
    reference = _descent(n=20)
    controller = sim.ForceControlled(
        sim.TrajectoryTracker(reference), ForceCoupling(), np.zeros(3), guard=sim.InsertionGuard()
    )
    ticks = 0
    while not controller.done() and ticks < 10_000:
        wrench = [0.0, 0.0, -50.0 if ticks >= 30 else 0.0, 0.0, 0.0, 0.0]
        controller.act(_observation(ticks, reference.position_m[-1], TOOL_DOWN, wrench))
        ticks += 1
    assert controller.done()
    assert ticks == len(reference.t_s) + int(round(reference.settle_s * CONTROL_HZ))
