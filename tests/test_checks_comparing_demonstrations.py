"""The notebook-08 checkers pass the reference solutions and catch typical wrong answers."""

from __future__ import annotations

import numpy as np

from segdmp.checks import comparing_demonstrations as cd


def _reference_cumulative_cost(local_cost):
    n, m = local_cost.shape
    padded = np.full((n + 1, m + 1), np.inf)
    padded[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            padded[i, j] = local_cost[i - 1, j - 1] + min(
                padded[i - 1, j], padded[i, j - 1], padded[i - 1, j - 1]
            )
    return padded[1:, 1:]


def _no_diagonal(local_cost):
    n, m = local_cost.shape
    padded = np.full((n + 1, m + 1), np.inf)
    padded[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            best = 0.0 if i == j == 1 else min(padded[i - 1, j], padded[i, j - 1])
            padded[i, j] = local_cost[i - 1, j - 1] + best
    return padded[1:, 1:]


def _zero_border(local_cost):
    # a classic slip: the padding row and column set to 0 instead of +infinity
    n, m = local_cost.shape
    padded = np.zeros((n + 1, m + 1))
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            padded[i, j] = local_cost[i - 1, j - 1] + min(
                padded[i - 1, j], padded[i, j - 1], padded[i - 1, j - 1]
            )
    return padded[1:, 1:]


def _not_done(local_cost):
    raise NotImplementedError()


def test_dtw_reference_passes():
    result = cd.check_dtw_cumulative_cost(_reference_cumulative_cost)
    assert result.passed, str(result)
    assert "6 cases" in result.message


def test_dtw_without_the_diagonal_move_fails_with_a_hint():
    result = cd.check_dtw_cumulative_cost(_no_diagonal)
    assert result.status == "failed"
    assert "D[1, 1]" in result.message
    assert "diagonal" in result.hint


def test_dtw_zero_border_fails_on_the_first_row():
    result = cd.check_dtw_cumulative_cost(_zero_border)
    assert result.status == "failed"
    assert "first row and column" in result.hint


def test_dtw_wrong_shape_and_stub():
    result = cd.check_dtw_cumulative_cost(lambda c: np.zeros((c.shape[0] + 1, c.shape[1] + 1)))
    assert result.status == "failed" and "shape" in result.message
    assert cd.check_dtw_cumulative_cost(_not_done).status == "not_done"


def _reference_conditional_mean(mean, covariance, t):
    return mean[1:] + covariance[1:, 0] / covariance[0, 0] * (t - mean[0])


def test_gmr_reference_passes():
    result = cd.check_gmr_component_mean(_reference_conditional_mean)
    assert result.passed, str(result)


def test_gmr_ignoring_the_correlation_fails_with_a_hint():
    result = cd.check_gmr_component_mean(lambda mean, cov, t: mean[1:])
    assert result.status == "failed"
    assert "unchanged" in result.hint


def test_gmr_dividing_by_the_standard_deviation_fails():
    result = cd.check_gmr_component_mean(
        lambda mean, cov, t: mean[1:] + cov[1:, 0] / np.sqrt(cov[0, 0]) * (t - mean[0])
    )
    assert result.status == "failed"
    assert "variance of time" in result.hint


def test_gmr_crash_is_reported_not_raised():
    result = cd.check_gmr_component_mean(lambda mean, cov, t: mean[5])
    assert result.status == "failed" and "IndexError" in result.message


def test_pause_reference_and_a_plain_rule_pass():
    assert cd.check_pauses(cd.reference_pauses).passed

    def plain(t, p, min_gap, max_motion):
        gap = np.diff(t)
        motion = np.linalg.norm(np.diff(p, axis=0), axis=1)
        return np.flatnonzero((gap > min_gap) & (motion < max_motion))

    assert cd.check_pauses(plain).passed


def test_pause_wrong_answers_fail_with_hints():
    def gap_only(t, p, min_gap, max_motion):
        return np.flatnonzero(np.diff(t) > min_gap)

    def after_gap(t, p, min_gap, max_motion):
        return cd.reference_pauses(t, p, min_gap, max_motion) + 1

    assert "moved 5 cm" in cd.check_pauses(gap_only).message
    assert "one too high" in cd.check_pauses(after_gap).message


def test_bic_reference_matches_scikit_learn():
    from sklearn.mixture import GaussianMixture

    rng = np.random.default_rng(0)
    data = np.vstack([rng.normal(0, 1, (150, 3)), rng.normal(4, 0.5, (150, 3))])
    for k in (1, 2, 4):
        model = GaussianMixture(k, random_state=0).fit(data)
        log_l = model.score(data) * len(data)
        assert np.isclose(cd.reference_gmm_bic(log_l, k, 3, len(data)), model.bic(data))
    assert cd.check_gmm_bic(cd.reference_gmm_bic).passed


def test_bic_wrong_answers_fail_with_hints():
    def sign(log_l, k, d, n):
        p = (k - 1) + k * d + k * d * (d + 1) // 2
        return 2 * log_l + p * np.log(n)

    def no_weights(log_l, k, d, n):
        return -2 * log_l + (k * d + k * d * (d + 1) // 2) * np.log(n)

    def aic(log_l, k, d, n):
        return -2 * log_l + 2 * ((k - 1) + k * d + k * d * (d + 1) // 2)

    assert "wrong sign" in cd.check_gmm_bic(sign).message
    assert "weights" in cd.check_gmm_bic(no_weights).message
    assert "AIC" in cd.check_gmm_bic(aic).message
