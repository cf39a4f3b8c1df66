"""Joining primitives into one (paper Sec. III-B, eqs. 10-12)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from segdmp import quaternion as quat
from segdmp.dmp._base import SegmentedPrimitive
from segdmp.dmp._base import refit as refit_weights
from segdmp.dmp._orientation import chart_exp, chart_log

__all__ = ["join"]

# Consecutive primitives must meet: the next start within this of the previous goal.
_CONTIGUITY_TOLERANCE = 1e-6


def join(primitives: Sequence[SegmentedPrimitive], refit: bool = True):
    """Join primitives, each with its own duration, start and goal, into one.

    The joined primitive is built as eqs. 10-12 say: its duration is ``T' = sum T_j``; segment
    ``j``'s kernels are re-spaced over its own interval ``[sum_{k<j} T_k, sum_{k<=j} T_k]``
    (eq. 10) with their widths scaled by ``T_j`` (eq. 11); its weights are concatenated; and
    the reference ramps segment by segment from ``s_j = g_{j-1}`` to ``g_j`` over ``T_j`` (eq.
    12). There is one canonical system over ``T'`` and one transformation system, so the state
    (position *and velocity*) runs on continuously through every junction and nothing stops at
    an intermediate goal.

    With ``refit=True`` (default) the concatenated weights are then fitted again, by least
    squares, on the concatenated demonstrations (the primitives keep theirs), because weights
    learned for a primitive that starts at rest do not expect the velocity the previous
    segment hands over at a mid-motion junction (on the benchmark trajectory cut at 3, 6 and
    9 s: 0.96 mm RMSE with the plain concatenation, 0.007 mm refitted, as
    ``tests/test_dmp_join.py`` measures). ``refit=False``
    keeps the paper's plain concatenation, e.g. of primitives learned with the delta rule.
    (The delta rule is not used for the refit: on a joined system its iteration matrix is
    far from normal and it stalls or grows before it converges.)

    A pause stays a pause: a segment whose start equals its goal has a constant reference, and
    later segments cannot reach back in time (the system is causal), so moving a later goal
    leaves the pause's samples bit-for-bit unchanged.

    Per-segment temporal scaling is ``rollout(tau=[tau_1, ..., tau_m])``: segment ``j`` then
    takes ``tau_j T_j`` seconds; the velocity stays continuous across junctions because it is
    the integrator's state.

    Parameters
    ----------
    primitives : sequence of DMP, QuaternionDMP or CartesianDMP
        All of one class, with equal settings and dimensions; each must start where the
        previous one ends (to 1e-6). Fit them on pieces of a demonstration that share their
        boundary samples, e.g. ``t[a:b + 1]`` and ``t[b:c + 1]``.
    refit : bool
        Refit the joined weights on the demonstrations (see above).

    Returns
    -------
    The same class as the inputs, with ``n_segments = sum`` of theirs.
    """
    primitives = list(primitives)
    if not primitives:
        raise ValueError("primitives: give at least one primitive to join")
    first = primitives[0]
    kind = type(first)
    for j, p in enumerate(primitives):
        if type(p) is not kind:
            raise TypeError(
                f"primitives[{j}]: is a {type(p).__name__}, primitives[0] a {kind.__name__};"
                " join primitives of one kind"
            )
        if p.settings != first.settings:
            raise ValueError(f"primitives[{j}]: has different settings from primitives[0]")
        if p.moves:
            raise ValueError(
                f"primitives[{j}]: has segment moves; join the primitives first, then move "
                "segments of the joined one"
            )
        if p.system.n_dims != first.system.n_dims:
            raise ValueError(
                f"primitives[{j}]: has {p.system.n_dims} dimensions, primitives[0] "
                f"{first.system.n_dims}"
            )
    has_chart = hasattr(first, "start_wxyz")
    rot = slice(first.system.n_dims - 3, first.system.n_dims) if has_chart else None

    # Goals and demonstrations in the first primitive's coordinates.
    goals, values, times = [], [], []
    offset = 0.0
    for j, p in enumerate(primitives):
        g = p.system.goals.copy()
        demo = None if p.demo_values is None else p.demo_values.copy()
        if has_chart:
            absolute = chart_exp(g[:, rot], p.start_wxyz)
            g[:, rot] = chart_log(quat.make_continuous(absolute), first.start_wxyz)
            if demo is not None:
                demo[:, rot] = chart_log(chart_exp(demo[:, rot], p.start_wxyz), first.start_wxyz)
        if j > 0:
            _check_contiguous(j, primitives[j - 1], p, has_chart, rot)
        goals.append(g)
        if demo is not None and p.demo_t_s is not None:
            skip = 0 if j == 0 else 1  # the shared boundary sample is already there
            times.append(p.demo_t_s[skip:] + offset)
            values.append(demo[skip:])
        offset += p.duration_s
    goals = np.vstack(goals)
    if has_chart:  # keep every goal's rotation vector on the demonstration's branch
        goals[:, rot] = _unwrap_goals(goals[:, rot], values, times, primitives, rot)
    system = first.system.replace(
        durations_s=np.concatenate([p.system.durations_s for p in primitives]),
        goals=goals,
        weights=np.vstack([p.system.weights for p in primitives]),
    )
    have_demos = len(values) == len(primitives)
    joined = dataclasses.replace(
        first,
        system=system,
        demo_t_s=np.concatenate(times) if have_demos else None,
        demo_values=np.vstack(values) if have_demos else None,
    )
    if not refit:
        return joined
    if not have_demos:
        raise ValueError("refit: every primitive needs its demonstration; use refit=False")
    return refit_weights(joined)


def _unwrap_goals(goal_eta, values, times, primitives, rot):
    """Goal coordinates taken from the continuous demonstration where one is available."""
    if len(values) != len(primitives):
        return goal_eta
    out = goal_eta.copy()
    demo = np.vstack(values)
    t = np.concatenate(times)
    ends = np.cumsum(np.concatenate([p.system.durations_s for p in primitives]))
    k = np.searchsorted(t, ends - 1e-9).clip(0, t.size - 1)
    # Same rotation, possibly a different turn: take the demonstration's value at segment ends.
    for j, idx in enumerate(k):
        if quat.angle_between(quat.exp(demo[idx, rot]), quat.exp(out[j])) < 1e-6:
            out[j] = demo[idx, rot]
    return out


def _check_contiguous(j, previous, current, has_chart, rot) -> None:
    end = previous.system.goals[-1]
    begin = current.system.start
    dims = slice(None) if not has_chart else slice(0, rot.start)
    gap = float(np.max(np.abs(end[dims] - begin[dims]), initial=0.0))
    if has_chart:
        end_q = chart_exp(end[None, rot], previous.start_wxyz)[0]
        gap = max(gap, float(quat.angle_between(end_q, current.start_wxyz)))
    if gap > _CONTIGUITY_TOLERANCE:
        raise ValueError(
            f"primitives[{j}]: starts {gap:.3g} away from where primitives[{j - 1}] ends; "
            "joined primitives must be contiguous (fit them on pieces that share a sample)"
        )
