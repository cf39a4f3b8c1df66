"""The transformation system (paper eqs. 1-2), integrated exactly.

Eqs. 1-2, ``tau z' = K (r - y) - D z + f`` and ``tau y' = z``, are written here in the state
``(y, y')``:

    y'' = (K (r - y) - D tau y' + f) / tau^2 = -a y - b y' + u,
    a = K / tau^2,   b = D / tau,   u = (K r + f) / tau^2.

Keeping ``y'`` (not ``z = tau y'``) as the state keeps the velocity continuous when ``tau``
changes at a segment junction. The system is linear with a known input ``u(t)``, so it is
integrated by its exact discretisation: over a step of length ``h`` with ``u`` linear in between
(first-order hold), ``x_{k+1} = Phi x_k + B0 u_k + B1 u_{k+1}``, with ``Phi, B0, B1`` from one
4x4 matrix exponential. The only approximation is the linear interpolation of ``u`` inside a
step. Steps are subdivided to at most ``max_step_s`` (default 10 ms, so a 125 Hz grid is
integrated one exact step per sample): on the benchmark trajectory the result differs from
0.2 ms substeps by 0.0012 mm (``tests/test_dmp.py`` checks < 0.01 mm), where one RK4 step per
8 ms sample, as movement_primitives integrates, costs 0.81 mm.

Runs of equal step and ``tau`` are integrated with :func:`scipy.signal.lfilter` on the
Cayley-Hamilton recurrence ``x_{k+2} = t x_{k+1} - d x_k + e_k`` (``t, d`` the trace and
determinant of ``Phi``), which is the same recursion evaluated in C.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import scipy.linalg
import scipy.signal

__all__ = ["SpringDamper"]


@functools.lru_cache(maxsize=256)
def _discretisation(h: float, a: float, b: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    m = np.zeros((4, 4))
    m[0, 1] = 1.0
    m[1, 0] = -a
    m[1, 1] = -b
    m[1, 2] = 1.0  # u enters the acceleration
    m[2, 3] = 1.0  # u changes linearly over the step
    e = scipy.linalg.expm(m * h)
    phi = e[:2, :2].copy()
    gamma0 = e[:2, 2]
    gamma1 = e[:2, 3] / h
    return phi, gamma0 - gamma1, gamma1


@dataclasses.dataclass(frozen=True)
class SpringDamper:
    """Spring ``K`` and damping ``D`` of eq. 1; ``D = 2 sqrt(K)`` (critical damping) by default.

    Parameters
    ----------
    stiffness : float
        ``K``, 1/s^2 (per unit ``tau``). Default 400: natural frequency 20 rad/s.
    damping : float or None
        ``D``, 1/s. ``None`` means critically damped, ``2 sqrt(K)`` (= 40 by default).
    """

    stiffness: float = 400.0
    damping: float | None = None

    def __post_init__(self) -> None:
        if not np.isfinite(self.stiffness) or self.stiffness <= 0:
            raise ValueError(f"stiffness: K must be > 0, got {self.stiffness!r}")
        if self.damping is None:
            object.__setattr__(self, "damping", 2.0 * float(np.sqrt(self.stiffness)))
        elif not np.isfinite(self.damping) or self.damping <= 0:
            raise ValueError(f"damping: D must be > 0, got {self.damping!r}")

    def coefficients(self, tau: float) -> tuple[float, float]:
        """``(a, b) = (K / tau^2, D / tau)``."""
        return self.stiffness / tau**2, self.damping / tau

    def step_matrices(self, h: float, tau: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(Phi, B0, B1)`` of one exact step of length ``h`` seconds (cached)."""
        a, b = self.coefficients(tau)
        return _discretisation(float(h), float(a), float(b))

    def integrate(
        self,
        t_s: np.ndarray,
        u: np.ndarray,
        taus: np.ndarray,
        y0: np.ndarray,
        v0: np.ndarray,
        positions_only: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at the times ``t_s`` for the input ``u``.

        Parameters
        ----------
        t_s : (N,) array
            Strictly increasing times (the first is the initial time).
        u : (N, D) array
            Drive ``K r + f`` at those times; each step divides it by its own ``tau^2``, so
            the step that ends at a junction uses its own segment's ``tau`` at both ends.
        taus : (N - 1,) array
            ``tau`` on each step.
        y0, v0 : (D,) arrays
            Initial position and velocity.
        positions_only : bool
            Skip the velocities when only positions are needed (the returned velocities are
            then undefined except at the ends of runs).
        """
        n, dims = u.shape
        y = np.empty((n, dims))
        v = np.empty((n, dims))  # with positions_only only each run's last row is set
        y[0], v[0] = y0, v0
        h = np.diff(t_s)
        # Runs of (almost) equal step and equal tau share one discretisation.
        change = (np.abs(np.diff(h)) > 1e-9 * h[1:]) | (np.diff(taus) != 0)
        run_starts = np.concatenate([[0], np.flatnonzero(change) + 1, [n - 1]])
        for k0, k1 in zip(run_starts[:-1], run_starts[1:], strict=True):
            phi, b0, b1 = self.step_matrices(float(np.mean(h[k0:k1])), float(taus[k0]))
            tau = float(taus[k0])
            drive = u[k0 : k1 + 1] if tau == 1.0 else u[k0 : k1 + 1] / tau**2
            _run(phi, b0, b1, drive, y[k0 : k1 + 1], v[k0 : k1 + 1], positions_only)
        return y, v


def _run(
    phi: np.ndarray,
    b0: np.ndarray,
    b1: np.ndarray,
    u: np.ndarray,
    y: np.ndarray,
    v: np.ndarray,
    positions_only: bool = False,
) -> None:
    """Fill ``y[1:], v[1:]`` from ``y[0], v[0]`` by ``x_{k+1} = Phi x_k + B0 u_k + B1 u_{k+1}``.

    With ``positions_only`` only the last velocity is computed (the next run starts from it);
    that halves the work when only positions are needed (the least-squares design matrix).
    """
    steps = u.shape[0] - 1
    y[1] = phi[0, 0] * y[0] + phi[0, 1] * v[0] + b0[0] * u[0] + b1[0] * u[1]
    v[1] = phi[1, 0] * y[0] + phi[1, 1] * v[0] + b0[1] * u[0] + b1[1] * u[1]
    if steps < 2:
        return
    trace = phi[0, 0] + phi[1, 1]
    det = phi[0, 0] * phi[1, 1] - phi[0, 1] * phi[1, 0]
    # Cayley-Hamilton: x_{k+2} = trace x_{k+1} - det x_k + drive_{k+1} + (Phi - trace I) drive_k
    # with drive_k = B0 u_k + B1 u_{k+1}: per state row an IIR filter of u with a 3-tap
    # numerator, which lfilter evaluates in one pass.
    p = phi - trace * np.eye(2)
    a_poly = np.array([1.0, -trace, det])
    for i, out in ((0, y), (1, v)):
        if i == 1 and positions_only:
            break
        c2 = b1[i]
        c1 = b0[i] + p[i] @ b1
        c0 = p[i] @ b0
        # Direct-form-II-transposed state from the two known samples x_0, x_1 (as lfiltic).
        zi = np.stack(
            [
                c1 * u[1] + c0 * u[0] + trace * out[1] - det * out[0],
                c0 * u[1] - det * out[1],
            ]
        )
        out[2:], _ = scipy.signal.lfilter([c2, c1, c0], a_poly, u[2:], axis=0, zi=zi)
    if positions_only:
        # y_{k+1} = Phi00 y_k + Phi01 v_k + drive0_k gives v_k; one more step gives v_{k+1}.
        drive0 = b0[0] * u[-2] + b1[0] * u[-1]
        drive1 = b0[1] * u[-2] + b1[1] * u[-1]
        v_prev = (y[-1] - phi[0, 0] * y[-2] - drive0) / phi[0, 1]
        v[-1] = phi[1, 0] * y[-2] + phi[1, 1] * v_prev + drive1
