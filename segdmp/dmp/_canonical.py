"""Canonical systems (the clocks of the primitives) and the per-segment time map.

Two canonical systems sit side by side:

- :class:`SigmoidalCanonical`, Kulvicius et al. (paper eq. 6). Its closed-form solution with
  ``v(0) ~ 1`` is the logistic function ``v(t) = 1 / (1 + exp(alpha_v (t - T - t_delay)))``:
  differentiating gives exactly eq. 6. It stays at 1 (to 1 - 2.5e-3 at ``t = T`` with the
  defaults) while the movement runs and decays to 0 around ``T + t_delay``.
- :class:`ExponentialCanonical`, Ijspeert et al.: ``tau x' = -alpha_x x``, so
  ``x(t) = exp(-alpha_x t / T)``; it decays from the first sample on.

Both are evaluated in closed form (no integration error). Times are *phase* times, i.e. the
demonstration's own time axis; :class:`SegmentClock` maps real time to phase time when each
segment has its own temporal scaling ``tau_j``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["SigmoidalCanonical", "ExponentialCanonical", "SegmentClock"]


@dataclasses.dataclass(frozen=True)
class SigmoidalCanonical:
    """Kulvicius' sigmoidal canonical system, paper eq. 6.

    Parameters
    ----------
    alpha_v_per_s : float
        Steepness of the sigmoid, 1/s of phase time. Default 20 /s: the decay from 0.9975 to
        0.0025 takes 0.6 s.
    t_delay_s : float
        Delay after the primitive's duration ``T`` at which ``v = 1/2``. Default 0.3 s, so
        ``v(T) = 1 / (1 + e^-6) = 0.9975`` ("no significant decay before T", paper Sec. III-A.3).
    """

    alpha_v_per_s: float = 20.0
    t_delay_s: float = 0.3

    def value(self, phase_s: np.ndarray, total_s: float) -> np.ndarray:
        """``v`` at phase times ``phase_s`` for a primitive of total duration ``total_s``."""
        # The logistic written with tanh: no overflow for any argument.
        x = self.alpha_v_per_s * (np.asarray(phase_s) - total_s - self.t_delay_s)
        return 0.5 * (1.0 - np.tanh(0.5 * x))


@dataclasses.dataclass(frozen=True)
class ExponentialCanonical:
    """Ijspeert's exponential canonical system, ``x(t) = exp(-alpha_x t / T)``.

    Parameters
    ----------
    alpha_x : float
        Decay over one duration; default ``ln(100)`` so ``x(T) = 0.01``.
    """

    alpha_x: float = float(np.log(100.0))

    def value(self, phase_s: np.ndarray, total_s: float) -> np.ndarray:
        """``x`` at phase times ``phase_s`` (clipped at 0 from below)."""
        return np.exp(-self.alpha_x * np.maximum(np.asarray(phase_s), 0.0) / total_s)


@dataclasses.dataclass(frozen=True)
class SegmentClock:
    """Maps real time to phase time for segments with durations ``T_j`` and scalings ``tau_j``.

    Segment ``j`` lasts ``tau_j T_j`` seconds of real time and ``T_j`` of phase time; inside it
    phase advances at ``1 / tau_j``. After the last segment phase keeps advancing at
    ``1 / tau_m``. ``tau_j > 1`` slows a segment down, ``tau_j < 1`` speeds it up.
    """

    durations_s: np.ndarray
    taus: np.ndarray

    @property
    def phase_boundaries_s(self) -> np.ndarray:
        """``[0, T_1, T_1 + T_2, ...]``: where segments start and end in phase time."""
        return np.concatenate([[0.0], np.cumsum(self.durations_s)])

    @property
    def real_boundaries_s(self) -> np.ndarray:
        """``[0, tau_1 T_1, ...]``: where segments start and end in real time."""
        return np.concatenate([[0.0], np.cumsum(self.durations_s * self.taus)])

    def segment_of(self, t_real_s: np.ndarray) -> np.ndarray:
        """Index of the segment running at each real time (the last one after the end)."""
        edges = self.real_boundaries_s[1:-1]
        return np.searchsorted(edges, np.asarray(t_real_s), side="right")

    def phase(self, t_real_s: np.ndarray) -> np.ndarray:
        """Phase time at each real time."""
        t = np.asarray(t_real_s, dtype=np.float64)
        j = self.segment_of(t)
        return self.phase_boundaries_s[j] + (t - self.real_boundaries_s[j]) / self.taus[j]
