"""pybullet's quaternion order ``[x, y, z, w]``, converted at this boundary only."""

from __future__ import annotations

import numpy as np


def _wxyz_of_xyzw(q_xyzw) -> np.ndarray:
    """pybullet ``[x, y, z, w]`` -> kit ``[w, x, y, z]``, normalised (pybullet's are unit to
    ~1e-8 only), with ``w >= 0``."""
    q = np.asarray(q_xyzw, dtype=np.float64)
    q = np.array([q[3], q[0], q[1], q[2]])
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def _xyzw_of_wxyz(q_wxyz) -> list[float]:
    """Kit ``[w, x, y, z]`` -> pybullet ``[x, y, z, w]`` (a list, as pybullet wants)."""
    q = np.asarray(q_wxyz, dtype=np.float64)
    return [float(q[1]), float(q[2]), float(q[3]), float(q[0])]
