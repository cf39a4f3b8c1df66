"""Tests of stepping primitives (``Runner.step``) and the coupling terms (eqs. 13-14, obstacles)."""

from __future__ import annotations

import numpy as np
import pytest

from segdmp import quaternion as quat
from segdmp.dmp import (
    DMP,
    CartesianDMP,
    ForceCoupling,
    ObstacleField,
    ObstacleGradientField,
    Runner,
    minimum_clearance,
    pick_and_place,
)


@pytest.fixture(scope="module")
def demo():
    return pick_and_place(yaw_deg=90.0)


@pytest.fixture(scope="module")
def cartesian(demo):
    return CartesianDMP.fit(demo.t_s, demo.positions_m, demo.quaternions_wxyz, n_kernels=30)


def test_stepping_reproduces_the_rollout(demo, cartesian):
    rollout = cartesian.rollout()
    runner = cartesian.runner()
    dt = demo.t_s[1] - demo.t_s[0]
    points = [runner.step(dt) for _ in range(demo.t_s.size - 1)]
    positions = np.array([p.position for p in points])
    quaternions = np.array([p.quaternion for p in points])
    np.testing.assert_allclose(positions, rollout.positions[1:], rtol=0, atol=1e-9)
    assert np.max(quat.angle_between(quaternions, rollout.quaternions[1:])) < 1e-9
    assert runner.t_s == pytest.approx(12.0)


def test_stepping_with_tau_and_a_new_goal(demo, cartesian):
    goal = cartesian.goal.copy()
    goal[:3] += [0.05, 0.0, 0.02]
    rollout = cartesian.rollout(goal=goal, tau=1.5)
    runner = cartesian.runner(goal=goal, tau=1.5)
    dt = rollout.t[1] - rollout.t[0]
    last = [runner.step(dt) for _ in range(rollout.t.size - 1)][-1]
    np.testing.assert_allclose(last.position, rollout.positions[-1], atol=1e-9)


def test_force_coupling_is_eq_13_and_14(cartesian):
    coupling = ForceCoupling(gain_m_per_N=1e-3, gain_rad_per_Nm=0.02)
    plain = cartesian.runner()
    coupled = cartesian.runner(force_coupling=coupling)
    force = np.array([0.0, 0.0, 10.0])  # 10 N along the tool z axis
    torque = np.array([0.0, 0.0, 1.0])
    a = plain.step(0.008)
    b = coupled.step(0.008, force_N=force, torque_Nm=torque)
    # The tool points down (half turn about x): tool z is base -z.
    np.testing.assert_allclose(b.position - a.position, [0.0, 0.0, -0.01], atol=1e-12)
    rotation = quat.multiply(b.quaternion, quat.conjugate(a.quaternion))
    np.testing.assert_allclose(quat.log(rotation), [0.0, 0.0, -0.02], atol=1e-12)
    # The coupling acts on the output only: the DMP state is unchanged.
    np.testing.assert_allclose(coupled.y, plain.y)
    with pytest.raises(TypeError, match="CartesianDMP"):
        Runner(cartesian.position, force_coupling=coupling)


def test_force_coupling_acts_only_in_its_window(cartesian):
    coupling = ForceCoupling(gain_m_per_N=1e-3, gain_rad_per_Nm=0.0, start_s=0.02, end_s=0.03)
    plain = cartesian.runner()
    coupled = cartesian.runner(force_coupling=coupling)
    force = np.array([0.0, 0.0, 10.0])
    offsets = []
    for _ in range(5):  # t = 0.008 ... 0.040 s
        a, b = plain.step(0.008), coupled.step(0.008, force_N=force)
        offsets.append(float(np.linalg.norm(b.position - a.position)))
    np.testing.assert_allclose(offsets, [0.0, 0.0, 0.01, 0.0, 0.0], atol=1e-12)
    assert coupling.active(0.02) and coupling.active(0.03) and not coupling.active(0.031)


@pytest.mark.parametrize(
    "kwargs, problem",
    [
        ({"gain_m_per_N": -1.0}, "gain_m_per_N"),
        ({"gain_rad_per_Nm": float("nan")}, "gain_rad_per_Nm"),
        ({"start_s": 2.0, "end_s": 1.0}, "ends before it starts"),
    ],
)
def test_force_coupling_rejects_bad_parameters(kwargs, problem):
    with pytest.raises(ValueError, match=problem):
        ForceCoupling(**kwargs)


