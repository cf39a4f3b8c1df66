"""GMM fits with BIC and vectorised GMR: against the gmr package, clamping, determinism."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp.compare import GMR, fit_gmm, select_gmm_by_bic

HAVE_GMR = importlib.util.find_spec("gmr") is not None


def _demos(seed=0, n_demos=5, n=200):
    rng = np.random.default_rng(seed)
    t = np.tile(np.linspace(0, 1, n), n_demos)
    y = np.column_stack([np.sin(3 * t), np.cos(2 * t), t**2])
    return np.column_stack([t, y + rng.normal(scale=0.01, size=y.shape)])


@pytest.fixture(scope="module")
def fitted():
    data = _demos()
    return data, fit_gmm(data, 6, seed=0)


@pytest.mark.skipif(not HAVE_GMR, reason="the gmr package is not installed (pip install gmr)")
def test_gmr_equals_the_gmr_package(fitted):
    from gmr import GMM

    data, model = fitted
    ours = GMR.from_sklearn(model)
    ref = GMM(model.n_components, model.weights_, model.means_, model.covariances_)
    queries = np.linspace(0, 1, 37)
    mean, cov = ours.predict(queries)
    np.testing.assert_allclose(mean, ref.predict(np.array([0]), queries[:, None]), atol=1e-12)
    for q, c in zip(queries[::6], cov[::6], strict=True):
        conditional = ref.condition(np.array([0]), np.array([q])).to_mvn()
        np.testing.assert_allclose(c, conditional.covariance, atol=1e-12)


def test_gmr_matches_a_single_gaussian_by_hand():
    mean = np.array([1.0, 2.0, -1.0])
    cov = np.array([[2.0, 0.6, -0.4], [0.6, 1.0, 0.1], [-0.4, 0.1, 0.5]])
    gmr = GMR([1.0], mean[None], cov[None])
    x = np.array([0.0, 1.0, 3.0])
    mu, sigma = gmr.predict(x)
    expected = mean[1:] + np.outer(x - 1.0, cov[1:, 0] / 2.0)
    np.testing.assert_allclose(mu, expected)
    np.testing.assert_allclose(sigma[0], cov[1:, 1:] - np.outer(cov[1:, 0], cov[0, 1:]) / 2.0)


@settings(deadline=None, max_examples=25)
@given(st.floats(-5, 5), st.integers(0, 1000))
def test_responsibilities_sum_to_one_and_covariance_is_psd(x, seed):
    rng = np.random.default_rng(seed)
    k = 4
    a = rng.normal(size=(k, 3, 3))
    cov = a @ np.swapaxes(a, 1, 2) + 0.1 * np.eye(3)
    gmr = GMR(rng.dirichlet(np.ones(k)), rng.normal(size=(k, 3)), cov)
    h = gmr.responsibilities(np.array([x]))
    assert h.sum() == pytest.approx(1.0)
    _, sigma = gmr.predict(np.array([x]))
    assert np.all(np.linalg.eigvalsh(sigma[0]) > -1e-12)


def test_queries_are_clamped_to_the_demonstrated_range(fitted):
    _, model = fitted
    gmr = GMR.from_sklearn(model, input_range=[[0.0], [1.0]])
    mean, cov = gmr.predict(np.array([-3.0, 0.0, 1.0, 7.0]))
    np.testing.assert_array_equal(mean[0], mean[1])
    np.testing.assert_array_equal(mean[3], mean[2])
    np.testing.assert_array_equal(cov[3], cov[2])
    unclamped, _ = GMR.from_sklearn(model).predict(np.array([7.0]))
    assert np.linalg.norm(unclamped[0] - mean[2]) > 0.1  # what clamping prevents


def test_gmr_reproduces_the_mean_motion(fitted):
    data, model = fitted
    gmr = GMR.from_sklearn(model, input_range=[[0.0], [1.0]])
    t = np.linspace(0, 1, 200)
    mean, _ = gmr.predict(t)
    truth = np.column_stack([np.sin(3 * t), np.cos(2 * t), t**2])
    assert np.mean(np.linalg.norm(mean - truth, axis=1)) < 0.01


def test_bic_finds_the_number_of_clusters():
    rng = np.random.default_rng(1)
    centres = np.array([[0, 0], [5, 5], [0, 5]])
    data = np.vstack([c + rng.normal(scale=0.3, size=(150, 2)) for c in centres])
    selection = select_gmm_by_bic(data, range(1, 7), seed=0)
    assert selection.k == 3
    assert selection.bic[selection.k_values == 3][0] == selection.bic.min()
    assert selection.model.n_components == 3


def test_fits_are_seeded():
    data = _demos(seed=2)
    a = select_gmm_by_bic(data, range(1, 6), seed=7)
    b = select_gmm_by_bic(data, range(1, 6), seed=7)
    np.testing.assert_array_equal(a.bic, b.bic)
    np.testing.assert_array_equal(a.model.means_, b.model.means_)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="n_components must be in"):
        fit_gmm(np.zeros((3, 2)), 5)
    with pytest.raises(ValueError, match="NaN or inf at row 1"):
        fit_gmm(np.array([[0.0, 1.0], [np.nan, 0.0]]), 1)
    with pytest.raises(ValueError, match="do not describe"):
        GMR([1.0], np.zeros((1, 3)), np.eye(2)[None])
    gmr = GMR([1.0], np.zeros((1, 3)), np.eye(3)[None])
    with pytest.raises(ValueError, match=r"queries must be \(Q,\) or \(Q, 1\)"):
        gmr.predict(np.zeros((2, 2)))


def test_gmr_with_a_singular_input_covariance_is_a_clear_error():
    import numpy as np
    import pytest

    from segdmp.compare import GMR

    covariances = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 0.0], [0.0, 1.0]]])
    with pytest.raises(ValueError, match="input covariance of component 1 is singular"):
        GMR([0.5, 0.5], [[0.0, 0.0], [1.0, 1.0]], covariances)
