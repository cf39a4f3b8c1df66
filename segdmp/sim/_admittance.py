"""Admittance control for kinesthetic teaching: the robot yields to the wrench on its tool.

Per axis the commanded velocity obeys ``M v' + D v = F`` (translation: M = 2 kg, D = 80 N s/m;
rotation about the compliance centre: 0.05 kg m^2, 10 N m s/rad). With the wrench held over a
control period T the law is integrated exactly (explicit Euler diverges once D T / M > 2):

    a = exp(-D T / M)
    v[k+1] = a v[k] + (1 - a) F / D
    x[k+1] = x[k] + T F / D + (M / D) (1 - a) (v[k] - F / D)

The input is the gravity-compensated wrench, low-passed at 40 Hz (exact first-order
discretisation) with a 0.5 N / 0.02 N m soft deadband so the sensor noise does not make the
robot drift. A 10 N push settles at 10 / 80 = 0.125 m/s.

Stability in rigid contact: the arm's own stiffness K closes a loop whose gain per period is
``T K / D``. With the torque-mode arm (~4.5 kN/m, ~500 N m/rad at the wrist) that is 0.45 for
translation and 0.4 for rotation. Less damping (50 N s/m and 3 N m s/rad give 0.7 and 1.3)
plus the filter's lag makes a peg pressed into its bore oscillate until the simulation blows
up; the filter runs at 40 Hz for the same reason (less lag in the loop).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ["AdmittanceParameters", "Admittance"]


@dataclasses.dataclass(frozen=True)
class AdmittanceParameters:
    mass_kg: float = 2.0
    damping_Nspm: float = 80.0
    inertia_kgm2: float = 0.05
    rotational_damping_Nmspr: float = 10.0
    cutoff_hz: float = 40.0
    deadband_N: float = 0.5
    deadband_Nm: float = 0.02


def _soft_deadband(vector: np.ndarray, width: float) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    if norm <= width:
        return np.zeros_like(vector)
    return vector * (1.0 - width / norm)


class Admittance:
    """Exact-discretised 6-D admittance ``M v' + D v = F`` (see the module docstring)."""

    def __init__(self, period_s: float, parameters: AdmittanceParameters | None = None) -> None:
        self.parameters = params = parameters or AdmittanceParameters()
        self.period_s = float(period_s)
        mass = np.array([params.mass_kg] * 3 + [params.inertia_kgm2] * 3)
        damping = np.array([params.damping_Nspm] * 3 + [params.rotational_damping_Nmspr] * 3)
        self._a = np.exp(-damping * self.period_s / mass)
        self._m_over_d = mass / damping
        self._damping = damping
        self._alpha = 1.0 - math.exp(-2.0 * math.pi * params.cutoff_hz * self.period_s)
        self.velocity = np.zeros(6)
        self.filtered = np.zeros(6)

    def update(self, wrench: np.ndarray) -> np.ndarray:
        """Feed one wrench sample (base frame, at the compliance centre); return the 6-D
        displacement ``[dx, dy, dz, rx, ry, rz]`` to add to the commanded pose this period."""
        self.filtered += self._alpha * (np.asarray(wrench, dtype=np.float64) - self.filtered)
        params = self.parameters
        drive = np.concatenate(
            [
                _soft_deadband(self.filtered[:3], params.deadband_N),
                _soft_deadband(self.filtered[3:], params.deadband_Nm),
            ]
        )
        steady = drive / self._damping
        displacement = self.period_s * steady + self._m_over_d * (1.0 - self._a) * (
            self.velocity - steady
        )
        self.velocity = self._a * self.velocity + (1.0 - self._a) * steady
        return displacement
