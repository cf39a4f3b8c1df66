"""Checkers for notebook 08, comparing demonstrations: the DTW recurrence and GMR conditioning.

>>> from segdmp.checks import comparing_demonstrations
>>> comparing_demonstrations.check_dtw_cumulative_cost(dtw_cumulative_cost)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial.distance import cdist

from segdmp.checks._core import Mismatch, checker

__all__ = [
    "check_dtw_cumulative_cost",
    "check_gmr_component_mean",
    "check_pauses",
    "reference_pauses",
    "check_gmm_bic",
    "reference_gmm_bic",
]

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


def reference_pauses(t_s, position_m, min_gap_s=0.5, max_motion_m=0.015) -> np.ndarray:
    """The report's pause rule: indices ``k`` with ``t_{k+1} - t_k > min_gap_s`` and
    ``|p_{k+1} - p_k| < max_motion_m`` (:func:`segdmp.segment.find_pauses`)."""
    from segdmp.segment import find_pauses

    return np.array(
        [
            p.index
            for p in find_pauses(t_s, position_m, min_gap_s=min_gap_s, max_motion_m=max_motion_m)
        ],
        dtype=int,
    )


def _pause_cases():
    rng = np.random.default_rng(8)
    cases = []
    for n_samples in (40, 120):
        steps = np.full(n_samples - 1, 0.01)
        position = np.cumsum(rng.normal(0.0, 0.002, (n_samples, 3)), axis=0)
        gaps = rng.choice(n_samples - 1, 6, replace=False)
        steps[gaps] = (0.7, 2.0, 0.3, 1.2, 0.9, 0.6)  # 0.3 s is too short to be a pause
        position[gaps[3] + 1 :] += (0.05, 0.0, 0.0)  # the tool moved 5 cm across a long gap
        position[gaps[4] + 1 :] += (0.0, 0.008, 0.0)  # 8 mm: still a pause
        t = np.r_[0.0, np.cumsum(steps)]
        cases.append((t, position))
    return cases


@checker("the pause rule")
def check_pauses(find_pauses: Callable) -> str:
    """Check ``find_pauses(t_s, position_m, min_gap_s, max_motion_m)``: the sample before each
    pause's gap, as an array of indices in increasing order."""
    for n, (t, position) in enumerate(_pause_cases()):
        got = find_pauses(t.copy(), position.copy(), 0.5, 0.015)
        if got is None:
            raise Mismatch("your function returned None", "return the indices, e.g. an array")
        got = np.asarray(got).astype(int).ravel()
        want = reference_pauses(t, position)
        if np.array_equal(got, want):
            continue
        gap = np.diff(t)
        motion = np.linalg.norm(np.diff(position, axis=0), axis=1)
        if np.array_equal(got, want + 1):
            raise Mismatch(
                f"case {n}: the indices are one too high",
                "return k, the last sample *before* the gap (np.diff puts gap k between k and k+1)",
            )
        if np.array_equal(got, np.flatnonzero(gap > 0.5)):
            raise Mismatch(
                f"case {n}: a gap across which the tool moved 5 cm counts as a pause",
                "a pause also needs the tool nearly still: motion across the gap < max_motion_m",
            )
        if np.array_equal(got, np.flatnonzero(motion < 0.015)):
            raise Mismatch(
                f"case {n}: you found {got.size} pauses; most are ordinary samples",
                "a pause is a time gap: t[k+1] - t[k] > min_gap_s (and little motion)",
            )
        raise Mismatch(
            f"case {n}: pauses after samples {got.tolist()}, expected {want.tolist()}",
            "k where (t[k+1] - t[k] > min_gap_s) and |p[k+1] - p[k]| < max_motion_m",
        )
    return f"the pauses match the report's rule on {len(_pause_cases())} logs"


def reference_gmm_bic(log_likelihood, n_components, n_dims, n_samples) -> float:
    """BIC of a full-covariance Gaussian mixture: ``-2 ln L + p ln N``.

    ``p = (K - 1) + K D + K D (D + 1) / 2`` free parameters (mixing weights, means,
    covariances), as scikit-learn's ``GaussianMixture.bic`` counts them.
    """
    k, d = int(n_components), int(n_dims)
    p = (k - 1) + k * d + k * d * (d + 1) // 2
    return float(-2.0 * log_likelihood + p * np.log(n_samples))


_BIC_CASES = ((-1234.5, 3, 4, 2200), (810.0, 14, 4, 2200), (-50.0, 1, 2, 30), (-3.0, 5, 3, 100))


@checker("the BIC of a Gaussian mixture")
def check_gmm_bic(gmm_bic: Callable) -> str:
    """Check ``gmm_bic(log_likelihood, n_components, n_dims, n_samples)``.

    ``log_likelihood`` is the total (summed over the samples) natural-log likelihood.
    """
    for n, (log_l, k, d, n_samples) in enumerate(_BIC_CASES):
        got = gmm_bic(log_l, k, d, n_samples)
        if got is None:
            raise Mismatch("your function returned None", "return the BIC, one number")
        got = float(got)
        want = reference_gmm_bic(log_l, k, d, n_samples)
        if np.isclose(got, want, rtol=1e-9):
            continue
        p = (k - 1) + k * d + k * d * (d + 1) // 2
        wrong = {
            "the log-likelihood has the wrong sign": (
                2.0 * log_l + p * np.log(n_samples),
                "BIC = -2 ln L + p ln N: a better fit (larger L) gives a smaller BIC",
            ),
            "the mixing weights are not counted": (
                want - (k - 1) * np.log(n_samples),
                "K weights that sum to 1 are K - 1 free parameters",
            ),
            "each covariance is counted with D^2 parameters": (
                want + k * d * (d - 1) / 2 * np.log(n_samples),
                "a covariance matrix is symmetric: D (D + 1) / 2 free entries",
            ),
            "the covariances are counted as diagonal": (
                want - k * d * (d - 1) / 2 * np.log(n_samples),
                "the kit's mixtures have full covariances: D (D + 1) / 2 entries each",
            ),
            "the penalty uses log10": (
                -2.0 * log_l + p * np.log10(n_samples),
                "the penalty is p times the natural log of the number of samples",
            ),
            "that is the AIC (penalty 2 p)": (
                -2.0 * log_l + 2 * p,
                "BIC's penalty grows with the data: p ln N",
            ),
        }
        for message, (value, hint) in wrong.items():
            if np.isclose(got, value, rtol=1e-9):
                raise Mismatch(f"case {n}: {message}", hint)
        raise Mismatch(
            f"case {n}: K = {k}, D = {d}, N = {n_samples}: BIC {got:.2f}, expected {want:.2f}",
            "BIC = -2 ln L + p ln N with p = (K - 1) + K D + K D (D + 1) / 2",
        )
    return f"the BIC matches the reference on {len(_BIC_CASES)} mixtures"
