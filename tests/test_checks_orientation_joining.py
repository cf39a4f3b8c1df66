"""The orientation-error checker of notebook 03: passes the reference, fails wrong answers."""

from __future__ import annotations

from segdmp import quaternion as quat
from segdmp.checks import orientation_joining


def test_reference_passes():
    result = orientation_joining.check_orientation_error(
        orientation_joining.reference_orientation_error
    )
    assert result.passed, str(result)


def test_reversed_product_fails_with_a_hint():
    result = orientation_joining.check_orientation_error(
        lambda r, q: quat.log(quat.multiply(q, quat.conjugate(r)))
    )
    assert result.status == "failed"
    assert "wrong way" in result.message


def test_half_angle_fails_with_a_hint():
    result = orientation_joining.check_orientation_error(
        lambda r, q: 0.5 * quat.log(quat.multiply(r, quat.conjugate(q)))
    )
    assert "half" in result.message


def test_quaternion_instead_of_vector_fails():
    result = orientation_joining.check_orientation_error(
        lambda r, q: quat.multiply(r, quat.conjugate(q))
    )
    assert "shape" in result.message


def test_stub_is_not_done():
    def stub(r, q):
        raise NotImplementedError()

    assert orientation_joining.check_orientation_error(stub).status == "not_done"
