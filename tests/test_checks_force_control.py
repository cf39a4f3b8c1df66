"""The notebook-06 checkers pass the reference answers and catch the typical wrong ones."""

from __future__ import annotations

import numpy as np

from segdmp import quaternion
from segdmp.checks import force_control as fc


def _offset(q, force, gain):
    return gain * quaternion.rotate(q, force)


def test_eq13_passes():
    result = fc.check_force_offset(_offset)
    assert result.passed, str(result)


def test_the_force_left_in_the_tool_frame_fails():
    result = fc.check_force_offset(lambda q, force, gain: gain * np.asarray(force))
    assert result.status == "failed" and "tool frame" in result.hint


def test_the_inverse_rotation_fails():
    result = fc.check_force_offset(
        lambda q, force, gain: gain * quaternion.rotate(quaternion.conjugate(q), force)
    )
    assert result.status == "failed" and "q^-1 F q" in result.hint


def test_a_forgotten_gain_fails():
    result = fc.check_force_offset(lambda q, force, gain: quaternion.rotate(q, force))
    assert result.status == "failed" and "K_F" in result.hint


def test_a_wrong_shape_fails():
    result = fc.check_force_offset(lambda q, force, gain: np.zeros(4))
    assert result.status == "failed" and "shape" in result.message


def _turn(q, torque, gain):
    return quaternion.exp(gain * quaternion.rotate(q, torque))


def test_eq14_passes():
    result = fc.check_torque_turn(_turn)
    assert result.passed, str(result)


def test_the_opposite_sign_of_the_same_turn_passes():
    result = fc.check_torque_turn(lambda q, torque, gain: -_turn(q, torque, gain))
    assert result.passed, str(result)


def test_the_torque_left_in_the_tool_frame_fails():
    result = fc.check_torque_turn(lambda q, torque, gain: quaternion.exp(gain * torque))
    assert result.status == "failed" and "tool frame" in result.hint


def test_the_inverse_rotation_of_the_torque_fails():
    result = fc.check_torque_turn(
        lambda q, torque, gain: quaternion.exp(
            gain * quaternion.rotate(quaternion.conjugate(q), torque)
        )
    )
    assert result.status == "failed" and "q^-1 M q" in result.hint


def test_the_pure_quaternion_instead_of_a_turn_fails():
    result = fc.check_torque_turn(
        lambda q, torque, gain: np.concatenate([[0.0], gain * quaternion.rotate(q, torque)])
    )
    assert result.status == "failed" and "pure quaternion" in result.hint


def test_a_forgotten_torque_gain_fails():
    result = fc.check_torque_turn(
        lambda q, torque, gain: quaternion.exp(quaternion.rotate(q, torque))
    )
    assert result.status == "failed" and "K_M" in result.hint


def test_the_full_angle_in_the_quaternion_fails():
    def full_angle(q, torque, gain):
        v = gain * quaternion.rotate(q, torque)
        angle = np.linalg.norm(v)
        return np.concatenate([[np.cos(angle)], np.sin(angle) * v / angle])

    result = fc.check_torque_turn(full_angle)
    assert result.status == "failed" and "half" in result.hint


def test_a_turn_in_xyzw_order_fails():
    result = fc.check_torque_turn(
        lambda q, torque, gain: quaternion.to_xyzw(_turn(q, torque, gain))
    )
    assert result.status == "failed" and "w first" in result.hint


def test_the_rotation_vector_instead_of_a_quaternion_fails():
    result = fc.check_torque_turn(lambda q, torque, gain: gain * quaternion.rotate(q, torque))
    assert result.status == "failed" and "shape" in result.message and "exp" in result.hint


def test_a_turn_stub_is_not_done():
    def stub(q, torque, gain):
        raise NotImplementedError()

    assert fc.check_torque_turn(stub).status == "not_done"


def _gain(stiffness, alpha, g_max):
    return g_max / (np.max(stiffness) * alpha)


def test_the_stable_gain_passes():
    result = fc.check_stable_gain(_gain)
    assert result.passed, str(result)


def test_a_gain_without_the_filter_fails():
    result = fc.check_stable_gain(lambda k, alpha, g_max: g_max / np.max(k))
    assert result.status == "failed" and "alpha" in result.hint


def test_a_gain_from_the_softest_axis_fails():
    result = fc.check_stable_gain(lambda k, alpha, g_max: g_max / (np.min(k) * alpha))
    assert result.status == "failed" and "stiffest" in result.hint


def test_a_gain_from_the_mean_stiffness_fails():
    result = fc.check_stable_gain(lambda k, alpha, g_max: g_max / (np.mean(k) * alpha))
    assert result.status == "failed" and "mean" in result.hint
