"""Unit quaternions ``[w, x, y, z]`` (scalar first), pure numpy, vectorised over leading axes.

Every function takes arrays whose last axis holds the quaternion (4), vector (3) or matrix
(3, 3); leading axes broadcast as in numpy. A quaternion ``q`` acts on a vector ``v`` as
``q v q^-1``, so :func:`multiply` ``(a, b)`` is the rotation ``b`` followed by ``a`` (the same
convention as rotation matrices, ``to_matrix(multiply(a, b)) == to_matrix(a) @ to_matrix(b)``).

Rotation vectors. :func:`log` returns the *rotation vector* ``angle * axis`` (radians), which is
``2 log(q)`` in the algebraic sense; :func:`exp` is its inverse. This is the convention of the
orientation DMP (paper eq. 4): the orientation error is ``log(r * q^-1)``, an angle times an
axis. :func:`log` takes the shortest rotation (angle in ``[0, pi]``): ``q`` and ``-q`` are the
same rotation, so ``exp(log(q))`` is ``q`` when ``w >= 0`` and ``-q`` otherwise.

pybullet stores quaternions as ``[x, y, z, w]``; convert at that boundary only, with
:func:`from_xyzw` / :func:`to_xyzw`.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "IDENTITY",
    "multiply",
    "conjugate",
    "inverse",
    "normalize",
    "log",
    "exp",
    "slerp",
    "from_matrix",
    "to_matrix",
    "rotate",
    "from_axis_angle",
    "to_axis_angle",
    "to_rpy",
    "from_xyzw",
    "to_xyzw",
    "make_continuous",
    "angle_between",
]

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
IDENTITY.setflags(write=False)
"""The identity rotation ``[1, 0, 0, 0]`` (read-only)."""

# Below this angle (rad) exp and log switch to their first-order forms (no 0/0); above it the
# exact forms lose no digits.
_SMALL = 1e-12
# to_matrix uses quaternions this close to unit norm as they are.
_UNIT_AS_IS = 1e-12


def _as_last(value, size: int, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != size:
        raise ValueError(f"{name}: last axis must have length {size}, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: holds NaN or inf")
    return arr


def multiply(a, b) -> np.ndarray:
    """Hamilton product ``a * b`` (rotation ``b`` first, then ``a``).

    Parameters
    ----------
    a, b : (..., 4) array
        Quaternions ``[w, x, y, z]``; leading axes broadcast.
    """
    a = _as_last(a, 4, "a")
    b = _as_last(b, 4, "b")
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def conjugate(q) -> np.ndarray:
    """``[w, -x, -y, -z]``; the inverse of a unit quaternion."""
    q = _as_last(q, 4, "q")
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def inverse(q) -> np.ndarray:
    """``conjugate(q) / |q|^2``; raises on a zero quaternion."""
    q = _as_last(q, 4, "q")
    norm2 = np.sum(q * q, axis=-1, keepdims=True)
    if np.any(norm2 == 0.0):
        raise ValueError("q: the zero quaternion has no inverse")
    return conjugate(q) / norm2


def normalize(q) -> np.ndarray:
    """``q / |q|``; raises on a zero quaternion (no direction to keep)."""
    q = _as_last(q, 4, "q")
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        raise ValueError("q: cannot normalise the zero quaternion")
    return q / norm


def log(q) -> np.ndarray:
    """Rotation vector ``angle * axis`` of a unit quaternion (the shortest rotation).

    This is ``2 log(q)`` of the quaternion algebra, taken for the representative with
    ``w >= 0``, so the angle is in ``[0, pi]``: with ``s = |(x, y, z)|``,
    ``log(q) = 2 atan2(s, w) (x, y, z) / s`` (and ``2 (x, y, z)`` below ``s = 1e-12``, where the
    two agree to the last bit). The input is assumed unit (use :func:`normalize` first).

    Parameters
    ----------
    q : (..., 4) array
        Unit quaternions ``[w, x, y, z]``.

    Returns
    -------
    (..., 3) array
        Rotation vectors, radians.
    """
    q = _as_last(q, 4, "q")
    if q.ndim == 1:
        if q[0] < 0.0:
            q = -q
        s = float(np.linalg.norm(q[1:]))
        if s < _SMALL:
            return 2.0 * q[1:]
        return 2.0 * np.arctan2(s, q[0]) * q[1:] / s
    q = np.where(q[..., :1] < 0.0, -q, q)
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1)
    small = s < _SMALL
    angle = 2.0 * np.arctan2(s, q[..., 0])
    big = angle[..., None] * v / np.where(small, 1.0, s)[..., None]
    return np.where(small[..., None], 2.0 * v, big)


def exp(rotation_vector) -> np.ndarray:
    """Unit quaternion of a rotation vector ``angle * axis`` (inverse of :func:`log`).

    ``exp(v) = [cos(angle / 2), sin(angle / 2) v / angle]``; below an angle of 1e-12 rad,
    ``[1, v / 2] / sqrt(1 + angle^2 / 4)``.

    Parameters
    ----------
    rotation_vector : (..., 3) array
        Radians; any length (angles above pi are fine).

    Returns
    -------
    (..., 4) array
        Unit quaternions ``[w, x, y, z]``.
    """
    v = _as_last(rotation_vector, 3, "rotation_vector")
    if v.ndim == 1:
        angle = float(np.linalg.norm(v))
        if angle < _SMALL:
            return np.array([1.0, 0.5 * v[0], 0.5 * v[1], 0.5 * v[2]]) / np.sqrt(
                1.0 + 0.25 * angle * angle
            )
        axis = v / angle
        return np.concatenate([[np.cos(0.5 * angle)], np.sin(0.5 * angle) * axis])
    angle = np.linalg.norm(v, axis=-1)
    small = angle < _SMALL
    axis = v / np.where(small, 1.0, angle)[..., None]
    big = np.concatenate(
        [np.cos(0.5 * angle)[..., None], np.sin(0.5 * angle)[..., None] * axis], axis=-1
    )
    tiny = (
        np.concatenate([np.ones_like(angle)[..., None], 0.5 * v], axis=-1)
        / np.sqrt(1.0 + 0.25 * angle * angle)[..., None]
    )
    return np.where(small[..., None], tiny, big)


def slerp(q0, q1, fraction) -> np.ndarray:
    """Spherical linear interpolation along the shortest arc from ``q0`` to ``q1``.

    ``slerp(q0, q1, 0) == q0``; ``slerp(q0, q1, 1)`` is ``q1`` or ``-q1`` (the same rotation;
    ``-q1`` when ``q0 . q1 < 0``, as the shortest arc goes to that representative).

    Parameters
    ----------
    q0, q1 : (..., 4) array
        Unit quaternions.
    fraction : float or (...) array
        Interpolation parameter; 0 gives ``q0``, 1 gives ``q1``. Values outside [0, 1]
        extrapolate along the same great circle.
    """
    q0 = _as_last(q0, 4, "q0")
    q1 = _as_last(q1, 4, "q1")
    s = np.asarray(fraction, dtype=np.float64)
    relative = multiply(q1, conjugate(q0))
    return multiply(exp(log(relative) * s[..., None]), q0)


def from_matrix(matrix) -> np.ndarray:
    """Unit quaternion (``w >= 0``) of a rotation matrix (Shepperd's method, stable everywhere).

    The pivot is the trace when it is positive, else the largest diagonal element; with it,
    ``s = 2 sqrt(1 + pivot terms)`` and e.g. for a positive trace
    ``q = [s / 4, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s]``, normalised.

    Parameters
    ----------
    matrix : (..., 3, 3) array
        Proper rotation matrices.
    """
    m = np.asarray(matrix, dtype=np.float64)
    if m.ndim < 2 or m.shape[-2:] != (3, 3):
        raise ValueError(f"matrix: last two axes must be (3, 3), got shape {m.shape}")
    if not np.isfinite(m).all():
        raise ValueError("matrix: holds NaN or inf")
    if m.ndim == 2:
        rows = m.tolist()  # the same IEEE arithmetic as on numpy scalars, faster for one matrix
        trace = rows[0][0] + rows[1][1] + rows[2][2]
        if trace > 0:
            branch = 0
        elif rows[0][0] > rows[1][1] and rows[0][0] > rows[2][2]:
            branch = 1
        elif rows[1][1] > rows[2][2]:
            branch = 2
        else:
            branch = 3
        q = np.array(_shepperd(rows, branch))
        q /= np.linalg.norm(q)
        return -q if q[0] < 0 else q
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    first = (m00 > m11) & (m00 > m22)
    branches = np.where(trace > 0, 0, np.where(first, 1, np.where(m11 > m22, 2, 3)))
    q = np.empty(m.shape[:-2] + (4,))
    for branch in range(4):
        chosen = branches == branch
        if np.any(chosen):
            picked = m[chosen]
            rows = [[picked[:, i, j] for j in range(3)] for i in range(3)]
            q[chosen] = np.stack(_shepperd(rows, branch), axis=-1)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0.0, -q, q)


def _shepperd(rows, branch: int) -> tuple:
    """The four (unnormalised) components of :func:`from_matrix` for one pivot, from the
    matrix entries ``rows[i][j]`` (numbers or arrays)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = rows
    if branch == 0:
        s = 2.0 * np.sqrt(m00 + m11 + m22 + 1.0)
        return 0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s
    if branch == 1:
        s = 2.0 * np.sqrt(1.0 + m00 - m11 - m22)
        return (m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s
    if branch == 2:
        s = 2.0 * np.sqrt(1.0 + m11 - m00 - m22)
        return (m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s
    s = 2.0 * np.sqrt(1.0 + m22 - m00 - m11)
    return (m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s


def to_matrix(q) -> np.ndarray:
    """Rotation matrix ``(..., 3, 3)`` of unit quaternions ``(..., 4)``.

    ``R = [[1 - 2 (y^2 + z^2), 2 (x y - z w), 2 (x z + y w)], ...]``. Quaternions whose squared
    norm is within 1e-12 of one are used as they are (normalising them would only move the
    last bits); others are normalised first.
    """
    q = _as_last(q, 4, "q")
    if q.ndim == 1:
        w, x, y, z = q.tolist()  # the same IEEE arithmetic as on numpy scalars, faster
        if abs(w * w + x * x + y * y + z * z - 1.0) > _UNIT_AS_IS:
            w, x, y, z = normalize(q).tolist()
        return np.array(_matrix_rows(w, x, y, z))
    norm2 = np.sum(q * q, axis=-1)
    if np.any(np.abs(norm2 - 1.0) > _UNIT_AS_IS):
        q = normalize(q)
    rows = _matrix_rows(*np.moveaxis(q, -1, 0))
    return np.stack([np.stack(row, -1) for row in rows], -2)


def _matrix_rows(w, x, y, z) -> tuple:
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def rotate(q, vector) -> np.ndarray:
    """Rotate vectors by unit quaternions: ``q v q^-1``.

    Parameters
    ----------
    q : (..., 4) array
        Unit quaternions.
    vector : (..., 3) array
        Vectors; leading axes broadcast with ``q``.
    """
    q = _as_last(q, 4, "q")
    v = _as_last(vector, 3, "vector")
    w = q[..., :1]
    u = q[..., 1:]
    uv = np.cross(u, v)
    return v + 2.0 * (w * uv + np.cross(u, uv))


def from_axis_angle(axis, angle_rad) -> np.ndarray:
    """Unit quaternion rotating by ``angle_rad`` about ``axis`` (normalised here; not zero).

    ``[cos(a / 2), v sin(a / 2) / a]`` for the rotation vector ``v = angle * axis / |axis|`` and
    ``a = |v|`` (``sin(a / 2) / a`` to second order below 1e-6 rad).
    """
    axis = _as_last(axis, 3, "axis")
    norm = np.linalg.norm(axis, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        raise ValueError("axis: the zero vector is not a rotation axis")
    angle = np.asarray(angle_rad, dtype=np.float64)
    if not np.all(np.isfinite(angle)):
        raise ValueError("angle_rad: holds NaN or inf")
    v = axis / norm * angle[..., None]
    a = np.linalg.norm(v, axis=-1)
    half = 0.5 * a
    small = a < 1e-6
    scale = np.where(small, 0.5 - a * a / 48.0, np.sin(half) / np.where(small, 1.0, a))
    return np.concatenate([np.cos(half)[..., None], v * scale[..., None]], axis=-1)


def to_rpy(q) -> np.ndarray:
    """URDF roll-pitch-yaw (fixed axes X, Y, Z; the inverse of :func:`segdmp.urdf.rpy_to_matrix`)
    of unit quaternions ``(..., 4)``, radians ``(..., 3)``, pitch in ``[-pi/2, pi/2]``."""
    q = _as_last(q, 4, "q")
    w, x, y, z = np.moveaxis(q, -1, 0)
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def to_axis_angle(q) -> tuple[np.ndarray, np.ndarray]:
    """Unit axis ``(..., 3)`` and angle ``(...)`` in ``[0, pi]`` radians of unit quaternions.

    For the identity rotation the axis is ``[1, 0, 0]`` (any axis would do).
    """
    rv = log(q)
    angle = np.linalg.norm(rv, axis=-1)
    safe = np.where(angle > 0.0, angle, 1.0)
    axis = np.where((angle > 0.0)[..., None], rv / safe[..., None], np.array([1.0, 0.0, 0.0]))
    return axis, angle


def from_xyzw(q_xyzw) -> np.ndarray:
    """``[x, y, z, w]`` (pybullet's order) to ``[w, x, y, z]``."""
    q = _as_last(q_xyzw, 4, "q_xyzw")
    return np.concatenate([q[..., 3:], q[..., :3]], axis=-1)


def to_xyzw(q) -> np.ndarray:
    """``[w, x, y, z]`` to ``[x, y, z, w]`` (pybullet's order)."""
    q = _as_last(q, 4, "q")
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def make_continuous(q, axis: int = 0) -> np.ndarray:
    """Flip signs along a sequence so consecutive quaternions have ``q_k . q_{k+1} >= 0``.

    ``q`` and ``-q`` are the same rotation, but a learner fitting the components (or their
    logarithm) sees a jump at every flip; this removes the flips. The first quaternion keeps
    its sign.

    Parameters
    ----------
    q : (..., N, ...) array with last axis 4
        A sequence of quaternions along ``axis`` (not the last axis).
    """
    q = _as_last(q, 4, "q")
    axis = axis % q.ndim
    if axis == q.ndim - 1:
        raise ValueError("axis: the sequence axis cannot be the quaternion axis")
    q = np.moveaxis(q, axis, 0)
    dots = np.sum(q[1:] * q[:-1], axis=-1)
    flips = np.concatenate([np.zeros((1,) + dots.shape[1:], dtype=bool), dots < 0.0])
    # A flip at k changes the sign of every later sample: a cumulative parity.
    sign = np.where(np.cumsum(flips, axis=0) % 2 == 1, -1.0, 1.0)
    return np.moveaxis(q * sign[..., None], 0, axis)


def angle_between(q1, q2) -> np.ndarray:
    """Rotation angle in ``[0, pi]`` radians taking orientation ``q1`` to ``q2``.

    Computed as ``2 atan2(|vec(q1^-1 q2)|, |w(q1^-1 q2)|)``, accurate for tiny angles (an
    ``arccos`` of the dot product loses half the digits there).
    """
    relative = multiply(conjugate(q1), q2)
    return 2.0 * np.arctan2(np.linalg.norm(relative[..., 1:], axis=-1), np.abs(relative[..., 0]))
