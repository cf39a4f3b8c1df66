"""Scalar rotation fast paths for the 125 Hz control loop (quaternions ``[w, x, y, z]``).

The kit's quaternion module is :mod:`segdmp.quaternion` (vectorised); the recorder and the
workpiece generator use it. Its functions take 20-80 us per single quaternion, these 4-12 us;
at 7 conversions per tick that difference is a third of the cell's speed, so the loop keeps
these few scalar versions, tested to agree with :mod:`segdmp.quaternion` in
``tests/test_sim_geometry.py``. pybullet's ``[x, y, z, w]`` order is converted here only.
"""

from __future__ import annotations

import numpy as np


def from_xyzw(q_xyzw) -> np.ndarray:
    """pybullet ``[x, y, z, w]`` -> kit ``[w, x, y, z]``, normalised, with ``w >= 0``."""
    q = np.asarray(q_xyzw, dtype=np.float64)
    q = np.array([q[3], q[0], q[1], q[2]])
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def to_xyzw(q_wxyz) -> list[float]:
    """Kit ``[w, x, y, z]`` -> pybullet ``[x, y, z, w]`` (a list, as pybullet wants)."""
    q = np.asarray(q_wxyz, dtype=np.float64)
    return [float(q[1]), float(q[2]), float(q[3]), float(q[0])]


def multiply(a, b) -> np.ndarray:
    """Hamilton product ``a * b`` of ``[w, x, y, z]`` quaternions."""
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def to_matrix(q) -> np.ndarray:
    """3x3 rotation matrix of a unit ``[w, x, y, z]`` quaternion."""
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def from_matrix(m) -> np.ndarray:
    """Unit ``[w, x, y, z]`` quaternion (``w >= 0``) of a rotation matrix (Shepperd's method)."""
    m = np.asarray(m, dtype=np.float64)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = np.array(
            [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
        )
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = np.array(
            [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
        )
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = np.array(
            [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
        )
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = np.array(
            [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
        )
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def from_rotation_vector(v) -> np.ndarray:
    """``exp`` map: the unit quaternion of a rotation vector (axis * angle, rad)."""
    v = np.asarray(v, dtype=np.float64)
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.array([1.0, 0.5 * v[0], 0.5 * v[1], 0.5 * v[2]]) / np.sqrt(
            1.0 + 0.25 * angle * angle
        )
    axis = v / angle
    return np.concatenate([[np.cos(0.5 * angle)], np.sin(0.5 * angle) * axis])


def rotation_vector_of_matrix(m) -> np.ndarray:
    """``log`` map of a rotation matrix: axis * angle (rad), angle in [0, pi]."""
    q = from_matrix(m)
    s = float(np.linalg.norm(q[1:]))
    if s < 1e-12:
        return 2.0 * q[1:]
    return 2.0 * np.arctan2(s, q[0]) * q[1:] / s


def rot_z(angle_rad: float) -> np.ndarray:
    """Rotation matrix about z."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def cross(a, b) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross is slow for single vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )
