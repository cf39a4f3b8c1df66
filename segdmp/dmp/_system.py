"""The segmented linear core every Kulvicius-style primitive is built on.

A :class:`SegmentedSystem` is ``m >= 1`` segments, each with a duration ``T_j`` (phase time,
the demonstration's seconds), a goal ``g_j`` and ``n`` kernel weights per dimension; segment
``j`` starts where segment ``j - 1`` ends (``s_1`` is the primitive's start, ``s_j = g_{j-1}``).
A single primitive is the case ``m = 1``; :func:`segdmp.dmp.join` builds ``m > 1`` (paper
eqs. 10-12). The pieces are swappable dynamical systems, as in dmpbbo:

- canonical system ``v`` (:mod:`._canonical`, eq. 6) over the total duration ``T' = sum T_j``;
- reference ("goal") system ``r`` (eq. 3 / eq. 12): inside segment ``j`` it ramps linearly in
  phase time from ``s_j`` to ``g_j``, i.e. by ``(g_j - s_j) / T_j`` per second (eq. 3's
  ``Delta t / T (g - s)`` per step of ``Delta t``), reaching ``g_j`` exactly at the segment's
  end; after the last segment it holds ``g_m``. A segment with ``g_j = s_j`` (a pause) has a
  constant reference;
- forcing term ``f`` (:mod:`._kernels`, eqs. 7-8, 10-11);
- transformation system (:mod:`._transformation`, eqs. 1-2), integrated exactly.

Everything here is pure: functions of the system and the times, no hidden state.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp._threads import single_threaded
from segdmp.dmp._canonical import SegmentClock, SigmoidalCanonical
from segdmp.dmp._kernels import TimeKernels
from segdmp.dmp._transformation import SpringDamper

__all__ = ["Settings", "SegmentedSystem", "simulate", "design", "fit_weights", "as_taus"]


@dataclasses.dataclass(frozen=True)
class Settings:
    """The fixed parts of a primitive: spring-damper, canonical system, kernels, step size.

    Parameters
    ----------
    spring : SpringDamper
        ``K = 400``, ``D = 40`` (critically damped) by default.
    canonical : SigmoidalCanonical
        ``alpha_v = 20 /s``, ``t_delay = 0.3 s`` by default.
    kernels : TimeKernels
        50 kernels per segment, width 0.7 spacings, by default.
    max_step_s : float
        Longest integration step; default 10 ms (one exact step per 125 Hz sample; see
        :mod:`._transformation` for the measured error).
    ridge : float
        Relative ridge of the least-squares fit (times the mean diagonal of the normal
        matrix); default 1e-9, just enough to keep near-duplicate kernels well posed.
    """

    spring: SpringDamper = dataclasses.field(default_factory=SpringDamper)
    canonical: SigmoidalCanonical = dataclasses.field(default_factory=SigmoidalCanonical)
    kernels: TimeKernels = dataclasses.field(default_factory=TimeKernels)
    max_step_s: float = 0.01
    ridge: float = 1e-9


@dataclasses.dataclass(frozen=True, eq=False)
class SegmentedSystem:
    """Durations ``(m,)`` s, start ``(D,)``, goals ``(m, D)``, weights ``(m * n, D)``."""

    settings: Settings
    durations_s: np.ndarray
    start: np.ndarray
    goals: np.ndarray
    weights: np.ndarray

    def __post_init__(self) -> None:
        # Read-only copies: a primitive is a value; generalising it makes a new one.
        for name in ("durations_s", "start", "goals", "weights"):
            arr = np.array(getattr(self, name), dtype=np.float64)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        m, d = self.goals.shape
        if self.durations_s.shape != (m,) or self.start.shape != (d,):
            raise ValueError(
                f"SegmentedSystem: durations {self.durations_s.shape}, start {self.start.shape} "
                f"and goals {self.goals.shape} do not fit together"
            )
        if self.weights.shape != (m * self.settings.kernels.n_kernels, d):
            raise ValueError(
                f"SegmentedSystem: weights must have shape "
                f"({m * self.settings.kernels.n_kernels}, {d}), got {self.weights.shape}"
            )

    @property
    def n_segments(self) -> int:
        return int(self.durations_s.shape[0])

    @property
    def n_dims(self) -> int:
        return int(self.start.shape[0])

    @property
    def starts(self) -> np.ndarray:
        """Start of every segment, ``(m, D)``: the primitive's start, then the previous goals."""
        return np.vstack([self.start[None, :], self.goals[:-1]])

    def replace(self, **changes) -> SegmentedSystem:
        return dataclasses.replace(self, **changes)


def as_taus(tau, n_segments: int) -> np.ndarray:
    """Per-segment temporal scalings from a scalar or a sequence of length ``m``."""
    taus = np.atleast_1d(np.asarray(tau, dtype=np.float64))
    if taus.shape == (1,):
        taus = np.repeat(taus, n_segments)
    if taus.shape != (n_segments,):
        raise ValueError(f"tau: give one value or one per segment ({n_segments}), got {taus.shape}")
    if not np.all(np.isfinite(taus)) or np.any(taus <= 0):
        raise ValueError(f"tau: every temporal scaling must be > 0, got {taus.tolist()}")
    return taus


def reference(phase_s: np.ndarray, durations_s: np.ndarray, start, goals) -> np.ndarray:
    """The ramped reference ``r`` (eqs. 3, 12) at phase times, ``(N, D)``."""
    bounds = np.concatenate([[0.0], np.cumsum(durations_s)])
    progress = np.clip((phase_s[:, None] - bounds[None, :-1]) / durations_s[None, :], 0.0, 1.0)
    increments = goals - np.vstack([start[None, :], goals[:-1]])
    return start[None, :] + progress @ increments


def _fine_grid(t_rel: np.ndarray, clock: SegmentClock, max_step_s: float):
    """Integration times: the requested ones, the segment junctions, and substeps in between."""
    junctions = clock.real_boundaries_s[1:-1]
    junctions = junctions[(junctions > 0.0) & (junctions < t_rel[-1])]
    knots = np.union1d(t_rel, junctions)
    # Drop junctions that nearly coincide with a sample (a 1e-12 s step helps no one).
    keep = np.concatenate([[True], np.diff(knots) > 1e-9])
    keep |= np.isin(knots, t_rel)
    knots = knots[keep]
    h = np.diff(knots)
    n_sub = np.maximum(1, np.ceil(h / max_step_s - 1e-9).astype(np.int64))
    first = np.concatenate([[0], np.cumsum(n_sub)])
    interval = np.repeat(np.arange(h.size), n_sub)
    offset = np.arange(first[-1]) - first[interval]
    fine = np.append(knots[interval] + h[interval] * offset / n_sub[interval], knots[-1])
    requested = first[np.searchsorted(knots, t_rel)]
    return fine, requested


def _inputs(system_settings: Settings, durations_s, taus, t_rel):
    """Fine grid, requested indices, per-step tau, phase, normalised kernels times v."""
    clock = SegmentClock(durations_s, taus)
    fine, requested = _fine_grid(t_rel, clock, system_settings.max_step_s)
    phase = clock.phase(fine)
    # Junctions are grid points, so every step lies inside one segment: its tau.
    step_tau = taus[clock.segment_of(0.5 * (fine[:-1] + fine[1:]))]
    total = float(np.sum(durations_s))
    v = system_settings.canonical.value(phase, total)
    basis = system_settings.kernels.normalised(phase, durations_s) * v[:, None]
    return fine, requested, step_tau, phase, basis


@single_threaded
def simulate(system: SegmentedSystem, t_rel: np.ndarray, taus: np.ndarray, v0: np.ndarray):
    """Positions and velocities ``(N, D)`` at the relative times ``t_rel`` (``t_rel[0] = 0``)."""
    s = system.settings
    fine, requested, step_tau, phase, basis = _inputs(s, system.durations_s, taus, t_rel)
    r = reference(phase, system.durations_s, system.start, system.goals)
    drive = s.spring.stiffness * r + basis @ system.weights
    y, v = s.spring.integrate(fine, drive, step_tau, system.start, v0)
    return y[requested], v[requested]


@single_threaded
def design(settings: Settings, durations_s, start, goals, t_rel, v0=None):
    """The linear map from weights to positions on ``t_rel`` (tau = 1).

    Returns ``(phi, free)``: ``phi (N, M)`` is the response of ``y`` to a unit weight of each
    kernel (the same for every dimension), ``free (N, D)`` the response to the start state and
    the reference with all weights zero. So ``y = free + phi @ weights`` exactly.
    """
    taus = np.ones_like(durations_s)
    fine, requested, step_tau, phase, basis = _inputs(settings, durations_s, taus, t_rel)
    r = reference(phase, durations_s, start, goals)
    n_kernels = basis.shape[1]
    u = np.empty((basis.shape[0], n_kernels + r.shape[1]))
    u[:, :n_kernels] = basis
    np.multiply(settings.spring.stiffness, r, out=u[:, n_kernels:])
    y0 = np.concatenate([np.zeros(n_kernels), start])
    v00 = np.zeros_like(y0)
    if v0 is not None:
        v00[n_kernels:] = v0
    y, _ = settings.spring.integrate(fine, u, step_tau, y0, v00, positions_only=True)
    y = y[requested]
    return y[:, :n_kernels], y[:, n_kernels:]


def centre_indices(settings: Settings, durations_s, t_rel) -> np.ndarray:
    """Sample index nearest to each kernel centre (the ``k`` of eq. 9)."""
    centres, _ = settings.kernels.centres_and_sigmas(durations_s)
    k = np.searchsorted(t_rel, centres).clip(1, t_rel.size - 1)
    return np.where(centres - t_rel[k - 1] < t_rel[k] - centres, k - 1, k)


def fit_one_segment(
    settings: Settings,
    t_rel: np.ndarray,
    y_demo: np.ndarray,
    method: str = "lstsq",
    iterations: int = 300,
    learning_rate: float | None = None,
) -> SegmentedSystem:
    """The one-segment system of a demonstration ``y_demo`` on ``t_rel`` (from 0): start
    ``y_demo[0]``, goal ``y_demo[-1]``, weights by :func:`fit_weights`."""
    durations = np.array([t_rel[-1]])
    start, goals = y_demo[0].copy(), y_demo[-1:].copy()
    weights = fit_weights(
        settings, durations, start, goals, t_rel, y_demo, method, iterations, learning_rate
    )
    return SegmentedSystem(settings, durations, start, goals, weights)


