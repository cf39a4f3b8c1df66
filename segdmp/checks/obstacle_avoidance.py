"""Checkers for notebook 09, obstacle avoidance: the course report's repulsive force (eq. 1).

>>> from segdmp.checks import obstacle_avoidance
>>> obstacle_avoidance.check_repulsive_force(repulsive_force)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from segdmp.checks._core import Mismatch, checker

__all__ = ["check_repulsive_force"]

# The library switches the field off within 1 mm of a point obstacle (the direction is
# undefined there); the cases stay clear of that.
_MIN_DISTANCE_M = 0.002


@checker("repulsive force (report eq. 1)")
def check_repulsive_force(repulsive_force: Callable) -> str:
    """Check ``repulsive_force(position_m, obstacle_m, gamma, influence_m) -> (3,)``.

    Eq. 1 of the course report: ``F = gamma (1 / d^2) (1 - d / r)^2`` along the unit vector from
    the obstacle to the position, for ``d < r``, and 0 outside the influence radius. The
    reference is :class:`segdmp.dmp.ObstacleField` with one point obstacle, on random positions
    inside and outside the radius.
    """
    from segdmp.dmp import ObstacleField

    rng = np.random.default_rng(10)
    inside = outside = 0
    for gamma, radius in ((0.5, 0.12), (500.0, 0.12), (2.0, 0.05)):
        obstacle = rng.uniform(-0.5, 0.5, 3)
        field = ObstacleField(obstacle[None, :], radii_m=0.0, influence_m=radius, gain=gamma)
        for _ in range(12):
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
            distance = rng.uniform(_MIN_DISTANCE_M, 1.8 * radius)
            position = obstacle + distance * direction
            got = np.asarray(
                repulsive_force(position.copy(), obstacle.copy(), gamma, radius), dtype=float
            )
            want = field.acceleration(position)
            if got.shape != (3,):
                raise Mismatch(
                    f"you returned shape {got.shape}, expected (3,)",
                    "return the force vector: magnitude times the unit vector",
                )
            if not np.allclose(got, want, rtol=1e-9, atol=1e-12):
                where = "inside" if distance < radius else "outside"
                raise Mismatch(
                    f"at d = {distance * 1000:.1f} mm ({where} r = {radius * 1000:.0f} mm, "
                    f"gamma = {gamma:g}): got {np.round(got, 6).tolist()}, expected "
                    f"{np.round(want, 6).tolist()}",
                    _hint(got, want, distance, radius),
                )
            if distance < radius:
                inside += 1
            else:
                outside += 1
    return (
        f"matches segdmp.dmp.ObstacleField at {inside} points inside and {outside} outside "
        "the influence radius"
    )


def _hint(got: np.ndarray, want: np.ndarray, distance: float, radius: float) -> str:
    if distance >= radius:
        return "outside the influence radius (d >= r) the force is exactly 0"
    if np.allclose(got, -want):
        return "the force pushes away: its direction is (position - obstacle) / d"
    if np.linalg.norm(want) > 0:
        ratio = np.linalg.norm(got) / np.linalg.norm(want)
        if np.isclose(ratio, 1.0 / (1.0 - distance / radius)):
            return (
                "eq. 1 squares the fall-off term: (1 - d / r)**2 (the report's listing forgot it)"
            )
    return "magnitude gamma / d**2 * (1 - d / r)**2, with d the distance to the obstacle centre"
