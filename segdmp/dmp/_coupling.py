"""Coupling terms for stepping a primitive in a control loop.

Two kinds, as the paper and the course report use them:

- *acceleration* couplings are added to the transformation system's acceleration ``y''``
  (obstacle avoidance, :class:`ObstacleField` and :class:`ObstacleGradientField`);
- the *output* coupling :class:`ForceCoupling` adds a force/torque P-controller to the
  setpoint after the DMP (paper eqs. 13-14).

:func:`minimum_clearance` measures what the obstacle terms are for.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp import quaternion as quat
from segdmp.dmp import _validate as check

__all__ = ["ObstacleField", "ObstacleGradientField", "ForceCoupling", "minimum_clearance"]


def _obstacles(centres_m, radii_m) -> tuple[np.ndarray, np.ndarray]:
    centres = np.atleast_2d(np.asarray(centres_m, dtype=np.float64))
    if centres.ndim != 2 or centres.shape[1] != 3:
        raise check.DMPInputError(f"centres_m: must have shape (K, 3), got {centres.shape}")
    check.finite(centres, "centres_m")
    radii = np.broadcast_to(np.asarray(radii_m, dtype=np.float64), (centres.shape[0],)).copy()
    check.finite(radii, "radii_m")
    if np.any(radii < 0):
        raise check.DMPInputError("radii_m: obstacle radii must be >= 0 m")
    return centres, radii


def minimum_clearance(positions_m, obstacle_centres_m, radii_m) -> float:
    """Smallest distance (m) from any position to the surface of any spherical obstacle.

    Negative when a position is inside an obstacle.

    Parameters
    ----------
    positions_m : (N, 3) array
    obstacle_centres_m : (K, 3) array
    radii_m : float or (K,) array
    """
    p = np.atleast_2d(np.asarray(positions_m, dtype=np.float64))
    if p.ndim != 2 or p.shape[1] != 3:
        raise check.DMPInputError(f"positions_m: must have shape (N, 3), got {p.shape}")
    check.finite(p, "positions_m")
    centres, radii = _obstacles(obstacle_centres_m, radii_m)
    distance = np.linalg.norm(p[:, None, :] - centres[None, :, :], axis=2) - radii[None, :]
    return float(np.min(distance))


def _clearance_and_direction(position, centres, radii):
    diff = np.asarray(position, dtype=np.float64)[None, :] - centres
    dist = np.linalg.norm(diff, axis=1)
    direction = diff / np.maximum(dist, 1e-12)[:, None]
    return dist - radii, direction


@dataclasses.dataclass(frozen=True, eq=False)
class _SphereObstacles:
    """Spherical obstacles with an influence radius: what both repulsive fields share."""

    centres_m: np.ndarray
    radii_m: np.ndarray | float = 0.0
    influence_m: float = 0.12
    gain: float = 0.5

    def __post_init__(self) -> None:
        centres, radii = _obstacles(self.centres_m, self.radii_m)
        object.__setattr__(self, "centres_m", centres)
        object.__setattr__(self, "radii_m", radii)
        check.positive(self.influence_m, "influence_m")
        check.positive(self.gain, "gain")

    def _active(self, position_m):
        """Clearances ``d`` (safe to divide by), unit directions ``n``, and which act.

        An obstacle acts within its influence radius and beyond 1 mm of its surface (the
        report's field switches off below 1 mm too, where ``1 / d^2`` would explode).
        """
        d, n = _clearance_and_direction(position_m, self.centres_m, self.radii_m)
        active = (d > 1e-3) & (d < self.influence_m)
        return np.where(active, d, 1.0), n, active


@dataclasses.dataclass(frozen=True, eq=False)
class ObstacleField(_SphereObstacles):
    """Potential-field repulsion of the course report, eq. 1, as an acceleration.

    ``a = sum_k gamma (1 / d_k^2) (1 - d_k / rho)^2 n_k`` for ``0 < d_k < rho``, where ``d_k``
    is the clearance to obstacle ``k``'s surface (its centre for radius 0, as in the report),
    ``n_k`` the unit vector from the obstacle to the position and ``rho`` the influence
    radius. (The report's listing drops the square on ``1 - d / rho``; eq. 1 keeps it, so
    does this.) The report adds ``F dt^2`` to the position at each step; here the same ``F`` is
    an acceleration of the transformation system, so it does not depend on the step size.

    Parameters
    ----------
    centres_m : (K, 3) array
    radii_m : float or (K,) array
        Obstacle radii, m (0 for point obstacles).
    influence_m : float
        ``rho``, m; default 0.12 (the report's).
    gain : float
        ``gamma``, m^3/s^2; default 0.5.
    """

    def acceleration(self, position_m, velocity_mps=None) -> np.ndarray:
        """Repulsive acceleration (3,) at ``position_m``, m/s^2."""
        safe, n, active = self._active(position_m)
        magnitude = np.where(active, self.gain / safe**2 * (1.0 - safe / self.influence_m) ** 2, 0)
        return np.sum(magnitude[:, None] * n, axis=0)


@dataclasses.dataclass(frozen=True, eq=False)
class ObstacleGradientField(_SphereObstacles):
    """The gradient of a repulsive potential (Khatib's FIRAS), as an acceleration.

    ``U = sum_k (eta / 2) (1 / d_k - 1 / rho)^2`` for ``d_k < rho`` (0 outside), and
    ``a = -grad U = sum_k eta (1 / d_k - 1 / rho) / d_k^2 n_k``: a conservative field, zero
    with zero slope at the influence boundary and unbounded at the surface.

    Parameters
    ----------
    centres_m, radii_m, influence_m
        As :class:`ObstacleField`.
    gain : float
        ``eta``, m^4/s^2; default 0.05.
    """

    gain: float = 0.05

    def potential(self, position_m) -> float:
        """``U`` at ``position_m``, m^2/s^2."""
        safe, _, active = self._active(position_m)
        return float(
            np.sum(np.where(active, 0.5 * self.gain * (1 / safe - 1 / self.influence_m) ** 2, 0))
        )

    def acceleration(self, position_m, velocity_mps=None) -> np.ndarray:
        """``-grad U`` (3,) at ``position_m``, m/s^2."""
        safe, n, active = self._active(position_m)
        magnitude = np.where(active, self.gain * (1 / safe - 1 / self.influence_m) / safe**2, 0)
        return np.sum(magnitude[:, None] * n, axis=0)


@dataclasses.dataclass(frozen=True)
class ForceCoupling:
    """Force/torque P-controller at the DMP's output, paper eqs. 13-14.

    ``y_SP = y_DMP + K_F q {0, F} q^-1``: the measured tool-frame force rotated into the base
    frame by the current orientation ``q`` and scaled by ``K_F``. Eq. 14 adds
    ``K_M q {0, M} q^-1`` to the quaternion; read as the small rotation it stands for, it is
    applied through the exponential map, ``q_SP = exp(K_M q M q^-1) q_DMP``, so the setpoint
    stays a unit quaternion (to first order the two agree).

    The same object drives a :class:`segdmp.dmp.Runner` and the simulated cell
    (:func:`segdmp.sim.execute`, which low-passes the wrench at 2 Hz first and takes it about
    the held part's leading point, see :class:`segdmp.sim.ForceControlled`).

    Parameters
    ----------
    gain_m_per_N : float
        ``K_F``, metres of setpoint offset per newton (compliance); default 8e-5 (0.08 mm/N).
        In contact the setpoint loop closes through the arm's stiffness ``k``; its gain per
        control period is ``K_F k alpha`` for a low-pass filter whose per-sample factor is
        ``alpha``. The simulated UR5 is 45-63 kN/m along its stiffest axis
        (:func:`segdmp.sim.tcp_stiffness`): the default keeps the loop's gain at 0.5 behind the
        cell's 2 Hz filter (alpha = 0.096), where 5e-5 behind a 20 Hz filter (gain 2.3) rang
        and jammed (see :class:`segdmp.sim.ForceControlled`).
    gain_rad_per_Nm : float
        ``K_M``, radians per newton metre; default 1e-3 rad/(N m), per-period gain
        ``K_M k_rot alpha`` with the wrist's 0.9-2 kN m/rad. (The paper tuned its gains
        empirically; ``bench/force_control.py`` sweeps them in the cell.)
    start_s, end_s : float or None
        Apply the controller only in this time window of the trajectory (e.g. the insertion
        segment); None means from the start / to the end.
    """

    gain_m_per_N: float = 8e-5
    gain_rad_per_Nm: float = 1e-3
    start_s: float | None = None
    end_s: float | None = None

    def __post_init__(self) -> None:
        for name in ("gain_m_per_N", "gain_rad_per_Nm"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise check.DMPInputError(
                    f"ForceCoupling.{name} must be finite and >= 0, got {value}"
                )
        for name in ("start_s", "end_s"):
            value = getattr(self, name)
            if value is not None and not np.isfinite(value):
                raise check.DMPInputError(f"ForceCoupling.{name} must be finite, got {value}")
        if self.start_s is not None and self.end_s is not None and self.end_s < self.start_s:
            raise check.DMPInputError(
                f"ForceCoupling window ends before it starts: {self.start_s} > {self.end_s}"
            )

    def within(self, start_s: float | None, end_s: float | None) -> ForceCoupling:
        """The same gains, acting only from ``start_s`` to ``end_s`` (e.g. the insertion)."""
        return dataclasses.replace(self, start_s=start_s, end_s=end_s)

    def active(self, t_s: float) -> bool:
        """Is the controller on at trajectory time ``t_s``?"""
        return (self.start_s is None or t_s >= self.start_s) and (
            self.end_s is None or t_s <= self.end_s
        )

    def offset(self, quaternion_wxyz, force_N, torque_Nm) -> tuple[np.ndarray, np.ndarray]:
        """The controller's correction for a tool-frame wrench at orientation ``q``:
        ``(K_F q F q^-1, exp(K_M q M q^-1))``, a base-frame shift (m) and a unit turn
        quaternion to put in front of the setpoint's orientation."""
        f = check.vector(force_N, 3, "force_N")
        m = check.vector(torque_Nm, 3, "torque_Nm")
        q = np.asarray(quaternion_wxyz, dtype=np.float64)
        return self.gain_m_per_N * quat.rotate(q, f), quat.exp(
            self.gain_rad_per_Nm * quat.rotate(q, m)
        )

    def setpoint(self, position_m, quaternion_wxyz, force_N, torque_Nm):
        """``(y_SP, q_SP)`` for a DMP pose and a tool-frame wrench (the time window is the
        caller's: see :meth:`active`)."""
        shift, turn = self.offset(quaternion_wxyz, force_N, torque_Nm)
        q = np.asarray(quaternion_wxyz, dtype=np.float64)
        return np.asarray(position_m) + shift, quat.multiply(turn, q)
