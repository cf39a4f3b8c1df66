"""Checkers for notebook 09, obstacle avoidance: the report's repulsive force (eq. 1) and the
repulsion as the gradient of a potential.

>>> from segdmp.checks import obstacle_avoidance
>>> obstacle_avoidance.check_repulsive_force(repulsive_force)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from segdmp.checks._core import Mismatch, checker

__all__ = ["check_repulsive_force", "check_potential_gradient"]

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


@checker("the repulsion as a potential's gradient")
def check_potential_gradient(potential_acceleration: Callable) -> str:
    """Check ``potential_acceleration(position_m, obstacle_m, eta, influence_m) -> (3,)``.

    For one point obstacle, ``U = (eta / 2) (1 / d - 1 / rho)^2`` for ``d < rho`` (0 outside),
    and the acceleration is ``-grad U = eta (1 / d - 1 / rho) / d^2 n`` with ``n`` the unit
    vector from the obstacle to the position. The reference is
    :class:`segdmp.dmp.ObstacleGradientField` with radius 0.
    """
    from segdmp.dmp import ObstacleGradientField

    rng = np.random.default_rng(12)
    inside = outside = 0
    for eta, rho in ((0.05, 0.12), (0.5, 0.06), (0.01, 0.2)):
        obstacle = rng.uniform(-0.5, 0.5, 3)
        field = ObstacleGradientField(obstacle[None, :], radii_m=0.0, influence_m=rho, gain=eta)
        for _ in range(12):
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
            d = rng.uniform(_MIN_DISTANCE_M, 1.6 * rho)
            position = obstacle + d * direction
            got = np.asarray(
                potential_acceleration(position.copy(), obstacle.copy(), eta, rho), dtype=float
            )
            if got.shape != (3,):
                raise Mismatch(
                    f"you returned shape {got.shape}, expected (3,)",
                    "return the acceleration vector: magnitude times the unit vector",
                )
            want = field.acceleration(position)
            if np.allclose(got, want, rtol=1e-9, atol=1e-12):
                if d < rho:
                    inside += 1
                else:
                    outside += 1
                continue
            where = "inside" if d < rho else "outside"
            raise Mismatch(
                f"at d = {1000 * d:.1f} mm ({where} rho = {1000 * rho:.0f} mm, eta = {eta:g}): "
                f"got {np.round(got, 6).tolist()}, expected {np.round(want, 6).tolist()}",
                _gradient_hint(got, want, d, rho, eta),
            )
    return (
        f"-grad U matches segdmp.dmp.ObstacleGradientField at {inside} points inside and "
        f"{outside} outside the influence radius"
    )


def _gradient_hint(got, want, d, rho, eta) -> str:
    if d >= rho:
        return "outside the influence radius U is 0, and so is its gradient"
    if np.allclose(got, -want):
        return "the acceleration is MINUS the gradient: it points away from the obstacle"
    size = np.linalg.norm(got)
    for value, hint in (
        (
            0.5 * eta * (1 / d - 1 / rho) ** 2,
            "that is U itself; differentiate it with respect to d",
        ),
        (eta * (1 / d - 1 / rho), "the chain rule: d(1/d)/dd = -1/d^2 multiplies (1/d - 1/rho)"),
        (eta * (1 / d - 1 / rho) / d, "d(1/d)/dd is -1/d^2, not -1/d"),
    ):
        if np.isclose(size, value, rtol=1e-9):
            return hint
    return "-grad U = eta (1/d - 1/rho) / d**2 times (position - obstacle) / d"
