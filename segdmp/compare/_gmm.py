"""Gaussian mixture models of demonstrations and Gaussian mixture regression (GMR).

A GMM models the joint density of time (or phase) and position,
:math:`p(t, y) = \\sum_k \\pi_k \\mathcal N([t, y]; \\mu_k, \\Sigma_k)`, fitted by EM
(scikit-learn's ``GaussianMixture``, full covariances, seeded). The number of components K is
chosen by the Bayesian information criterion over a range, as the course report does (Sec. 5).

GMR conditions the mixture on the input :math:`x` (here the time column). With the blocks
:math:`\\mu_k = [\\mu_k^x, \\mu_k^y]` and :math:`\\Sigma_k = [[\\Sigma_k^{xx}, \\Sigma_k^{xy}],
[\\Sigma_k^{yx}, \\Sigma_k^{yy}]]`:

.. math::
    h_k(x) &= \\frac{\\pi_k \\mathcal N(x; \\mu_k^x, \\Sigma_k^{xx})}
                   {\\sum_l \\pi_l \\mathcal N(x; \\mu_l^x, \\Sigma_l^{xx})} \\\\
    \\hat\\mu_k(x) &= \\mu_k^y + \\Sigma_k^{yx} (\\Sigma_k^{xx})^{-1} (x - \\mu_k^x),\\qquad
    \\hat\\Sigma_k = \\Sigma_k^{yy} - \\Sigma_k^{yx} (\\Sigma_k^{xx})^{-1} \\Sigma_k^{xy} \\\\
    \\mu(x) &= \\sum_k h_k \\hat\\mu_k,\\qquad
    \\Sigma(x) = \\sum_k h_k (\\hat\\Sigma_k + \\hat\\mu_k \\hat\\mu_k^T) - \\mu \\mu^T

(the report's Listing 4 computes only :math:`\\mu`, one query at a time). Here every query is
done at once, responsibilities in log space (no underflow far from a component), and queries
are clamped to the input range seen in training: outside it a GMM extrapolates along the
regression line of the outermost component, which the peers note the ``gmr`` package does
"wildly".
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
from scipy.special import logsumexp

__all__ = ["GMR", "BICSelection", "fit_gmm", "select_gmm_by_bic"]


def fit_gmm(data: np.ndarray, n_components: int, *, seed: int = 0, n_init: int = 1):
    """Fit a full-covariance GaussianMixture to ``data`` (rows are samples), seeded.

    Returns the fitted ``sklearn.mixture.GaussianMixture``.
    """
    from sklearn.mixture import GaussianMixture

    x = _matrix(data, "data")
    if not 1 <= n_components <= x.shape[0]:
        raise ValueError(
            f"fit_gmm: n_components must be in [1, {x.shape[0]}] (samples), got {n_components}"
        )
    model = GaussianMixture(
        n_components=n_components,
        covariance_type="full",
        random_state=seed,
        n_init=n_init,
        max_iter=500,
        reg_covar=1e-6,
    )
    return model.fit(x)


@dataclasses.dataclass(frozen=True)
class BICSelection:
    """The outcome of :func:`select_gmm_by_bic`.

    Attributes
    ----------
    k : int
        The chosen number of components (lowest BIC).
    k_values : (R,) int array
        Every K tried.
    bic : (R,) array
        BIC of each (lower is better): :math:`-2 \\ln L + p \\ln N`.
    model : GaussianMixture
        The fitted model with ``k`` components.
    """

    k: int
    k_values: np.ndarray
    bic: np.ndarray
    model: object


def select_gmm_by_bic(
    data: np.ndarray,
    k_range: Sequence[int] = range(1, 16),
    *,
    seed: int = 0,
    progress: str | None = None,
) -> BICSelection:
    """Fit a GMM for each K in ``k_range`` and keep the one with the lowest BIC.

    K values above the number of samples are skipped. Each fit uses the same ``seed``.
    ``progress``, when given, is the label of a tqdm bar over the fits (on stderr).
    """
    x = _matrix(data, "data")
    ks = np.array([k for k in k_range if 1 <= k <= x.shape[0]], dtype=np.int64)
    if ks.size == 0:
        raise ValueError(f"select_gmm_by_bic: no K in {list(k_range)} fits {x.shape[0]} samples")
    sweep = ks
    if progress is not None:
        from tqdm.auto import tqdm

        sweep = tqdm(ks, desc=progress, leave=False)
    models = [fit_gmm(x, int(k), seed=seed) for k in sweep]
    bic = np.array([m.bic(x) for m in models])
    best = int(np.argmin(bic))
    return BICSelection(int(ks[best]), ks, bic, models[best])


class GMR:
    """Gaussian mixture regression: the conditional of a GMM given its input columns.

    Parameters
    ----------
    weights : (K,) array
        Mixture weights :math:`\\pi_k`.
    means : (K, D) array
    covariances : (K, D, D) array
    input_dims : sequence of int
        Columns conditioned on (the rest are outputs, in order).
    input_range : (2, len(input_dims)) array, optional
        Lowest and highest input seen in training; queries are clamped into it.
    """

    def __init__(self, weights, means, covariances, input_dims=(0,), input_range=None):
        self.weights = np.asarray(weights, dtype=np.float64)
        self.means = np.asarray(means, dtype=np.float64)
        self.covariances = np.asarray(covariances, dtype=np.float64)
        k, d = self.means.shape
        if self.weights.shape != (k,) or self.covariances.shape != (k, d, d):
            raise ValueError(
                f"GMR: weights {self.weights.shape}, means {self.means.shape} and covariances "
                f"{self.covariances.shape} do not describe one K-component, D-dimensional GMM"
            )
        self.input_dims = np.asarray(input_dims, dtype=np.int64)
        self.output_dims = np.setdiff1d(np.arange(d), self.input_dims)
        if self.input_dims.size == 0 or self.output_dims.size == 0:
            raise ValueError(f"GMR: input_dims {list(input_dims)} leave no inputs or outputs")
        self.input_range = None if input_range is None else np.asarray(input_range, float)
        i, o = self.input_dims, self.output_dims
        s_xx = self.covariances[:, i][:, :, i]
        s_yx = self.covariances[:, o][:, :, i]
        s_yy = self.covariances[:, o][:, :, o]
        if not (
            np.all(np.isfinite(self.weights))
            and np.all(np.isfinite(self.means))
            and np.all(np.isfinite(self.covariances))
        ):
            raise ValueError("GMR: weights, means and covariances must be finite")
        # The input blocks must be invertible: check before inverting, naming the component.
        sign, logdet = np.linalg.slogdet(s_xx)
        eigenvalues = np.linalg.eigvalsh(s_xx)
        scale = np.maximum(np.abs(eigenvalues).max(axis=1), np.finfo(float).tiny)
        degenerate = (sign <= 0) | (eigenvalues.min(axis=1) <= 1e-12 * scale)
        if np.any(degenerate):
            k_bad = int(np.flatnonzero(degenerate)[0])
            raise ValueError(
                f"GMR: the input covariance of component {k_bad} is singular or not positive "
                f"definite (eigenvalues {eigenvalues[k_bad].tolist()}); the inputs of that "
                "component do not vary: fit with a regularisation (reg_covar) or fewer components"
            )
        # Per component: gain A_k = S_yx S_xx^-1 and the conditional covariance (constant in x).
        self._s_xx_inv = np.linalg.inv(s_xx)
        self._gain = s_yx @ self._s_xx_inv
        self._cond_cov = s_yy - self._gain @ np.swapaxes(s_yx, 1, 2)
        self._log_norm = np.log(self.weights) - 0.5 * (logdet + i.size * np.log(2 * np.pi))

    @classmethod
    def from_sklearn(cls, model, input_dims=(0,), input_range=None) -> GMR:
        """From a fitted full-covariance ``sklearn.mixture.GaussianMixture``."""
        if model.covariance_type != "full":
            raise ValueError(f"GMR: needs covariance_type='full', got {model.covariance_type!r}")
        return cls(model.weights_, model.means_, model.covariances_, input_dims, input_range)

    def responsibilities(self, x: np.ndarray) -> np.ndarray:
        """(Q, K) array :math:`h_k(x)` for queries ``x`` of shape (Q,) or (Q, len(input_dims))."""
        return np.exp(self._log_responsibilities(self._queries(x)))

    def predict(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Conditional mean (Q, d_out) and covariance (Q, d_out, d_out) at the queries ``x``."""
        xq = self._queries(x)
        h = np.exp(self._log_responsibilities(xq))  # (Q, K)
        diff = xq[:, None, :] - self.means[None, :, self.input_dims]  # (Q, K, d_in)
        mu_k = self.means[None, :, self.output_dims] + np.einsum("koi,qki->qko", self._gain, diff)
        mean = np.einsum("qk,qko->qo", h, mu_k)
        second = np.einsum("qk,kab->qab", h, self._cond_cov) + np.einsum(
            "qk,qka,qkb->qab", h, mu_k, mu_k
        )
        cov = second - mean[:, :, None] * mean[:, None, :]
        return mean, 0.5 * (cov + np.swapaxes(cov, 1, 2))

    def _queries(self, x: np.ndarray) -> np.ndarray:
        xq = np.asarray(x, dtype=np.float64)
        if xq.ndim == 1:
            xq = xq[:, None]
        if xq.ndim != 2 or xq.shape[1] != self.input_dims.size:
            raise ValueError(
                f"GMR: queries must be (Q,) or (Q, {self.input_dims.size}), got {np.shape(x)}"
            )
        if not np.all(np.isfinite(xq)):
            raise ValueError("GMR: queries hold NaN or inf")
        if self.input_range is not None:
            xq = np.clip(xq, self.input_range[0], self.input_range[1])
        return xq

    def _log_responsibilities(self, xq: np.ndarray) -> np.ndarray:
        diff = xq[:, None, :] - self.means[None, :, self.input_dims]
        maha = np.einsum("qki,kij,qkj->qk", diff, self._s_xx_inv, diff)
        log_p = self._log_norm[None, :] - 0.5 * maha
        return log_p - logsumexp(log_p, axis=1, keepdims=True)


def _matrix(data: np.ndarray, name: str) -> np.ndarray:
    x = np.asarray(data, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] < 1:
        raise ValueError(f"{name} must be a (N, D) array, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} has NaN or inf at row {int(np.argwhere(~np.isfinite(x))[0][0])}")
    return x