def _straight_line():
    t = np.linspace(0.0, 3.0, 376)
    s = t / 3.0
    shape = s**3 * (10 - 15 * s + 6 * s * s)
    y = np.array([0.0, 0.0, 0.2]) + np.outer(shape, [0.5, 0.0, 0.0])
    return t, y


@pytest.mark.parametrize(
    "field",
    [
        ObstacleField([[0.25, 0.01, 0.2]], radii_m=0.03, influence_m=0.08, gain=0.5),
        ObstacleGradientField([[0.25, 0.01, 0.2]], radii_m=0.03, influence_m=0.08, gain=0.02),
    ],
)
def test_obstacle_couplings_increase_clearance_and_still_reach_the_goal(field):
    t, y = _straight_line()
    dmp = DMP.fit(t, y, n_kernels=20)
    free = dmp.rollout(t_s=np.arange(0, 4.0, 0.008)).y
    runner = dmp.runner(couplings=[field])
    avoided = np.array([runner.step(0.008).position for _ in range(499)])
    centre, radius = field.centres_m, field.radii_m
    before = minimum_clearance(free, centre, radius)
    after = minimum_clearance(avoided, centre, radius)
    assert before < 0.0  # the free path goes through the obstacle
    assert after > 0.005
    np.testing.assert_allclose(avoided[-1], y[-1], atol=1e-3)


def test_gradient_field_is_minus_the_gradient_of_its_potential():
    field = ObstacleGradientField([[0.0, 0.0, 0.0]], radii_m=0.02, influence_m=0.1, gain=0.01)
    p = np.array([0.03, 0.02, -0.01])
    eps = 1e-7
    numeric = -np.array(
        [(field.potential(p + e) - field.potential(p - e)) / (2 * eps) for e in np.eye(3) * eps]
    )
    np.testing.assert_allclose(field.acceleration(p), numeric, rtol=1e-5)
    assert np.all(field.acceleration([0.2, 0.0, 0.0]) == 0.0)  # outside the influence radius


def test_report_field_follows_eq_1():
    field = ObstacleField([[0.0, 0.0, 0.0]], radii_m=0.0, influence_m=0.12, gain=500.0)
    d = 0.05
    expected = 500.0 / d**2 * (1 - d / 0.12) ** 2
    np.testing.assert_allclose(field.acceleration([d, 0.0, 0.0]), [expected, 0.0, 0.0])


def test_minimum_clearance_and_its_errors():
    positions = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    assert minimum_clearance(positions, [[0.5, 0.0, 0.0]], 0.1) == pytest.approx(0.4)
    assert minimum_clearance(positions, [[0.0, 0.0, 0.0]], [0.2]) == pytest.approx(-0.2)
    with pytest.raises(ValueError, match="positions_m"):
        minimum_clearance(np.zeros((3, 2)), [[0, 0, 0]], 0.1)
    with pytest.raises(ValueError, match="radii_m"):
        minimum_clearance(positions, [[0, 0, 0]], -1.0)
    with pytest.raises(ValueError, match="centres_m"):
        ObstacleField(np.zeros((2, 2)))


def test_stepping_a_primitive_with_segment_moves(demo):
    from segdmp.dmp import join

    t, p, q = demo.t_s, demo.positions_m, demo.quaternions_wxyz
    idx = demo.segment_indices()
    pieces = [
        CartesianDMP.fit(t[a : b + 1], p[a : b + 1], q[a : b + 1], n_kernels=20)
        for a, b in zip(idx[:-1], idx[1:], strict=True)
    ]
    turn = quat.from_axis_angle([0, 0, 1], 0.2)
    moved = join(pieces).translated([0.02, 0.01, 0.0], segment=3).rotated(turn, segment=3)
    rollout = moved.rollout()
    runner = moved.runner()
    points = [runner.step(t[1] - t[0]) for _ in range(t.size - 1)]
    np.testing.assert_allclose(
        np.array([s.position for s in points]), rollout.positions[1:], rtol=0, atol=1e-9
    )
    np.testing.assert_allclose(
        np.array([s.velocity for s in points]), rollout.velocities[1:], rtol=0, atol=1e-9
    )
    assert (
        np.max(
            quat.angle_between(np.array([s.quaternion for s in points]), rollout.quaternions[1:])
        )
        < 1e-9
    )
