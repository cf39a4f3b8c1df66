"""Checkers for notebook 07, generalization failures: the Wilson interval, a spiral search's path.

>>> from segdmp.checks import generalization_failures
>>> generalization_failures.check_wilson_interval(wilson)  # doctest: +SKIP
>>> generalization_failures.check_spiral_points(spiral_points)  # doctest: +SKIP
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from segdmp._stats import wilson_interval
from segdmp.checks._core import Mismatch, checker

__all__ = ["check_wilson_interval", "check_spiral_points"]

_COUNTS = ((14, 20), (20, 20), (0, 20), (67, 100), (41, 100), (1, 3), (27, 27), (5, 10))


def _wald(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    p = k / n
    half = z * math.sqrt(p * (1 - p) / n)
    return p - half, p + half


@checker("the Wilson interval")
def check_wilson_interval(wilson: Callable) -> str:
    """Check ``wilson(k, n) -> (low, high)``, the 95 % Wilson score interval of ``k / n``.

    ``(p + z^2 / 2n +- z sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n)`` with ``p = k / n``
    and ``z = 1.96``; the reference is :func:`segdmp._stats.wilson_interval`. The counts
    include 0 and n successes, where the Wald interval ``p +- z sqrt(p (1 - p) / n)`` collapses
    to a point.
    """
    for k, n in _COUNTS:
        want = wilson_interval(k, n)
        got = wilson(k, n)
        try:
            low, high = (float(v) for v in got)
        except (TypeError, ValueError):
            raise Mismatch(
                f"wilson({k}, {n}) returned {got!r}",
                "return two numbers, (low, high), as fractions of 1",
            ) from None
        if np.allclose((low, high), want, atol=5e-4):
            continue
        message = (
            f"wilson({k}, {n}) = ({low:.4f}, {high:.4f}), expected ({want[0]:.4f}, {want[1]:.4f})"
        )
        if np.allclose((low, high), _wald(k, n), atol=5e-4):
            hint = (
                "that is the Wald interval p +- z sqrt(p(1-p)/n); Wilson's is centred on "
                "(k + z^2/2) / (n + z^2) and never collapses to a point at 0 or n successes"
            )
        elif np.allclose((low / 100, high / 100), want, atol=5e-4):
            hint = "give the bounds as fractions of 1, not percent"
        elif np.allclose((low, high), wilson_interval(k, n, z=1.645), atol=5e-4):
            hint = "z = 1.645 gives the 90 % interval; the 95 % interval takes z = 1.96"
        elif low > high:
            hint = "return (low, high): the lower bound first"
        else:
            hint = (
                "p = k / n; centre (p + z^2/(2n)) / (1 + z^2/n); half-width on the same denominator"
            )
        raise Mismatch(message, hint)
    return f"matches the 95 % Wilson interval on {len(_COUNTS)} counts, 0 and n successes included"


def _reference_spiral(pitch_m: float, n_turns: float, points_per_turn: int) -> np.ndarray:
    theta = np.arange(int(round(n_turns * points_per_turn)) + 1) * (2 * math.pi / points_per_turn)
    radius = pitch_m * theta / (2 * math.pi)
    return np.stack([radius * np.cos(theta), radius * np.sin(theta)], axis=1)


@checker("the spiral search's path")
def check_spiral_points(spiral_points: Callable) -> str:
    """Check ``spiral_points(pitch_m, n_turns, points_per_turn) -> (N, 2)``.

    An Archimedean spiral ``r = p theta / (2 pi)`` from its centre, ``theta`` in equal steps of
    ``2 pi / points_per_turn`` from 0 through ``n_turns`` turns (``N = n_turns points_per_turn
    + 1`` points), the point ``(r cos theta, r sin theta)``: the radius grows by one pitch per
    turn, as :func:`segdmp.sim.spiral_offsets` (which walks the same spiral at a constant speed
    instead of a constant angle step).
    """
    for pitch, turns, per_turn in ((3.6e-4, 3, 24), (8e-4, 2.5, 40), (1e-3, 1, 8)):
        want = _reference_spiral(pitch, turns, per_turn)
        got = np.asarray(spiral_points(pitch, turns, per_turn), dtype=float)
        if got.shape != want.shape:
            raise Mismatch(
                f"spiral_points({pitch:g}, {turns}, {per_turn}) has shape {got.shape}, expected "
                f"{want.shape}",
                "one (x, y) row per angle step, from theta = 0 to theta = 2 pi n_turns inclusive",
            )
        if np.allclose(got, want, atol=1e-9):
            continue
        last, expected = (np.round(v[-1] * 1e3, 4).tolist() for v in (got, want))
        message = (
            f"spiral_points({pitch:g}, {turns}, {per_turn}): the last point is {last} mm, "
            f"expected {expected} mm"
        )
        radius = np.hypot(got[:, 0], got[:, 1])
        if np.allclose(got[:, ::-1], want, atol=1e-9):
            hint = "x is r cos(theta), y is r sin(theta): the spiral leaves its centre along +x"
        elif np.allclose(radius, np.hypot(want[:, 0], want[:, 1]) * 2 * math.pi, rtol=1e-6):
            hint = "r = p theta / (2 pi): after one turn (theta = 2 pi) the radius is one pitch"
        elif np.allclose(radius[-1], pitch * turns, rtol=1e-6):
            hint = "the radius is right; the angle is in radians, theta = k 2 pi / points_per_turn"
        else:
            hint = "theta_k = k 2 pi / points_per_turn, r_k = p theta_k / (2 pi)"
        raise Mismatch(message, hint)
    return "an Archimedean spiral, one pitch per turn, from the centre along +x"