@single_threaded
def fit_weights(
    settings: Settings,
    durations_s: np.ndarray,
    start: np.ndarray,
    goals: np.ndarray,
    t_rel: np.ndarray,
    y_demo: np.ndarray,
    method: str = "lstsq",
    iterations: int = 300,
    learning_rate: float | None = None,
    initial_weights: np.ndarray | None = None,
) -> np.ndarray:
    """Weights ``(M, D)`` reproducing ``y_demo`` on ``t_rel``.

    ``method="lstsq"``: ridge least squares on the positions, ``min ||free + phi w - y_d||^2 +
    lambda ||w||^2`` over all samples (the reproduction error itself, not a forcing target from
    numerically differentiated data, so noise is not amplified twice).

    ``method="delta"``: the paper's delta rule, eq. 9, as written: for ``L = iterations``
    iterations, roll the primitive out and add ``mu (y_d(k_i) - y(k_i))`` to every weight
    ``w_i``, with ``k_i`` the sample nearest the kernel's centre. The rollout of each iteration is
    ``free + phi @ w`` (exact, by linearity; the same numbers as :func:`simulate`, computed
    without re-integrating). The default rate ``mu = K`` (1/s^2) works because a unit weight
    everywhere moves ``y`` by ``1 / K`` at steady state; with it the error falls below 0.2 mm
    within 5 iterations on the benchmark trajectory (50 kernels over 12 s). With kernels packed
    closer than the spring's lag (measured: 25 per second at ``K = 400``) eq. 9 diverges or
    grows by orders of magnitude before converging; that is detected (spectral radius, and
    the error at the centres after ``L`` iterations against before) and refused with a
    ``ValueError``.
    """
    phi, free = design(settings, durations_s, start, goals, t_rel)
    target = y_demo - free
    n = phi.shape[1]
    if method == "lstsq":
        normal = phi.T @ phi
        lam = settings.ridge * np.trace(normal) / n
        return np.linalg.solve(normal + lam * np.eye(n), phi.T @ target)
    if method == "delta":
        if int(iterations) != iterations or iterations < 1:
            raise ValueError(f"iterations: L must be an integer >= 1, got {iterations!r}")
        mu = settings.spring.stiffness if learning_rate is None else float(learning_rate)
        if not np.isfinite(mu) or mu <= 0:
            raise ValueError(f"learning_rate: mu must be > 0, got {learning_rate!r}")
        k = centre_indices(settings, durations_s, t_rel)
        phi_k, target_k = phi[k], target[k]
        # Eq. 9 converges only if every eigenvalue of (I - mu phi_k) is inside the unit circle,
        # and even then its iteration matrix is far from normal when kernels are packed
        # closer than the spring's lag: errors can grow by orders of magnitude first. Refuse
        # both cases rather than return a wrong primitive.
        radius = float(np.max(np.abs(np.linalg.eigvals(np.eye(n) - mu * phi_k))))
        w = np.zeros((n, y_demo.shape[1])) if initial_weights is None else initial_weights.copy()
        start_error = float(np.max(np.abs(target_k - phi_k @ w)))
        if radius <= 1.0 + 1e-9:
            for _ in range(int(iterations)):
                w += mu * (target_k - phi_k @ w)  # eq. 9: mu (y_d(k) - y^j(k))
            end_error = float(np.max(np.abs(target_k - phi_k @ w)))
        else:
            end_error = np.inf
        if not np.isfinite(end_error) or end_error > start_error:
            per_second = n / float(np.sum(durations_s))
            raise ValueError(
                f"method='delta': the delta rule diverges here (spectral radius {radius:.4f},"
                f" error at the centres {start_error:.3g} -> {end_error:.3g}) with"
                f" {per_second:.1f} kernels per second and K = {settings.spring.stiffness:g};"
                " use fewer kernels (about 4 per second), or method='lstsq'"
            )
        return w
    raise ValueError(f"method: must be 'lstsq' or 'delta', got {method!r}")


def input_at(system: SegmentedSystem, taus: np.ndarray, t_real_s: np.ndarray):
    """Drive ``K r + f`` ``(N, D)`` at real times (for stepping in a control loop)."""
    s = system.settings
    clock = SegmentClock(system.durations_s, taus)
    t = np.atleast_1d(np.asarray(t_real_s, dtype=np.float64))
    phase = clock.phase(t)
    v = s.canonical.value(phase, float(np.sum(system.durations_s)))
    basis = s.kernels.normalised(phase, system.durations_s) * v[:, None]
    r = reference(phase, system.durations_s, system.start, system.goals)
    return s.spring.stiffness * r + basis @ system.weights


def real_duration(system: SegmentedSystem, taus: np.ndarray) -> float:
    """Real-time length of the primitive, ``sum tau_j T_j`` seconds."""
    return float(np.sum(system.durations_s * taus))
