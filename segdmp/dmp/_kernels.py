"""Forcing terms: normalised Gaussian kernels over time (Kulvicius) or phase (Ijspeert).

Time-based kernels (paper eqs. 7-8, joined per eqs. 10-11). Each segment ``j`` of duration
``T_j`` has ``n`` kernels with centres evenly spaced over its own duration, *including both
ends*: in normalised local time ``c_i = (i - 1) / (n - 1)`` (eq. 10), i.e. at phase time
``P_{j-1} + T_j c_i``. The standard deviation is ``sigma = width / (n - 1)`` in local
normalised time, i.e. ``T_j sigma`` seconds (eq. 11's rescaling by ``T_j / T'``); the default
``width = 0.7`` makes neighbouring kernels cross at 60 % of their peak. The forcing term is

    f(t) = v(t) * sum_i psi_i(t) w_i / sum_i psi_i(t)          (eq. 7)

with the sums over all kernels of all segments, so a joined primitive blends smoothly from one
segment's weights into the next. Weights are in the units of acceleration (m/s^2 for
positions, rad/s^2 for orientations), because ``f`` enters eq. 1 beside ``K (r - y)``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.dmp._validate import DMPInputError

__all__ = ["TimeKernels", "PhaseKernels", "MAX_KERNELS", "check_n_kernels"]

MAX_KERNELS = 1000
"""Most kernels per segment and dimension: the fit's design matrix is samples x kernels, and
a trajectory has no detail finer than a thousand kernels over a segment would resolve."""


def check_n_kernels(value, low: int = 2) -> int:
    """``value`` as an int in ``[low, MAX_KERNELS]``; a fraction is refused, not truncated."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer | float | np.floating):
        raise DMPInputError(f"n_kernels: must be an integer, got {value!r}")
    if not np.isfinite(value) or int(value) != value:
        raise DMPInputError(f"n_kernels: must be a whole number, got {value!r} (not truncated)")
    if not low <= int(value) <= MAX_KERNELS:
        raise DMPInputError(f"n_kernels: must be in [{low}, {MAX_KERNELS}], got {int(value)}")
    return int(value)


@dataclasses.dataclass(frozen=True)
class TimeKernels:
    """Gaussian kernels in normalised segment time (paper eq. 8).

    Parameters
    ----------
    n_kernels : int
        Kernels per segment (and per dimension), at least 2.
    width : float
        Standard deviation in units of the centre spacing ``1 / (n - 1)``.
    """

    n_kernels: int = 50
    width: float = 0.7

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_kernels", check_n_kernels(self.n_kernels))
        if not np.isfinite(self.width) or self.width <= 0:
            raise ValueError(f"width: must be > 0, got {self.width!r}")

    @property
    def local_centres(self) -> np.ndarray:
        """Centres in normalised local time, ``(i - 1) / (n - 1)``."""
        return np.linspace(0.0, 1.0, self.n_kernels)

    @property
    def local_sigma(self) -> float:
        """Standard deviation in normalised local time."""
        return self.width / (self.n_kernels - 1)

    def centres_and_sigmas(self, durations_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Phase-time centres and standard deviations (s) of all kernels, segment by segment."""
        starts = np.concatenate([[0.0], np.cumsum(durations_s)[:-1]])
        centres = starts[:, None] + durations_s[:, None] * self.local_centres[None, :]
        sigmas = np.repeat(durations_s * self.local_sigma, self.n_kernels)
        return centres.ravel(), sigmas

    def normalised(self, phase_s: np.ndarray, durations_s: np.ndarray) -> np.ndarray:
        """``psi_i / sum_k psi_k`` at each phase time, shape ``(N, m * n)``."""
        centres, sigmas = self.centres_and_sigmas(durations_s)
        log_psi = np.asarray(phase_s, dtype=np.float64)[:, None] - centres[None, :]
        log_psi *= 1.0 / sigmas[None, :]
        np.square(log_psi, out=log_psi)
        log_psi *= -0.5
        # Subtract the row maximum before exponentiating: the normalised value is unchanged,
        # and times far outside the kernels do not underflow to 0/0. Kernels below e^-60 of
        # the largest are cut there (their share is < 1e-26): exp of huge negative numbers
        # produces subnormals, which are slow.
        log_psi -= np.max(log_psi, axis=1, keepdims=True)
        np.maximum(log_psi, -60.0, out=log_psi)
        psi = np.exp(log_psi, out=log_psi)
        psi /= np.sum(psi, axis=1, keepdims=True)
        return psi


@dataclasses.dataclass(frozen=True)
class PhaseKernels:
    """Gaussian kernels in the exponential phase ``x`` (Ijspeert; pydmps' placement).

    Centres sit at ``x`` values reached at evenly spaced times, ``c_i = exp(-alpha_x t_i / T)``,
    with precisions ``h_i = n^1.5 / c_i / alpha_x`` as in pydmps.
    """

    n_kernels: int = 50

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_kernels", check_n_kernels(self.n_kernels, low=1))

    def normalised(self, x: np.ndarray, alpha_x: float) -> np.ndarray:
        """``psi_i / sum_k psi_k`` at phases ``x``, shape ``(N, n)``."""
        n = self.n_kernels
        centres = np.exp(-alpha_x * np.linspace(0.0, 1.0, n))
        h = n**1.5 / centres / alpha_x
        log_psi = -h[None, :] * (np.asarray(x)[:, None] - centres[None, :]) ** 2
        log_psi -= np.max(log_psi, axis=1, keepdims=True)
        psi = np.exp(log_psi)
        return psi / np.sum(psi, axis=1, keepdims=True)
