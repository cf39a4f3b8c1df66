"""Checkers for notebook 08, comparing demonstrations: the DTW recurrence and GMR conditioning.

>>> from segdmp.checks import comparing_demonstrations
>>> comparing_demonstrations.check_dtw_cumulative_cost(dtw_cumulative_cost)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial.distance import cdist

from segdmp.checks._core import Mismatch, checker

__all__ = ["check_dtw_cumulative_cost", "check_gmr_component_mean"]

# (n, m, dims): edge cases (one row, one column) and small general ones
_DTW_CASES = ((1, 1, 3), (1, 4, 3), (4, 1, 3), (3, 5, 3), (6, 6, 2), (7, 4, 1))


@checker("DTW recurrence")
def check_dtw_cumulative_cost(dtw_cumulative_cost: Callable) -> str:
    """Check ``dtw_cumulative_cost(local_cost) -> (n, m)`` against :func:`segdmp.compare.dtw`.

    The student fills ``D[i, j] = c[i, j] + min(D[i-1, j], D[i, j-1], D[i-1, j-1])`` with
    ``D[0, 0] = c[0, 0]``. Entry ``D[i, j]`` must equal the DTW distance of the prefixes
    ``a[:i+1]`` and ``b[:j+1]``, which the library computes independently.
    """
    from segdmp.compare import dtw

    rng = np.random.default_rng(8)
    for n, m, dims in _DTW_CASES:
        a = np.cumsum(rng.normal(0.0, 0.02, (n, dims)), axis=0)
        b = np.cumsum(rng.normal(0.0, 0.02, (m, dims)), axis=0)
        local = cdist(a, b)
        got = np.asarray(dtw_cumulative_cost(local.copy()), dtype=np.float64)
        if got.shape != (n, m):
            raise Mismatch(
                f"for a {n} x {m} local cost matrix you returned shape {got.shape}",
                f"return the cumulative cost with the same shape as the local cost, ({n}, {m})",
            )
        for i in range(n):
            for j in range(m):
                want = dtw(a[: i + 1], b[: j + 1]).distance
                if not np.isclose(got[i, j], want, rtol=1e-9, atol=1e-12):
                    raise Mismatch(
                        f"{n} x {m} case: D[{i}, {j}] = {got[i, j]:.6g}, expected {want:.6g} "
                        f"(the DTW distance of the first {i + 1} and {j + 1} points)",
                        _dtw_hint(i, j),
                    )
    return (
        f"all {len(_DTW_CASES)} cases match segdmp.compare.dtw on every prefix "
        "(the last entry is the DTW distance)"
    )


def _dtw_hint(i: int, j: int) -> str:
    if i == 0 and j == 0:
        return "D[0, 0] is the local cost c[0, 0]"
    if i == 0 or j == 0:
        return (
            "on the first row and column only one move exists: D[0, j] = c[0, j] + D[0, j-1] "
            "(a running sum); treat the cells outside the matrix as +infinity"
        )
    return (
        "each cell adds its own cost to the smallest of its three predecessors: above "
        "D[i-1, j], left D[i, j-1] and diagonal D[i-1, j-1]"
    )


@checker("GMR conditioning of one component")
def check_gmr_component_mean(component_conditional_mean: Callable) -> str:
    """Check ``component_conditional_mean(mean, covariance, t) -> (D-1,)`` against the library.

    For one Gaussian over ``[t, x, y, z]`` the conditional mean of the outputs given the time
    is ``mu_o + S_ot S_tt^-1 (t - mu_t)``. The reference is a one-component
    :class:`segdmp.compare.GMR`, whose prediction is exactly that mean.
    """
    from segdmp.compare import GMR

    rng = np.random.default_rng(9)
    cases = 0
    for dims in (2, 4, 4, 4):
        mean = np.concatenate([[rng.uniform(1.0, 8.0)], rng.normal(0.0, 0.3, dims - 1)])
        factor = rng.normal(0.0, 0.2, (dims, dims))
        covariance = factor @ factor.T + 0.01 * np.eye(dims)
        covariance[0, :] *= 10.0  # time spreads over seconds, positions over decimetres
        covariance[:, 0] *= 10.0
        reference = GMR([1.0], mean[None, :], covariance[None, :, :], input_dims=(0,))
        for t in (mean[0], mean[0] - 1.3, mean[0] + 2.1):
            got = np.asarray(
                component_conditional_mean(mean.copy(), covariance.copy(), float(t)), float
            )
            want = reference.predict(np.array([t]))[0][0]
            if got.shape != want.shape:
                raise Mismatch(
                    f"for a {dims}-D Gaussian you returned shape {got.shape}, expected "
                    f"{want.shape} (every dimension but time)",
                    "return mean[1:] corrected by the time term, one value per output dimension",
                )
            if not np.allclose(got, want, rtol=1e-9, atol=1e-12):
                raise Mismatch(
                    f"{dims}-D Gaussian at t = {t:.3f} s: got {np.round(got, 5).tolist()}, "
                    f"expected {np.round(want, 5).tolist()}",
                    _gmr_hint(got, mean, t),
                )
            cases += 1
    return f"{cases} queries on 4 Gaussians match a one-component segdmp.compare.GMR"


def _gmr_hint(got: np.ndarray, mean: np.ndarray, t: float) -> str:
    if got.shape == mean[1:].shape and np.allclose(got, mean[1:]) and t != mean[0]:
        return (
            "you returned the output mean unchanged; add S_ot / S_tt * (t - mu_t), the "
            "correlation of each output with time"
        )
    return (
        "mu_o + S[1:, 0] / S[0, 0] * (t - mu[0]): the cross-covariance column of time, divided "
        "by the variance of time (not its standard deviation)"
    )
