"""Rigid moves of segments of a joined primitive: the moved segments exact, the neighbours blend.

``translated(offset, segment=j)`` and ``rotated(rotation, segment=j, centre_m=c)`` move one
segment (or a block of consecutive segments) as a rigid body ``x -> c + R (x - c) + d``: its
samples are exactly the old ones transformed (the insertion kept intact, paper Sec. IV-B.3).
The segment before the block carries the rollout into the move and the segment after it carries
it back out: over each of them the transform is blended in (out) with a minimum-jerk weight
``s = 10 u^3 - 15 u^4 + 6 u^5`` of the segment's normalised time ``u``, i.e. ``x -> c + R(s)
(x - c) + s d`` with ``R(s)`` the rotation by ``s`` times the angle. Position, velocity and
acceleration stay continuous (``s'`` and ``s''`` vanish at the ends). Segments further away are
untouched, bit for bit. A block that starts at the first segment moves the start too; one that
ends at the last segment moves the final goal.

The moves act on the primitive's output (positions, orientations and their rates), on top of
the Kulvicius dynamics: by the linearity of the position system a translation is the same as
adding the corresponding reference and forcing terms, computed exactly rather than integrated.
Goal changes that should adapt through the ramp (the "regular" generalisation) are
``with_goal``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp import quaternion as quat

__all__ = ["SegmentMove", "move_weight", "apply_moves"]


@dataclasses.dataclass(frozen=True, eq=False)
class SegmentMove:
    """Segments ``first..last`` moved by ``x -> centre + R (x - centre) + offset``.

    ``rotation_vector`` is ``R`` as angle times axis (zeros for a pure translation).
    """

    first: int
    last: int
    offset: np.ndarray
    rotation_vector: np.ndarray
    centre: np.ndarray


def _minimum_jerk(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    u = np.clip(u, 0.0, 1.0)
    value = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
    slope = 30.0 * u * u * (1.0 - u) ** 2
    return value, slope


def move_weight(move: SegmentMove, phase_s: np.ndarray, durations_s: np.ndarray):
    """Blend weight ``s`` and its phase derivative ``ds/dp`` (1/s) at phase times."""
    bounds = np.concatenate([[0.0], np.cumsum(durations_s)])
    m = durations_s.size
    p = np.asarray(phase_s, dtype=np.float64)
    weight = np.zeros_like(p)
    slope = np.zeros_like(p)
    inside = p >= bounds[move.first]
    if move.last + 1 < m:
        inside &= p <= bounds[move.last + 1]
    weight[inside] = 1.0
    if move.first > 0:
        j = move.first - 1
        blend = (p >= bounds[j]) & (p < bounds[j + 1])
        value, ds = _minimum_jerk((p[blend] - bounds[j]) / durations_s[j])
        weight[blend], slope[blend] = value, ds / durations_s[j]
    if move.last + 1 < m:
        j = move.last + 1
        blend = (p > bounds[j]) & (p <= bounds[j + 1])
        value, ds = _minimum_jerk((p[blend] - bounds[j]) / durations_s[j])
        weight[blend], slope[blend] = 1.0 - value, -ds / durations_s[j]
    return weight, slope


def apply_moves(moves, phase_s, phase_rate, durations_s, positions, velocities, q=None, w=None):
    """Apply the moves in order to positions ``(N, D)``, velocities, and optionally
    quaternions ``(N, 4)`` and angular velocities ``(N, 3)``.

    ``phase_rate`` is ``dp/dt`` (``1 / tau`` of the running segment) at each sample.
    """
    y, v = positions.copy(), velocities.copy()
    for move in moves:
        s, ds_dp = move_weight(move, phase_s, durations_s)
        s_dot = ds_dp * phase_rate
        active = (s != 0.0) | (s_dot != 0.0)
        if not np.any(active):
            continue
        sa, sd = s[active], s_dot[active]
        rel = y[active] - move.centre
        if np.any(move.rotation_vector):
            turn = quat.exp(sa[:, None] * move.rotation_vector)
            rel_rot = quat.rotate(turn, rel)
            theta = move.rotation_vector
            y[active] = move.centre + rel_rot + sa[:, None] * move.offset
            v[active] = quat.rotate(turn, v[active]) + sd[:, None] * (
                np.cross(theta, rel_rot) + move.offset
            )
            if q is not None:
                q = q.copy()
                w = w.copy()
                q[active] = quat.multiply(turn, q[active])
                w[active] = quat.rotate(turn, w[active]) + sd[:, None] * theta
        else:
            y[active] = y[active] + sa[:, None] * move.offset
            v[active] = v[active] + sd[:, None] * move.offset
    return y, v, q, w
