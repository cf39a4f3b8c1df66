"""Orientation in the tangent space at the start: the chart the orientation DMP runs in.

The orientation system (paper eqs. 4-5) is integrated in the coordinates
``eta = log(q * s^-1)`` (rotation vector of ``q`` relative to the start orientation ``s``,
base frame); the output is ``q = exp(eta) * s`` (the exponential map), so it is a unit
quaternion to round-off at every sample. In these coordinates:

- the reference of eq. 4, the slerp from ``s`` to ``g``, is exactly the straight line from
  ``0`` to ``eta_g = log(g s^-1)``, so the ramp of eq. 3 applies unchanged;
- the orientation error ``e = log(r * q^-1)`` of eq. 4 is ``eta_r - eta`` exactly when the
  rotations share an axis (a pure yaw, as in the benchmark) and to first order otherwise;
- the angular velocity of eq. 5 is ``omega = J(eta) eta'`` with ``J`` the left Jacobian of
  SO(3).

Running the linear system in ``eta`` (the "logarithmic map" formulation of Koutras & Doulgeri
2020) lets position and orientation share one exact integrator and one timing; it stays
regular for rotations up to (and beyond) a half turn from the start as long as the sequence
is continuous.
"""

from __future__ import annotations

import numpy as np

from segdmp import quaternion as quat

__all__ = ["orientation_error", "chart_log", "chart_exp", "log_near", "angular_velocity"]


def orientation_error(reference_wxyz, current_wxyz) -> np.ndarray:
    """Orientation error of eq. 4, ``log(r * q^-1)``: the rotation vector (rad) turning the
    current orientation ``q`` into the reference ``r``, in the base frame.

    Parameters
    ----------
    reference_wxyz, current_wxyz : (..., 4) array
        Unit quaternions ``[w, x, y, z]``.
    """
    return quat.log(quat.multiply(reference_wxyz, quat.conjugate(current_wxyz)))


def chart_log(quaternions_wxyz: np.ndarray, start_wxyz: np.ndarray) -> np.ndarray:
    """``eta`` (N, 3) of a sign-continuous sequence, continuous past a half turn."""
    relative = quat.make_continuous(quat.multiply(quaternions_wxyz, quat.conjugate(start_wxyz)))
    if relative[0, 0] < 0:
        relative = -relative
    # No shortest-arc flip here: the angle runs continuously in [0, 2 pi).
    w = relative[:, 0]
    v = relative[:, 1:]
    sin_half = np.linalg.norm(v, axis=1)
    angle = 2.0 * np.arctan2(sin_half, w)
    small = sin_half < 1e-9
    scale = np.where(small, 2.0, angle / np.where(small, 1.0, sin_half))
    return v * scale[:, None]


def chart_exp(eta: np.ndarray, start_wxyz: np.ndarray) -> np.ndarray:
    """``q = exp(eta) * s``."""
    return quat.multiply(quat.exp(eta), start_wxyz)


def log_near(relative_wxyz: np.ndarray, near: np.ndarray) -> np.ndarray:
    """The rotation vector of ``relative_wxyz`` closest to ``near`` (adds or removes a turn)."""
    rv = quat.log(relative_wxyz)
    angle = np.linalg.norm(rv)
    if angle < 1e-12:
        return rv
    axis = rv / angle
    candidates = [rv, rv - 2.0 * np.pi * axis, rv + 2.0 * np.pi * axis]
    return min(candidates, key=lambda c: float(np.linalg.norm(c - near)))


def angular_velocity(eta: np.ndarray, eta_dot: np.ndarray) -> np.ndarray:
    """Base-frame angular velocity ``J(eta) eta'`` (N, 3), with J the left Jacobian of SO(3)."""
    theta = np.linalg.norm(eta, axis=1)
    small = theta < 1e-6
    safe = np.where(small, 1.0, theta)
    c1 = np.where(small, 0.5 - theta**2 / 24.0, (1.0 - np.cos(theta)) / safe**2)
    c2 = np.where(small, 1.0 / 6.0 - theta**2 / 120.0, (theta - np.sin(theta)) / safe**3)
    cross1 = np.cross(eta, eta_dot)
    cross2 = np.cross(eta, cross1)
    return eta_dot + c1[:, None] * cross1 + c2[:, None] * cross2
