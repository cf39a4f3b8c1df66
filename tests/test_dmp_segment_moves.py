"""Tests of rigid segment moves of a joined primitive (``translated`` / ``rotated`` with
``segment=``): the moved segment exact, its neighbours blending close to the original."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp import quaternion as quat
from segdmp.dmp import CartesianDMP, join
from segdmp.dmp._moves import apply_moves, position_turns

_RATE_HZ = 125.0
_APPROACH, _INSERTION, _RETREAT = 0, 1, 2


def _minimum_jerk(t, t0, t1):
    u = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return u**3 * (10.0 - 15.0 * u + 6.0 * u * u)


@pytest.fixture(scope="module")
def task():
    """A USB-like task: a 0.36 m, mostly horizontal approach that is still moving (at about
    37 mm/s) when it hands over to a 5 cm insertion, then a retreat; the tool yaws 30 degrees on
    the way. Returns the times and the joined primitive of the three segments."""
    t = np.arange(0.0, 7.0 + 1e-9, 1.0 / _RATE_HZ)
    start_xy, hole_xy = np.array([0.35, -0.20]), np.array([0.45, 0.15])
    xy = start_xy + _minimum_jerk(t, 0.0, 3.4)[:, None] * (hole_xy - start_xy)
    z = 0.09 - 0.05 * _minimum_jerk(t, 2.6, 5.0) + 0.2 * _minimum_jerk(t, 5.0, 7.0)
    positions = np.column_stack([xy, z])
    down = quat.from_axis_angle([1.0, 0.0, 0.0], np.pi)
    yaw = np.deg2rad(30.0) * _minimum_jerk(t, 0.0, 3.4)
    quaternions = quat.multiply(quat.exp(np.outer(yaw, [0.0, 0.0, 1.0])), down)
    bounds = np.searchsorted(t, [0.0, 3.0, 5.0, t[-1]])
    pieces = [
        CartesianDMP.fit(t[a : b + 1], positions[a : b + 1], quaternions[a : b + 1])
        for a, b in zip(bounds[:-1], bounds[1:], strict=True)
    ]
    return t, join(pieces)


def _segment_mask(primitive, t, j):
    bounds = np.concatenate([[0.0], np.cumsum(primitive.durations_s)])
    return (t >= bounds[j] - 1e-9) & (t <= bounds[j + 1] + 1e-9)


def _yaw(deg):
    return quat.from_axis_angle([0.0, 0.0, 1.0], np.deg2rad(deg))


def _moved_insertion(primitive, yaw_deg, offset_m):
    """The insertion translated by ``offset_m`` and turned about the vertical through its (moved)
    goal, as ``TaskPrimitive.generalized`` does."""
    offset = np.asarray(offset_m, dtype=float)
    centre = primitive.goals[_INSERTION, :3] + offset
    moved = primitive.translated(offset, segment=_INSERTION)
    return moved.rotated(_yaw(yaw_deg), segment=_INSERTION, centre_m=centre), centre


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (0.01, 0.0, 0.0)])
def test_a_rotated_insertion_does_not_swing_the_approach_out(task, offset):
    # The regression: the approach used to be turned about the hole axis with the blend
    # weight, swinging points 0.36 m from the axis out by ~20 mm for a 10 degree turn.
    t, primitive = task
    moved, centre = _moved_insertion(primitive, 10.0, offset)
    base, run = primitive.rollout(), moved.rollout()
    junction_shift = np.linalg.norm(moved.goals[_APPROACH, :3] - primitive.goals[_APPROACH, :3])
    approach = _segment_mask(primitive, t, _APPROACH)
    deviation = np.linalg.norm(run.positions[approach] - base.positions[approach], axis=1)
    assert deviation.max() <= junction_shift + 1e-3
    # The insertion itself: rigidly turned about the centre, orientations by the same turn.
    inside = _segment_mask(primitive, t, _INSERTION)
    matrix = quat.to_matrix(_yaw(10.0))
    expected = centre + (base.positions[inside] + offset - centre) @ matrix.T
    np.testing.assert_allclose(run.positions[inside], expected, rtol=0, atol=1e-9)
    expected_q = quat.multiply(_yaw(10.0), base.quaternions[inside])
    assert np.max(quat.angle_between(run.quaternions[inside], expected_q)) < 1e-9
    assert np.max(np.abs(np.linalg.norm(run.quaternions, axis=1) - 1.0)) < 1e-9
    # The retreat blends back to where the task ended.
    np.testing.assert_allclose(run.positions[-1], base.positions[-1], rtol=0, atol=1e-12)


def test_the_blend_keeps_velocity_and_acceleration_continuous(task):
    t, primitive = task
    moved, _ = _moved_insertion(primitive, 10.0, (0.01, -0.005, 0.0))
    run, base = moved.rollout(), primitive.rollout()
    # The reported velocities are the derivative of the positions (no jump at a junction).
    numeric = np.gradient(run.positions, t, axis=0)
    assert np.max(np.abs(numeric - run.velocities)[2:-2]) < 1e-3
    numeric_w = quat.log(
        quat.multiply(run.quaternions[2:], quat.conjugate(run.quaternions[:-2]))
    ) / (2.0 / _RATE_HZ)
    assert np.max(np.abs(numeric_w - run.angular_velocities[1:-1])) < 1e-3
    # Turning the approach's heading costs little acceleration: no spike at the junction.
    acceleration = np.linalg.norm(np.gradient(run.velocities, t, axis=0), axis=1)
    base_acceleration = np.linalg.norm(np.gradient(base.velocities, t, axis=0), axis=1)
    assert acceleration[2:-2].max() < base_acceleration[2:-2].max() + 0.05


@settings(deadline=None, max_examples=12)
@given(
    yaw_deg=st.floats(-20.0, 20.0, allow_nan=False),
    offset=st.tuples(*[st.floats(-0.02, 0.02, allow_nan=False)] * 3),
)
def test_neighbours_stay_near_the_original_for_any_turn(task, yaw_deg, offset):
    t, primitive = task
    moved, _ = _moved_insertion(primitive, yaw_deg, offset)
    base, run = primitive.rollout(), moved.rollout()
    # Beyond the junction's displacement, only the heading turn near the junction: 0.1 mm
    # per degree at this junction speed.
    allowance = 1e-4 * abs(yaw_deg) + 1e-6
    for segment, end in ((_APPROACH, _APPROACH), (_RETREAT, _INSERTION)):
        shift = np.linalg.norm(moved.goals[end, :3] - primitive.goals[end, :3])
        mask = _segment_mask(primitive, t, segment)
        deviation = np.linalg.norm(run.positions[mask] - base.positions[mask], axis=1)
        assert deviation.max() <= shift + allowance


@settings(deadline=None, max_examples=8)
@given(
    angle=st.floats(-np.pi, np.pi, allow_nan=False),
    offset=st.tuples(*[st.floats(-0.1, 0.1, allow_nan=False)] * 3),
)
def test_moving_a_moved_primitive_as_a_whole_moves_its_rollout(task, angle, offset):
    t, primitive = task
    moved, _ = _moved_insertion(primitive, 10.0, (0.01, 0.0, 0.0))
    run = moved.rollout()
    np.testing.assert_allclose(
        moved.translated(np.array(offset)).rollout().positions,
        run.positions + np.array(offset),
        rtol=0,
        atol=1e-9,
    )
    q_r = quat.from_axis_angle([0.2, -0.3, 1.0], angle)
    centre = np.array([0.4, 0.0, 0.05])
    turned = moved.rotated(q_r, centre_m=centre).rollout()
    expected = centre + (run.positions - centre) @ quat.to_matrix(q_r).T
    np.testing.assert_allclose(turned.positions, expected, rtol=0, atol=1e-9)
    expected_q = quat.multiply(q_r, run.quaternions)
    assert np.max(quat.angle_between(turned.quaternions, expected_q)) < 1e-9


def test_position_turns_are_the_rotation_of_the_position_map(task):
    # The runner turns coupling accelerations back with this rotation; it must be the
    # linear part of the blended position map (here checked by finite differences).
    t, primitive = task
    moved, _ = _moved_insertion(primitive, 15.0, (0.01, 0.0, 0.0))
    phase = np.array([0.5, 2.9, 2.95, 3.5, 5.05, 6.0])
    durations = primitive.system.durations_s
    point = np.tile([0.4, 0.0, 0.06], (phase.size, 1))
    rate = np.ones_like(phase)
    zero = np.zeros_like(point)
    y0, _, _, _ = apply_moves(moved.moves, phase, rate, durations, point, zero)
    turns = quat.to_matrix(position_turns(moved.moves, phase, durations))
    h = 1e-6
    for axis in range(3):
        yh, _, _, _ = apply_moves(
            moved.moves, phase, rate, durations, point + h * np.eye(3)[axis], zero
        )
        np.testing.assert_allclose((yh - y0) / h, turns[:, :, axis], rtol=0, atol=1e-6)
