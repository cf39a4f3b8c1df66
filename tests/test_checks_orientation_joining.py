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


def test_joined_kernels_reference_passes():
    result = orientation_joining.check_joined_kernels(orientation_joining.reference_joined_kernels)
    assert result.passed, str(result)


def test_joined_kernels_written_from_eq_10_and_11_pass():
    import numpy as np

    def joined(durations, n, sigma):
        total = durations.sum()
        starts = np.r_[0.0, np.cumsum(durations)[:-1]]
        i = np.arange(1, n + 1)
        centres = [
            d * (i - 1) / (total * (n - 1)) + s / total
            for s, d in zip(starts, durations, strict=True)
        ]
        widths = [np.full(n, sigma * d / total) for d in durations]
        return np.concatenate(centres), np.concatenate(widths)

    assert orientation_joining.check_joined_kernels(joined).passed


def test_joined_kernels_wrong_answers_fail_with_hints():
    import numpy as np

    reference = orientation_joining.reference_joined_kernels

    def evenly(durations, n, sigma):
        return np.linspace(0.0, 1.0, n * len(durations)), reference(durations, n, sigma)[1]

    def unscaled_widths(durations, n, sigma):
        return reference(durations, n, sigma)[0], np.full(n * len(durations), sigma)

    assert "evenly" in orientation_joining.check_joined_kernels(evenly).message
    assert "not rescaled" in orientation_joining.check_joined_kernels(unscaled_widths).message
