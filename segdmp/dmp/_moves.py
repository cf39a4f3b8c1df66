"""Rigid moves of segments of a joined primitive: the moved segments exact, the neighbours blend.

``translated(offset, segment=j)`` and ``rotated(rotation, segment=j, centre_m=c)`` move one
segment (or a block of consecutive segments) as a rigid body ``x -> c + R (x - c) + d``: its
samples are exactly the old ones transformed (the insertion kept intact, paper Sec. IV-B.3).
The segment before the block carries the rollout into the move and the segment after it carries
it back out. Segments further away are untouched, bit for bit. A block that starts at the first
segment moves the start too; one that ends at the last segment moves the final goal.

How a neighbour blends. Let ``p`` be the junction it shares with the block (its position before
the move) and ``D = c + R (p - c) + d - p`` the junction's displacement. A neighbour's
positions map as ``x -> p + R(sigma) (x - p) + s D`` and its orientations as ``q -> R(s) q``,
where ``R(a)`` is the rotation by ``a`` times the angle and ``s``, ``sigma`` rise from 0 at the
far end of the neighbour to 1 at the junction (entering; mirrored when leaving) with the
minimum-jerk profile ``10 u^3 - 15 u^4 + 6 u^5``:

- ``s`` over the whole neighbour: the junction's displacement and the orientation change are
  spread over all of it;
- ``sigma`` over only its last (first, when leaving) :data:`HEADING_BLEND_S` seconds of phase:
  the rotation turns the path's heading so that it meets the rotated block with the same
  velocity and acceleration, *about the junction*, and only close to it.

At the junction both weights are 1 and the map is exactly the block's rigid move, whatever
``p``; the weights' first and second derivatives vanish at both ends, so position, velocity
and acceleration stay continuous. The neighbour therefore deviates from the original by at most
``|D|`` plus ``2 sin(sigma angle / 2) |x - p|`` over the heading window (at a steady speed
about ``0.27 * angle * speed * HEADING_BLEND_S``), never by the rotation of far-away points.
(Rotating the whole neighbour about ``c`` instead, as this module once did, swings points far
from the rotation axis out by about ``s * angle * |x - c|``: 25 mm for a 10 degree turn of a
USB insertion whose approach starts 0.35 m from the hole axis.)

The moves act on the primitive's output (positions, orientations and their rates), on top of
the Kulvicius dynamics. Goal changes that should adapt through the ramp (the "regular"
generalisation) are ``with_goal``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp import quaternion as quat

__all__ = ["HEADING_BLEND_S", "SegmentMove", "move_weight", "apply_moves", "position_turns"]

# Phase time over which a neighbour of a rotated block turns its heading into the block's.
# Shorter keeps the neighbour's path closer to the original (the deviation grows with the
# distance covered in the window); longer keeps the turning acceleration lower (it scales as
# angle * speed / window). 0.2 s: ~0.27 * angle * speed * 0.2 s, e.g. 0.4 mm for a 10 degree
# turn at a 37 mm/s junction (tests/test_dmp_segment_moves.py), 1 mm at 0.1 m/s.
HEADING_BLEND_S = 0.2


@dataclasses.dataclass(frozen=True, eq=False)
class SegmentMove:
    """Segments ``first..last`` moved by ``x -> centre + R (x - centre) + offset``.

    ``rotation_vector`` is ``R`` as angle times axis (zeros for a pure translation).
    ``entry_point`` and ``exit_point`` are the positions, before the move, of the junctions at
    the block's start and end: the pivots about which the neighbours turn.
    """

    first: int
    last: int
    offset: np.ndarray
    rotation_vector: np.ndarray
    centre: np.ndarray
    entry_point: np.ndarray
    exit_point: np.ndarray

    def mapped(self, point: np.ndarray) -> np.ndarray:
        """``centre + R (point - centre) + offset`` of one position."""
        turn = quat.exp(self.rotation_vector)
        return self.centre + quat.rotate(turn, point - self.centre) + self.offset

    def translated(self, offset: np.ndarray) -> SegmentMove:
        """The same move for a primitive translated by ``offset`` as a whole."""
        return dataclasses.replace(
            self,
            centre=self.centre + offset,
            entry_point=self.entry_point + offset,
            exit_point=self.exit_point + offset,
        )

    def rotated(self, matrix: np.ndarray, centre: np.ndarray) -> SegmentMove:
        """The same move for a primitive rotated by ``matrix`` about ``centre`` as a whole."""

        def point(x):
            return centre + matrix @ (x - centre)

        return dataclasses.replace(
            self,
            centre=point(self.centre),
            offset=matrix @ self.offset,
            rotation_vector=matrix @ self.rotation_vector,
            entry_point=point(self.entry_point),
            exit_point=point(self.exit_point),
        )


def _minimum_jerk(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    u = np.clip(u, 0.0, 1.0)
    value = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
    slope = 30.0 * u * u * (1.0 - u) ** 2
    return value, slope


def _rising(p: np.ndarray, begin: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    value, slope = _minimum_jerk((p - begin) / length)
    return value, slope / length


def move_weight(move: SegmentMove, phase_s: np.ndarray, durations_s: np.ndarray):
    """The blend weights of ``move`` at phase times ``phase_s``.

    Returns
    -------
    dict of (N,) arrays
        ``"s"``, ``"ds"``: the translation and orientation weight and its phase derivative
        (1/s); ``"sigma"``, ``"dsigma"``: the position-rotation weight and its derivative;
        ``"inside"``: samples of the block (rigid); ``"entry"``, ``"exit"``: samples of the
        neighbour before and after it.
    """
    bounds = np.concatenate([[0.0], np.cumsum(durations_s)])
    m = durations_s.size
    p = np.asarray(phase_s, dtype=np.float64)
    out = {key: np.zeros_like(p) for key in ("s", "ds", "sigma", "dsigma")}
    inside = p >= bounds[move.first]
    if move.last + 1 < m:
        inside &= p <= bounds[move.last + 1]
    entry = np.zeros(p.shape, dtype=bool)
    exit_ = np.zeros(p.shape, dtype=bool)
    out["s"][inside] = out["sigma"][inside] = 1.0
    if move.first > 0:
        j = move.first - 1
        entry = (p >= bounds[j]) & (p < bounds[j + 1])
        heading_s = min(durations_s[j], HEADING_BLEND_S)
        out["s"][entry], out["ds"][entry] = _rising(p[entry], bounds[j], durations_s[j])
        value, slope = _rising(p[entry], bounds[j + 1] - heading_s, heading_s)
        out["sigma"][entry], out["dsigma"][entry] = value, slope
    if move.last + 1 < m:
        j = move.last + 1
        exit_ = (p > bounds[j]) & (p <= bounds[j + 1])
        heading_s = min(durations_s[j], HEADING_BLEND_S)
        value, slope = _rising(p[exit_], bounds[j], durations_s[j])
        out["s"][exit_], out["ds"][exit_] = 1.0 - value, -slope
        value, slope = _rising(p[exit_], bounds[j], heading_s)
        out["sigma"][exit_], out["dsigma"][exit_] = 1.0 - value, -slope
    out.update(inside=inside, entry=entry, exit=exit_)
    return out


def _blend_positions(move, weights, rate, y, v):
    """Positions and velocities of the neighbours (``entry`` | ``exit`` samples) blended."""
    for side, point in (("entry", move.entry_point), ("exit", move.exit_point)):
        k = weights[side]
        if not np.any(k):
            continue
        # A pure translation shifts by the offset itself (bit-exact blends).
        shift = move.mapped(point) - point if np.any(move.rotation_vector) else move.offset
        s, s_dot = weights["s"][k], weights["ds"][k] * rate[k]
        sigma, sigma_dot = weights["sigma"][k], weights["dsigma"][k] * rate[k]
        rel = y[k] - point
        if np.any(move.rotation_vector):
            turn = quat.exp(sigma[:, None] * move.rotation_vector)
            rel_rot = quat.rotate(turn, rel)
            y[k] = point + rel_rot + s[:, None] * shift
            v[k] = (
                quat.rotate(turn, v[k])
                + sigma_dot[:, None] * np.cross(move.rotation_vector, rel_rot)
                + s_dot[:, None] * shift
            )
        else:
            y[k] = y[k] + s[:, None] * shift
            v[k] = v[k] + s_dot[:, None] * shift


def apply_moves(moves, phase_s, phase_rate, durations_s, positions, velocities, q=None, w=None):
    """Apply the moves in order to positions ``(N, D)``, velocities, and optionally
    quaternions ``(N, 4)`` and angular velocities ``(N, 3)``.

    ``phase_rate`` is ``dp/dt`` (``1 / tau`` of the running segment) at each sample.
    """
    y, v = positions.copy(), velocities.copy()
    rate = np.broadcast_to(np.asarray(phase_rate, dtype=np.float64), np.shape(phase_s))
    if q is not None:
        q, w = q.copy(), w.copy()
    for move in moves:
        weights = move_weight(move, phase_s, durations_s)
        inside = weights["inside"]
        theta = move.rotation_vector
        if np.any(inside):
            if np.any(theta):
                turn = quat.exp(theta)
                rel_rot = quat.rotate(turn, y[inside] - move.centre)
                y[inside] = move.centre + rel_rot + move.offset
                v[inside] = quat.rotate(turn, v[inside])
            else:
                y[inside] = y[inside] + move.offset
        _blend_positions(move, weights, rate, y, v)
        if q is not None and np.any(theta):
            k = inside | weights["entry"] | weights["exit"]
            s, s_dot = weights["s"][k], weights["ds"][k] * rate[k]
            turn = quat.exp(s[:, None] * theta)
            q[k] = quat.multiply(turn, q[k])
            w[k] = quat.rotate(turn, w[k]) + s_dot[:, None] * theta
    return y, v, q, w


def position_turns(moves, phase_s, durations_s) -> np.ndarray:
    """The rotation (N, 4) of the moves' position maps ``dx_out / dx`` at phase times: how a
    vector in the primitive's frame turns in the output (composed in order)."""
    p = np.asarray(phase_s, dtype=np.float64)
    total = np.tile(quat.IDENTITY, (p.size, 1))
    for move in moves:
        if not np.any(move.rotation_vector):
            continue
        sigma = move_weight(move, p, durations_s)["sigma"]
        total = quat.multiply(quat.exp(sigma[:, None] * move.rotation_vector), total)
    return total
