"""Tests of joining primitives (paper eqs. 10-12) and generalising joined primitives."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp import quaternion as quat
from segdmp.dmp import DMP, CartesianDMP, join, pick_and_place


@pytest.fixture(scope="module")
def demo():
    return pick_and_place(yaw_deg=90.0)


def _pieces(demo, bounds_idx):
    t, p, q = demo.t_s, demo.positions_m, demo.quaternions_wxyz
    return [
        CartesianDMP.fit(t[a : b + 1], p[a : b + 1], q[a : b + 1])
        for a, b in zip(bounds_idx[:-1], bounds_idx[1:], strict=True)
    ]


@pytest.fixture(scope="module")
def joined(demo):
    return join(_pieces(demo, demo.segment_indices()))


@pytest.fixture(scope="module")
def mid_motion_joined(demo):
    # Junctions in the middle of moves (at 3 s, 6 s and 9 s), where the demo is fast.
    idx = np.searchsorted(demo.t_s, [0.0, 3.0, 6.0, 9.0, 12.0])
    return join(_pieces(demo, idx))


def _junction_jump(primitive, tau, junction_real_s, peak_speed):
    # Velocity 0.1 ms either side of the junction: the velocity is continuous (the
    # integrator's state); a change of tau makes the *acceleration* jump, so look close.
    eps = 1e-4
    t = np.array([0.0, junction_real_s - eps, junction_real_s + eps])
    v = primitive.rollout(t_s=t, tau=tau).velocities
    return np.linalg.norm(v[2] - v[1]) / peak_speed


def test_joined_structure_follows_eqs_10_to_12(demo, joined):
    assert joined.n_segments == 5
    np.testing.assert_allclose(joined.durations_s, [2.0, 2.0, 4.0, 2.0, 2.0])
    centres, sigmas = joined.settings.kernels.centres_and_sigmas(joined.system.durations_s)
    n = joined.settings.kernels.n_kernels
    # Eq. 10: segment j's centres span its own interval; eq. 11: widths scale with T_j.
    assert centres[2 * n] == pytest.approx(4.0) and centres[3 * n - 1] == pytest.approx(8.0)
    assert sigmas[2 * n] == pytest.approx(2.0 * sigmas[0])
    np.testing.assert_allclose(joined.goals[:, :3], demo.positions_m[demo.segment_indices()[1:]])


def test_joined_reproduces_the_demonstration(demo, joined, mid_motion_joined):
    for primitive in (joined, mid_motion_joined):
        result = primitive.rollout()
        np.testing.assert_array_equal(result.t, demo.t_s)
        rmse = np.sqrt(np.mean(np.sum((result.positions - demo.positions_m) ** 2, axis=1)))
        assert rmse < 2e-4
        angle = quat.angle_between(result.quaternions, demo.quaternions_wxyz)
        assert np.rad2deg(np.max(angle)) < 0.1


@pytest.mark.parametrize("tau", [1.0, [0.5, 1.0, 2.0, 1.0], [2.0, 0.5, 0.5, 2.0]])
def test_no_velocity_jump_at_junctions(demo, mid_motion_joined, tau):
    taus = np.broadcast_to(np.asarray(tau, dtype=float), (4,))
    result = mid_motion_joined.rollout(tau=tau)
    peak = np.max(np.linalg.norm(result.velocities, axis=1))
    junctions = np.cumsum(mid_motion_joined.durations_s * taus)[:-1]
    for junction in junctions:
        assert _junction_jump(mid_motion_joined, tau, junction, peak) < 0.01


def test_speed_at_junctions_is_kept(demo, mid_motion_joined):
    result = mid_motion_joined.rollout()
    demo_speed = np.linalg.norm(np.gradient(demo.positions_m, demo.t_s, axis=0), axis=1)
    speed = np.linalg.norm(result.velocities, axis=1)
    for k in np.searchsorted(demo.t_s, [3.0, 6.0, 9.0]):
        assert demo_speed[k] > 0.02  # the junctions really are mid-motion
        assert speed[k] >= 0.5 * demo_speed[k]


def test_plain_concatenation_also_keeps_moving(demo):
    idx = np.searchsorted(demo.t_s, [0.0, 3.0, 6.0, 9.0, 12.0])
    plain = join(_pieces(demo, idx), refit=False)
    result = plain.rollout()
    demo_speed = np.linalg.norm(np.gradient(demo.positions_m, demo.t_s, axis=0), axis=1)
    speed = np.linalg.norm(result.velocities, axis=1)
    for k in np.searchsorted(demo.t_s, [3.0, 6.0, 9.0]):
        assert speed[k] >= 0.5 * demo_speed[k]


def test_refit_error_figures_of_the_docstring(demo, mid_motion_joined):
    # join's docstring: cut at 3, 6 and 9 s, about 0.96 mm RMSE plain and 0.007 mm refitted.
    idx = np.searchsorted(demo.t_s, [0.0, 3.0, 6.0, 9.0, 12.0])
    plain = join(_pieces(demo, idx), refit=False).rollout().positions
    refitted = mid_motion_joined.rollout().positions

    def rmse_mm(y):
        return 1e3 * np.sqrt(np.mean(np.sum((y - demo.positions_m) ** 2, axis=1)))

    assert 0.85 < rmse_mm(plain) < 1.05
    assert rmse_mm(refitted) < 0.01
    assert rmse_mm(plain) > 50 * rmse_mm(refitted)


@settings(deadline=None, max_examples=10)
@given(shift=st.lists(st.floats(-0.1, 0.1), min_size=3, max_size=3))
def test_a_pause_stays_a_pause_when_a_later_goal_moves(demo, joined, shift):
    pause = demo.t_s <= 2.0
    before = joined.rollout().positions
    # The place moves: the lowering and the final pause move with it, the transfer adapts.
    moved = joined.translated(shift, segment=[3, 4])
    after = moved.rollout().positions
    np.testing.assert_array_equal(after[pause], before[pause])  # bit for bit: causality
    slide_mm = 1e3 * np.max(np.linalg.norm(after[pause] - demo.positions_m[0], axis=1))
    assert round(slide_mm, 1) == 0.0
    np.testing.assert_allclose(after[-1, :3], demo.positions_m[-1] + shift, atol=1e-9)
    final_pause = demo.t_s >= 10.0
    np.testing.assert_allclose(after[final_pause], before[final_pause] + shift, atol=1e-9)


@settings(deadline=None, max_examples=10)
@given(shift=st.lists(st.floats(-0.1, 0.1), min_size=3, max_size=3))
def test_a_pause_stays_a_pause_under_the_kulvicius_goal_change(demo, joined, shift):
    # The regular generalisation of a later goal (through the ramps) leaves it too.
    pause = demo.t_s <= 2.0
    before = joined.rollout().positions
    moved = joined.with_goal(np.r_[joined.goals[4, :3] + shift, joined.goals[4, 3:]], segment=4)
    np.testing.assert_array_equal(moved.rollout().positions[pause], before[pause])


def test_unsegmented_primitive_slides(demo):
    # The lesson of Figs. 1-2: the single primitive starts moving in the pause.
    single = DMP.fit(demo.t_s, demo.positions_m)
    moved = single.rollout(goal=demo.positions_m[-1] + [0.05, 0.0, 0.0]).y
    slide_mm = 1e3 * np.max(np.linalg.norm(moved[demo.t_s <= 2.0] - demo.positions_m[0], axis=1))
    assert slide_mm > 5.0


def test_translated_segment_keeps_its_shape(demo, joined):
    offset = np.array([0.03, -0.02, 0.0])
    moved = joined.translated(offset, segment=3).rollout()
    base = joined.rollout()
    lower = (demo.t_s >= 8.0) & (demo.t_s <= 10.0)
    # The lowering (an "insertion") is exactly the old one shifted by the offset.
    np.testing.assert_allclose(moved.positions[lower], base.positions[lower] + offset, atol=1e-12)
    # Before the transfer nothing changes; the transfer and the final pause blend.
    early = demo.t_s <= 4.0
    np.testing.assert_array_equal(moved.positions[early], base.positions[early])
    np.testing.assert_allclose(moved.positions[-1], base.positions[-1], atol=1e-12)
    # Blending keeps the velocity continuous: the rollout's velocity is the derivative.
    numeric = np.gradient(moved.positions, demo.t_s, axis=0)
    assert np.max(np.abs(numeric - moved.velocities)[2:-2]) < 2e-3
    np.testing.assert_allclose(
        joined.translated(offset, segment=3).goals[2, :3], joined.goals[2, :3] + offset
    )


def test_rotated_segment_turns_about_the_given_centre(demo, joined):
    q_r = quat.from_axis_angle([0, 0, 1], np.deg2rad(30))
    hole = joined.goals[3, :3]
    turned = joined.rotated(q_r, segment=3, centre_m=hole)
    lower = (demo.t_s >= 8.0) & (demo.t_s <= 10.0)
    base = joined.rollout()
    exact = turned.rollout()
    expected = hole + (base.positions[lower] - hole) @ quat.to_matrix(q_r).T
    np.testing.assert_allclose(exact.positions[lower], expected, atol=1e-12)
    expected_q = quat.multiply(q_r, base.quaternions[lower])
    assert np.max(quat.angle_between(exact.quaternions[lower], expected_q)) < 1e-12
    numeric_w = quat.log(
        quat.multiply(exact.quaternions[2:], quat.conjugate(exact.quaternions[:-2]))
    ) / (2 * (demo.t_s[1] - demo.t_s[0]))
    assert np.max(np.abs(numeric_w - exact.angular_velocities[1:-1])) < 2e-3
    np.testing.assert_allclose(turned.goals[3, :3], hole, atol=1e-12)
    expected_start = hole + quat.rotate(q_r, joined.goals[2, :3] - hole)
    np.testing.assert_allclose(turned.goals[2, :3], expected_start, atol=1e-12)
    expected_q = quat.multiply(q_r, joined.goals[3, 3:])
    assert quat.angle_between(turned.goals[3, 3:], expected_q) < 1e-9
    # The final pause blends back: the task still ends where it did.
    np.testing.assert_allclose(turned.goal, joined.goal, atol=1e-12)
    np.testing.assert_allclose(exact.positions[-1], base.positions[-1], atol=1e-12)


def test_join_refuses_mismatched_pieces(demo):
    t, p = demo.t_s, demo.positions_m
    a = DMP.fit(t[:300], p[:300])
    b = DMP.fit(t[400:700], p[400:700] + 0.01)
    with pytest.raises(ValueError, match="contiguous"):
        join([a, b])
    with pytest.raises(TypeError, match="one kind"):
        join([a, CartesianDMP.fit(t[299:600], p[299:600], demo.quaternions_wxyz[299:600])])
    with pytest.raises(ValueError, match="at least one"):
        join([])
    c = DMP.fit(t[299:600], p[299:600], n_kernels=10)
    with pytest.raises(ValueError, match="settings"):
        join([a, c])
    d = DMP.fit(t[299:600], p[299:600])
    with pytest.raises(ValueError, match="segment moves"):
        join([a, join([d, DMP.fit(t[599:700], p[599:700])]).translated([0, 0, 0.01], segment=1)])


def test_delta_rule_pieces_join_without_a_refit(demo):
    # The paper's path: learn each segment with the delta rule, concatenate the weights.
    t, p, q = demo.t_s, demo.positions_m, demo.quaternions_wxyz
    idx = demo.segment_indices()
    pieces = [
        CartesianDMP.fit(t[a : b + 1], p[a : b + 1], q[a : b + 1], n_kernels=15, method="delta")
        for a, b in zip(idx[:-1], idx[1:], strict=True)
    ]
    plain = join(pieces, refit=False).rollout().positions
    assert np.sqrt(np.mean(np.sum((plain - p) ** 2, axis=1))) < 1e-3


def test_delta_rule_refuses_to_diverge(demo):
    # 50 kernels in a 2 s segment are packed closer than the spring's lag: eq. 9 diverges.
    t, p = demo.t_s, demo.positions_m
    with pytest.raises(ValueError, match="diverges"):
        DMP.fit(t[250:501], p[250:501], method="delta")


def test_segment_blocks_must_be_consecutive(joined):
    with pytest.raises(ValueError, match="consecutive"):
        joined.translated([0.01, 0.0, 0.0], segment=[1, 3])
    with pytest.raises(IndexError, match="segment"):
        joined.translated([0.01, 0.0, 0.0], segment=7)
