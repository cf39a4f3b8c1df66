"""Checkers for notebook 03, orientation and joining."""

from __future__ import annotations

import numpy as np

from segdmp import quaternion as quat
from segdmp.checks._core import Mismatch, checker
from segdmp.dmp import orientation_error as reference_orientation_error

__all__ = ["check_orientation_error", "reference_orientation_error"]


def _cases():
    rng = np.random.default_rng(3)
    cases = [
        (quat.from_axis_angle([0, 0, 1], 0.7), quat.from_axis_angle([0, 0, 1], 0.2)),
        (quat.from_axis_angle([1, 0, 0], 0.3), quat.IDENTITY.copy()),
        (quat.from_axis_angle([0, 1, 0], 2.5), quat.from_axis_angle([0, 1, 0], -2.5)),
    ]
    for _ in range(4):
        r, q = quat.normalize(rng.normal(size=(2, 4)))
        cases.append((r, q))
    return cases


@checker("orientation error (eq. 4)")
def check_orientation_error(orientation_error) -> str:
    """Check ``orientation_error(r, q)``: the rotation vector ``log(r * q^-1)`` in radians.

    ``r`` and ``q`` are unit quaternions ``[w, x, y, z]``; the answer is a 3-vector whose
    direction is the rotation axis and whose length is the angle (in ``[0, pi]``, the short
    way round) that turns ``q`` into ``r``.
    """
    for n, (r, q) in enumerate(_cases()):
        got = orientation_error(r.copy(), q.copy())
        if got is None:
            raise Mismatch("your function returned None", "return the 3-vector")
        got = np.asarray(got, dtype=float)
        if got.shape != (3,):
            raise Mismatch(
                f"case {n}: returned shape {got.shape}, expected (3,)",
                "return the rotation vector (angle * axis), not a quaternion",
            )
        want = reference_orientation_error(r, q)
        if np.allclose(got, want, atol=1e-9):
            continue
        if np.allclose(got, -want, atol=1e-9):
            raise Mismatch(
                f"case {n}: the error points the wrong way",
                "eq. 4 uses r * q^-1 (from the current q to the reference r), not q * r^-1",
            )
        if np.allclose(got, 0.5 * want, atol=1e-9):
            raise Mismatch(
                f"case {n}: the angle is half what it should be",
                "a quaternion holds half the angle: the rotation vector is 2 atan2(|v|, w) v / |v|",
            )
        angle = np.linalg.norm(want)
        if angle > 1e-9:
            long_way = want - 2.0 * np.pi * want / angle
            if np.allclose(got, long_way, atol=1e-9):
                raise Mismatch(
                    f"case {n}: you took the long way round (angle above pi)",
                    "q and -q are the same rotation: flip the product to w >= 0 first",
                )
        raise Mismatch(
            f"case {n}: expected {np.round(want, 4).tolist()}, got {np.round(got, 4).tolist()}",
            "multiply r by the conjugate of q, then take the logarithm (angle * axis)",
        )
    return f"log(r q^-1) matches the reference on {len(_cases())} cases"
