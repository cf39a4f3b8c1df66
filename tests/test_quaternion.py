"""Tests of segdmp.quaternion: algebra, maps and their round trips."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from segdmp import quaternion as quat

_finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def unit_quaternions(draw, n: int = 1):
    raw = draw(arrays(np.float64, (n, 4), elements=_finite))
    norms = np.linalg.norm(raw, axis=1)
    # Keep away from the zero vector, which has no direction.
    raw = np.where(norms[:, None] < 1e-3, np.array([1.0, 0.0, 0.0, 0.0]), raw)
    return quat.normalize(raw)


_settings = settings(deadline=None, max_examples=60)


@_settings
@given(unit_quaternions(5), unit_quaternions(5))
def test_product_keeps_unit_norm(a, b):
    product = a
    for _ in range(200):  # repeated products: round-off must not accumulate past 1e-9
        product = quat.multiply(product, b)
    assert np.all(np.abs(np.linalg.norm(product, axis=1) - 1.0) < 1e-9)


@_settings
@given(unit_quaternions(8))
def test_exp_log_round_trip(q):
    back = quat.exp(quat.log(q))
    representative = np.where(q[:, :1] < 0, -q, q)
    np.testing.assert_allclose(back, representative, atol=1e-12)
    assert np.all(np.linalg.norm(quat.log(q), axis=1) <= np.pi + 1e-12)


@_settings
@given(arrays(np.float64, (6, 3), elements=st.floats(-1.8, 1.8)))  # |rv| < pi
def test_log_exp_round_trip(rotation_vectors):
    np.testing.assert_allclose(quat.log(quat.exp(rotation_vectors)), rotation_vectors, atol=1e-9)


@_settings
@given(unit_quaternions(4), unit_quaternions(4))
def test_slerp_endpoints_and_unit(q0, q1):
    np.testing.assert_allclose(quat.slerp(q0, q1, 0.0), q0, atol=1e-12)
    end = quat.slerp(q0, q1, 1.0)
    assert np.all(quat.angle_between(end, q1) < 1e-7)
    middle = quat.slerp(q0, q1, np.array([0.3, 0.5, 0.7, 0.9]))
    assert np.all(np.abs(np.linalg.norm(middle, axis=1) - 1.0) < 1e-12)
    # Constant angular speed along the arc.
    total = quat.angle_between(q0, q1)
    np.testing.assert_allclose(
        quat.angle_between(q0, quat.slerp(q0, q1, 0.25)), 0.25 * total, atol=1e-7
    )


@_settings
@given(unit_quaternions(8))
def test_matrix_round_trip(q):
    matrix = quat.to_matrix(q)
    np.testing.assert_allclose(
        matrix @ np.swapaxes(matrix, -1, -2), np.tile(np.eye(3), (8, 1, 1)), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(matrix), 1.0, atol=1e-12)
    back = quat.from_matrix(matrix)
    assert np.all(quat.angle_between(back, q) < 1e-7)
    assert np.all(back[:, 0] >= 0)


@_settings
@given(unit_quaternions(3), unit_quaternions(3), arrays(np.float64, (3, 3), elements=_finite))
def test_rotate_matches_matrix_and_composes(a, b, v):
    np.testing.assert_allclose(
        quat.rotate(a, v), np.einsum("nij,nj->ni", quat.to_matrix(a), v), atol=1e-12
    )
    np.testing.assert_allclose(
        quat.rotate(quat.multiply(a, b), v), quat.rotate(a, quat.rotate(b, v)), atol=1e-12
    )
    np.testing.assert_allclose(
        quat.to_matrix(quat.multiply(a, b)), quat.to_matrix(a) @ quat.to_matrix(b), atol=1e-12
    )


@_settings
@given(unit_quaternions(6))
def test_inverse_and_conjugate(q):
    np.testing.assert_allclose(
        quat.multiply(q, quat.inverse(q)), np.tile(quat.IDENTITY, (6, 1)), atol=1e-12
    )
    np.testing.assert_allclose(quat.inverse(2.0 * q), 0.5 * quat.conjugate(q), atol=1e-12)


@_settings
@given(unit_quaternions(30))
def test_make_continuous_removes_flips(q):
    signs = np.where(np.arange(30) % 3 == 0, -1.0, 1.0)
    smooth = quat.make_continuous(q)
    flipped = quat.make_continuous(q * signs[:, None])
    assert np.all(np.sum(smooth[1:] * smooth[:-1], axis=1) >= 0)
    np.testing.assert_allclose(np.abs(flipped), np.abs(smooth))
    assert np.all(quat.angle_between(flipped, q) < 1e-7)


def test_make_continuous_on_a_second_axis():
    q = quat.from_axis_angle([0, 0, 1], np.linspace(0, 3 * np.pi, 40))
    batch = np.stack([q, -q])  # (2, 40, 4), sequence along axis 1
    out = quat.make_continuous(batch, axis=1)
    assert np.all(np.sum(out[:, 1:] * out[:, :-1], axis=-1) >= 0)
    with pytest.raises(ValueError, match="sequence axis"):
        quat.make_continuous(batch, axis=-1)


def test_axis_angle_and_known_values():
    q = quat.from_axis_angle([0.0, 0.0, 2.0], np.pi / 2)
    np.testing.assert_allclose(q, [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
    np.testing.assert_allclose(quat.rotate(q, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-15)
    axis, angle = quat.to_axis_angle(q)
    np.testing.assert_allclose(axis, [0, 0, 1])
    assert angle == pytest.approx(np.pi / 2)
    axis0, angle0 = quat.to_axis_angle(quat.IDENTITY)
    np.testing.assert_allclose(axis0, [1, 0, 0])
    assert angle0 == 0.0
    np.testing.assert_allclose(quat.log(q), [0, 0, np.pi / 2])
    assert float(quat.angle_between(quat.IDENTITY, q)) == pytest.approx(np.pi / 2)
    # The tiny-angle branch stays accurate.
    tiny = quat.exp([1e-9, 0.0, 0.0])
    np.testing.assert_allclose(quat.log(tiny), [1e-9, 0, 0], rtol=1e-9)
    assert float(quat.angle_between(quat.IDENTITY, tiny)) == pytest.approx(1e-9, rel=1e-6)


def test_pybullet_order_round_trip():
    q = np.array([0.1, 0.2, 0.3, 0.9])
    np.testing.assert_array_equal(quat.to_xyzw(q), [0.2, 0.3, 0.9, 0.1])
    np.testing.assert_array_equal(quat.from_xyzw(quat.to_xyzw(q)), q)


def test_bad_input_is_refused_with_a_clear_error():
    with pytest.raises(ValueError, match="last axis must have length 4"):
        quat.multiply(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="NaN"):
        quat.log([np.nan, 0, 0, 1])
    with pytest.raises(ValueError, match="zero quaternion"):
        quat.normalize(np.zeros(4))
    with pytest.raises(ValueError, match="zero vector"):
        quat.from_axis_angle([0, 0, 0], 1.0)
    with pytest.raises(ValueError, match=r"\(3, 3\)"):
        quat.from_matrix(np.eye(4))
