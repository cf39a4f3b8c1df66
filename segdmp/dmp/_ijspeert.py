"""The Ijspeert-style discrete DMP (as pydmps implements it), the comparison baseline."""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp._threads import single_threaded
from segdmp.dmp import _validate as check
from segdmp.dmp._canonical import ExponentialCanonical
from segdmp.dmp._kernels import PhaseKernels
from segdmp.dmp._results import Trajectory
from segdmp.dmp._transformation import SpringDamper

__all__ = ["IjspeertDMP"]


@dataclasses.dataclass(frozen=True, eq=False)
class IjspeertDMP:
    """Discrete DMP with an exponential phase and a goal-scaled forcing term (Ijspeert 2013).

    ``tau^2 y'' = alpha_z (beta_z (g - y) - tau y') + f(x) x (g - y_0)``, ``x = exp(-alpha_x t /
    T)``, ``f`` a normalised sum of Gaussians in ``x`` (pydmps' centres and widths). The goal
    is a constant (no ramp) and the forcing term decays with the phase from the first sample.

    Scaling by ``g - y_0`` makes a new goal stretch the learned shape; it also divides by
    ``g - y_0`` when learning. pydmps 0.2 nudges an equal start and goal 1e-4 apart and
    divides by that (``bench/dmp_peers.py`` prints its z weights, 2500 times the others), so a
    goal moved 5 cm multiplies that forcing term by 500 and the rollout diverges. Here a
    dimension whose demonstrated ``|g - y_0|`` is at most ``min_amplitude`` (default 1e-6 of
    the demonstration's units) is learned and replayed with scale 1 instead: its shape is
    reproduced, and kept as learned (not stretched) when the goal moves.

    Defaults: ``alpha_z = 25``, ``beta_z = alpha_z / 4`` (critically damped) and ``alpha_x =
    ln 100`` (``x(T) = 0.01``), all per unit of normalised time ``t / T`` as in pydmps; in
    seconds the spring is ``K = alpha_z beta_z / T^2`` and the damping ``D = alpha_z / T``.
    Derivatives for the forcing target are finite differences (:func:`numpy.gradient`);
    integration is the same exact scheme as :class:`DMP`.
    """

    start: np.ndarray
    goal: np.ndarray
    weights: np.ndarray
    scale_dims: np.ndarray
    duration_s: float
    demo_t_s: np.ndarray
    n_kernels: int = 50
    alpha_z: float = 25.0
    alpha_x: float = float(np.log(100.0))
    min_amplitude: float = 1e-6

    @property
    def beta_z(self) -> float:
        return self.alpha_z / 4.0

    def _spring(self) -> SpringDamper:
        t = self.duration_s
        return SpringDamper(self.alpha_z * self.beta_z / t**2, self.alpha_z / t)

    @classmethod
    @single_threaded
    def fit(
        cls,
        t_s,
        y,
        n_kernels: int = 50,
        *,
        alpha_z: float = 25.0,
        alpha_x: float = float(np.log(100.0)),
        min_amplitude: float = 1e-6,
    ) -> IjspeertDMP:
        """Learn by least squares on the forcing target from finite-difference derivatives."""
        t = check.times(t_s, "t_s", demonstration=True)
        values = check.samples(y, t.size, "y")
        t_rel = t - t[0]
        duration = float(t_rel[-1])
        start, goal = values[0].copy(), values[-1].copy()
        amplitude = goal - start
        scaled = np.abs(amplitude) > min_amplitude
        vel = np.gradient(values, t_rel, axis=0)
        acc = np.gradient(vel, t_rel, axis=0)
        k = alpha_z * alpha_z / 4.0 / duration**2
        d = alpha_z / duration
        f_target = acc - k * (goal - values) + d * vel
        x = ExponentialCanonical(alpha_x).value(t_rel, duration)
        basis = PhaseKernels(n_kernels).normalised(x, alpha_x) * x[:, None]
        scale = np.where(scaled, amplitude, 1.0)
        normal = basis.T @ basis
        lam = 1e-10 * np.trace(normal) / n_kernels
        weights = np.linalg.solve(normal + lam * np.eye(n_kernels), basis.T @ (f_target / scale))
        return cls(
            start,
            goal,
            weights,
            scaled,
            duration,
            t_rel,
            n_kernels,
            alpha_z,
            alpha_x,
            min_amplitude,
        )

    @single_threaded
    def rollout(self, t_s=None, start=None, goal=None, tau: float = 1.0) -> Trajectory:
        """Integrate with an optional new start, goal and temporal scaling ``tau``."""
        tau = check.positive(tau, "tau")
        n = self.start.size
        y0 = self.start if start is None else check.vector(start, n, "start")
        g = self.goal if goal is None else check.vector(goal, n, "goal")
        if t_s is None:
            dt = float(np.median(np.diff(self.demo_t_s)))
            t = np.arange(int(np.floor(self.duration_s * tau / dt + 1e-9)) + 1) * dt
        else:
            t = check.times(t_s, "t_s")
        t_rel = t - t[0]
        x = ExponentialCanonical(self.alpha_x).value(t_rel / tau, self.duration_s)
        basis = PhaseKernels(self.n_kernels).normalised(x, self.alpha_x) * x[:, None]
        scale = np.where(self.scale_dims, g - y0, 1.0)
        spring = self._spring()
        f = (basis @ self.weights) * scale[None, :]
        u = spring.stiffness * g[None, :] + f
        y, v = spring.integrate(t_rel, u, np.full(t.size - 1, tau), y0, np.zeros(n))
        return Trajectory(t=t, y=y, velocities=v)
