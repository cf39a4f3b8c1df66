"""Tests of segdmp.dmp: position, orientation and Cartesian primitives, learning, generalisation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp import quaternion as quat
from segdmp.dmp import (
    DMP,
    CartesianDMP,
    DMPInputError,
    IjspeertDMP,
    QuaternionDMP,
    Settings,
    orientation_error,
    pick_and_place,
)

_settings = settings(deadline=None, max_examples=15)


@pytest.fixture(scope="module")
def demo():
    return pick_and_place(yaw_deg=90.0)


@pytest.fixture(scope="module")
def cartesian(demo):
    return CartesianDMP.fit(demo.t_s, demo.positions_m, demo.quaternions_wxyz)


def _rmse_mm(a, b):
    return 1e3 * float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


def _minimum_jerk_demo(duration_s, delta, n=None):
    n = n or int(round(duration_s * 125)) + 1
    t = np.linspace(0.0, duration_s, n)
    s = t / duration_s
    shape = s**3 * (10 - 15 * s + 6 * s * s)
    bump = np.sin(np.pi * s) ** 2  # a detour, so the forcing term has work to do
    y = np.outer(shape, delta) + 0.03 * np.outer(bump, [1.0, -0.5, 0.2])
    return t, y


# -- reproduction --------------------------------------------------------------------------
def test_reproduces_the_benchmark_trajectory(demo, cartesian):
    result = cartesian.rollout()
    np.testing.assert_array_equal(result.t, demo.t_s)  # same time base as the demonstration
    assert _rmse_mm(result.positions, demo.positions_m) <= 0.2
    angle = quat.angle_between(result.quaternions, demo.quaternions_wxyz)
    assert np.rad2deg(np.sqrt(np.mean(angle**2))) <= 0.1
    assert np.max(np.abs(np.linalg.norm(result.quaternions, axis=1) - 1.0)) < 1e-9


def test_integration_error_is_far_below_the_target(demo, cartesian):
    fine = Settings(max_step_s=0.0002)
    from segdmp.dmp._system import SegmentedSystem

    fine_system = SegmentedSystem(
        fine,
        cartesian.system.durations_s,
        cartesian.system.start,
        cartesian.system.goals,
        cartesian.system.weights,
    )
    reference = CartesianDMP(fine_system, cartesian.demo_t_s, None, start_wxyz=cartesian.start_wxyz)
    coarse = cartesian.rollout().positions
    substepped = reference.rollout().positions
    assert np.max(np.linalg.norm(coarse - substepped, axis=1)) < 1e-5  # < 0.01 mm


def test_delta_rule_and_least_squares_agree(demo):
    t, p = demo.t_s, demo.positions_m
    lstsq = DMP.fit(t, p, method="lstsq").rollout().y
    delta = DMP.fit(t, p, method="delta").rollout().y
    assert _rmse_mm(lstsq, p) < 0.1
    assert _rmse_mm(delta, p) < 0.2
    assert _rmse_mm(delta, lstsq) < 0.25


def test_delta_rule_converges_with_more_iterations(demo):
    t, p = demo.t_s, demo.positions_m
    errors = [
        _rmse_mm(DMP.fit(t, p, method="delta", iterations=n).rollout().y, p) for n in (1, 2, 3, 5)
    ]
    assert errors == sorted(errors, reverse=True)
    assert errors[0] > 5.0 > 0.2 > errors[-1]


def test_velocities_are_the_derivative_of_positions(cartesian):
    result = cartesian.rollout()
    numeric = np.gradient(result.positions, result.t, axis=0)
    assert np.max(np.abs(numeric - result.velocities)[5:-5]) < 2e-3
    # Central difference of the orientation: log(q_{k+1} q_{k-1}^-1) / (2 dt).
    q = result.quaternions
    dt = result.t[1] - result.t[0]
    numeric_w = quat.log(quat.multiply(q[2:], quat.conjugate(q[:-2]))) / (2 * dt)
    assert np.max(np.abs(numeric_w - result.angular_velocities[1:-1])[5:-5]) < 2e-3


def test_rollout_on_another_time_base_and_tau(cartesian):
    t_fine = np.linspace(0.0, 12.0, 6001)
    fine = cartesian.rollout(t_s=t_fine)
    coarse = cartesian.rollout()
    np.testing.assert_allclose(fine.positions[::4], coarse.positions, atol=1e-5)
    slow = cartesian.rollout(tau=2.0)
    assert slow.t[-1] == pytest.approx(24.0)
    # tau = 2 is the same path, twice as slow: y_tau(t) = y(t / tau).
    np.testing.assert_allclose(slow.positions[::2], coarse.positions, atol=2e-5)
    np.testing.assert_allclose(slow.velocities[::2], coarse.velocities / 2.0, atol=2e-5)


# -- reaching the goal ---------------------------------------------------------------------
@_settings
@given(
    duration=st.floats(0.5, 6.0),
    delta=st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3),
    new_goal=st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3),
)
def test_position_reaches_random_goals(duration, delta, new_goal):
    t, y = _minimum_jerk_demo(duration, np.array(delta))
    dmp = DMP.fit(t, y, n_kernels=20)
    # The reference holds the goal after T; forcing decays around T + t_delay; let it settle.
    t_long = np.linspace(0.0, duration + 1.5, 400)
    end = dmp.rollout(t_s=t_long, goal=new_goal).y[-1]
    assert np.linalg.norm(end - np.asarray(new_goal)) < 1e-3


@_settings
@given(
    duration=st.floats(0.5, 6.0),
    axis=st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
        lambda a: np.linalg.norm(a) > 0.1
    ),
    angle=st.floats(-2.5, 2.5),
    goal_angle=st.floats(-2.5, 2.5),
)
def test_orientation_reaches_random_goals(duration, axis, angle, goal_angle):
    t = np.linspace(0.0, duration, int(duration * 125) + 1)
    s = t / duration
    q = quat.from_axis_angle(axis, angle * s**3 * (10 - 15 * s + 6 * s * s))
    dmp = QuaternionDMP.fit(t, q, n_kernels=20)
    goal = quat.from_axis_angle([0.2, 1.0, 0.3], goal_angle)
    result = dmp.rollout(t_s=np.linspace(0.0, duration + 1.5, 400), goal=goal)
    assert np.rad2deg(quat.angle_between(result.quaternions[-1], goal)) < 0.1
    assert np.max(np.abs(np.linalg.norm(result.quaternions, axis=1) - 1.0)) < 1e-9


# -- invariances ---------------------------------------------------------------------------
@_settings
@given(offset=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3))
def test_translating_start_and_goal_translates_the_rollout(offset):
    t, y = _minimum_jerk_demo(2.0, np.array([0.2, 0.1, -0.1]))
    dmp = DMP.fit(t, y, n_kernels=20)
    d = np.asarray(offset)
    base = dmp.rollout().y
    moved = dmp.rollout(start=dmp.start + d, goal=dmp.goal + d).y
    assert np.max(np.abs(moved - (base + d))) < 1e-9
    np.testing.assert_allclose(dmp.translated(d).rollout().y, base + d, rtol=0, atol=1e-9)


@_settings
@given(
    axis=st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
        lambda a: np.linalg.norm(a) > 0.1
    ),
    angle=st.floats(-3.1, 3.1),
    centre=st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3),
)
def test_rigid_rotation_rotates_the_rollout(cartesian, axis, angle, centre):
    q_r = quat.from_axis_angle(axis, angle)
    matrix = quat.to_matrix(q_r)
    c = np.asarray(centre)
    base = cartesian.rollout()
    turned = cartesian.rotated(q_r, centre_m=c).rollout()
    expected = c + (base.positions - c) @ matrix.T
    assert np.max(np.abs(turned.positions - expected)) < 1e-9
    expected_q = quat.multiply(q_r, base.quaternions)
    assert np.max(quat.angle_between(turned.quaternions, expected_q)) < 1e-9
    np.testing.assert_allclose(turned.velocities, base.velocities @ matrix.T, atol=1e-9)
    # The position-only DMP rotates the same way.
    dmp = cartesian.position
    np.testing.assert_allclose(dmp.rotated(q_r, centre=c).rollout().y, expected, rtol=0, atol=1e-9)


def test_orientation_error_matches_the_chart_for_a_shared_axis():
    r = quat.from_axis_angle([0, 0, 1], 0.7)
    q = quat.from_axis_angle([0, 0, 1], 0.2)
    np.testing.assert_allclose(orientation_error(r, q), [0, 0, 0.5], atol=1e-12)
    # And q * exp(e) ... turning q by the error gives r.
    np.testing.assert_allclose(quat.multiply(quat.exp(orientation_error(r, q)), q), r, atol=1e-12)


# -- Kulvicius vs Ijspeert -----------------------------------------------------------------
def test_ijspeert_does_not_divide_by_a_zero_amplitude(demo):
    ijspeert = IjspeertDMP.fit(demo.t_s, demo.positions_m)
    assert np.all(np.isfinite(ijspeert.weights))
    assert ijspeert.scale_dims.tolist() == [True, True, False]  # start z == goal z
    result = ijspeert.rollout()
    assert _rmse_mm(result.y, demo.positions_m) < 5.0
    moved = ijspeert.rollout(goal=demo.positions_m[-1] + [0.0, 0.0, 0.05]).y
    assert np.all(np.isfinite(moved))


def test_kulvicius_slides_less_than_ijspeert_in_the_pause(demo):
    pause = demo.t_s <= 2.0
    t, p = demo.t_s, demo.positions_m
    kulvicius = DMP.fit(t, p).rollout(goal=p[-1] + [0, 0, 0.05]).y
    ijspeert = IjspeertDMP.fit(t, p).rollout(goal=p[-1] + [0, 0, 0.05]).y
    slide_k = np.max(np.linalg.norm(kulvicius[pause] - p[0], axis=1))
    slide_i = np.max(np.linalg.norm(ijspeert[pause] - p[0], axis=1))
    assert slide_k < 0.5 * slide_i


# -- input validation ----------------------------------------------------------------------
def test_bad_input_gets_a_clear_error(demo):
    t, p, q = demo.t_s, demo.positions_m, demo.quaternions_wxyz
    with pytest.raises(DMPInputError, match="duplicate"):
        DMP.fit(np.r_[t[:3], t[2:]], np.r_[p[:3], p[2:]])
    with pytest.raises(DMPInputError, match="unsorted"):
        DMP.fit(t[::-1], p)
    bad = p.copy()
    bad[7, 1] = np.nan
    with pytest.raises(DMPInputError, match=r"NaN or inf at index \(7, 1\)"):
        DMP.fit(t, bad)
    with pytest.raises(DMPInputError, match="shape"):
        DMP.fit(t, p[:-1])
    with pytest.raises(DMPInputError, match="not a unit quaternion"):
        CartesianDMP.fit(t, p, q * 1.01)
    with pytest.raises(DMPInputError, match="millimetres"):
        CartesianDMP.fit(t, p * 1000.0, q)
    with pytest.raises(ValueError, match="method"):
        DMP.fit(t, p, method="lwr")
    dmp = DMP.fit(t, p, n_kernels=10)
    with pytest.raises(DMPInputError, match="goal"):
        dmp.rollout(goal=[1.0, 2.0])
    with pytest.raises(ValueError, match="tau"):
        dmp.rollout(tau=0.0)
    with pytest.raises(ValueError, match="n_kernels"):
        DMP.fit(t, p, n_kernels=1)


def test_sign_flipped_input_gives_the_same_primitive(demo):
    t, p, q = demo.t_s, demo.positions_m, demo.quaternions_wxyz
    flipped = q * np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)[:, None]
    a = CartesianDMP.fit(t, p, q, n_kernels=20).rollout()
    b = CartesianDMP.fit(t, p, flipped, n_kernels=20).rollout()
    assert np.max(quat.angle_between(a.quaternions, b.quaternions)) < 1e-9


def test_results_are_frozen(cartesian):
    with pytest.raises(ValueError):
        cartesian.system.weights[0, 0] = 1.0
    with pytest.raises(ValueError):
        cartesian.demo_values[0, 0] = 1.0
    result = cartesian.rollout()
    with pytest.raises(ValueError):
        result.positions[0, 0] = 1.0
    with pytest.raises(AttributeError):
        result.t = None


def test_angular_velocity_for_a_rotation_about_a_moving_axis():
    t = np.linspace(0.0, 3.0, 376)
    s = t / 3.0
    shape = s**3 * (10 - 15 * s + 6 * s * s)
    # Yaw then pitch at the same time: the rotation axis turns during the motion.
    q = quat.multiply(
        quat.from_axis_angle([0, 0, 1], 1.2 * shape), quat.from_axis_angle([0, 1, 0], 0.8 * shape)
    )
    result = QuaternionDMP.fit(t, q, n_kernels=30).rollout()
    assert np.rad2deg(np.max(quat.angle_between(result.quaternions, q))) < 0.1
    dt = t[1] - t[0]
    qr = result.quaternions
    numeric = quat.log(quat.multiply(qr[2:], quat.conjugate(qr[:-2]))) / (2 * dt)
    assert np.max(np.abs(numeric - result.angular_velocities[1:-1])) < 1e-3


def test_components_show_the_ramp_and_the_clock(demo):
    dmp = DMP.fit(demo.t_s, demo.positions_m, n_kernels=20)
    parts = dmp.components(demo.t_s)
    reference = parts["reference"]
    np.testing.assert_allclose(reference[0], dmp.start)
    np.testing.assert_allclose(reference[-1], dmp.goal)
    middle = np.searchsorted(demo.t_s, 6.0)
    np.testing.assert_allclose(reference[middle], 0.5 * (dmp.start + dmp.goal), atol=1e-12)
    np.testing.assert_allclose(np.sum(parts["kernels"], axis=1), 1.0)
    assert parts["canonical"][0] == pytest.approx(1.0) and parts["canonical"][-1] > 0.99
    # The forcing term and the reference drive the rollout: K (r - y) + f - D y' = y''.
    result = dmp.rollout()
    acceleration = np.gradient(result.velocities, demo.t_s, axis=0)
    k, d = dmp.settings.spring.stiffness, dmp.settings.spring.damping
    model = k * (reference - result.y) - d * result.velocities + parts["forcing"]
    assert np.max(np.abs(model - acceleration)[3:-3]) < 0.05 * np.max(np.abs(acceleration))


def test_new_start_orientation_and_pose(cartesian):
    q_start = quat.multiply(quat.from_axis_angle([1, 0, 0], 0.3), cartesian.start[3:])
    start = np.r_[cartesian.start[:3] + [0.02, 0.0, 0.0], q_start]
    result = cartesian.rollout(t_s=np.linspace(0.0, 13.5, 1200), start=start)
    np.testing.assert_allclose(result.positions[0], start[:3], atol=1e-12)
    assert quat.angle_between(result.quaternions[0], q_start) < 1e-12
    assert np.linalg.norm(result.positions[-1] - cartesian.goal[:3]) < 1e-3
    assert np.rad2deg(quat.angle_between(result.quaternions[-1], cartesian.goal[3:])) < 0.1


def test_rollout_times_need_not_start_at_zero(cartesian):
    base = cartesian.rollout()
    shifted = cartesian.rollout(t_s=base.t + 100.0)
    np.testing.assert_allclose(shifted.positions, base.positions, atol=1e-12)
    np.testing.assert_array_equal(shifted.t, base.t + 100.0)


def test_orientation_beyond_a_half_turn():
    # 270 degrees about z: the tangent-space coordinates must run on past pi, not wrap.
    t = np.linspace(0.0, 4.0, 501)
    s = t / 4.0
    q = quat.from_axis_angle([0, 0, 1], np.deg2rad(270.0) * s**3 * (10 - 15 * s + 6 * s * s))
    result = QuaternionDMP.fit(t, q, n_kernels=30).rollout()
    assert np.rad2deg(np.max(quat.angle_between(result.quaternions, q))) < 0.1
    assert np.all(np.sum(result.quaternions[1:] * result.quaternions[:-1], axis=1) > 0)
