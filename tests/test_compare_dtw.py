"""Exact DTW: against a plain double loop, against dtw-python, and its invariants."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from segdmp.compare import dtw, dtw_similarity

HAVE_DTW_PYTHON = importlib.util.find_spec("dtw") is not None


def _loop_dtw(a, b):
    """The report's Listing 3, verbatim in spirit: the reference recurrence."""
    n, m = len(a), len(b)
    d = np.full((n + 1, m + 1), np.inf)
    d[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost = np.linalg.norm(a[i - 1] - b[j - 1])
            d[i, j] = cost + min(d[i - 1, j], d[i, j - 1], d[i - 1, j - 1])
    return d[n, m]


def _walk(rng, n):
    return np.cumsum(rng.normal(scale=0.01, size=(n, 3)), axis=0)


points = st.integers(1, 25).flatmap(
    lambda n: arrays(np.float64, (n, 3), elements=st.floats(-1, 1, allow_subnormal=False))
)


@settings(deadline=None, max_examples=60)
@given(points, points)
def test_equals_the_double_loop(a, b):
    result = dtw(a, b)
    assert result.distance == pytest.approx(_loop_dtw(a, b), rel=1e-12, abs=1e-12)
    assert result.normalized_distance == pytest.approx(result.distance / (len(a) + len(b)))


@settings(deadline=None, max_examples=60)
@given(points, points)
def test_path_is_monotone_and_costs_sum_to_the_distance(a, b):
    result = dtw(a, b)
    path = result.path
    assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (len(a) - 1, len(b) - 1)
    steps = np.diff(path, axis=0)
    assert np.all((steps >= 0) & (steps <= 1)) and np.all(steps.sum(axis=1) >= 1)
    costs = np.linalg.norm(a[path[:, 0]] - b[path[:, 1]], axis=1)
    assert costs.sum() == pytest.approx(result.distance, rel=1e-9, abs=1e-12)


@settings(deadline=None, max_examples=30)
@given(points, points)
def test_symmetric_and_zero_on_itself(a, b):
    assert dtw(a, b).distance == pytest.approx(dtw(b, a).distance, rel=1e-12, abs=1e-12)
    assert dtw(a, a).distance == 0.0


def test_time_warped_copy_has_zero_distance():
    rng = np.random.default_rng(0)
    a = _walk(rng, 50)
    b = np.repeat(a, rng.integers(1, 4, size=50), axis=0)  # the same path, slower in places
    assert dtw(a, b).distance == 0.0


@pytest.mark.skipif(
    not HAVE_DTW_PYTHON, reason="dtw-python is not installed (pip install dtw-python)"
)
@pytest.mark.parametrize(("n", "m"), [(1, 1), (1, 7), (9, 1), (70, 90), (700, 900)])
def test_equals_dtw_python_to_1e9(n, m):
    import dtw as dtw_python

    rng = np.random.default_rng(n * 1000 + m)
    a, b = _walk(rng, n), _walk(rng, m)
    ref = dtw_python.dtw(a, b, dist_method="euclidean", step_pattern="symmetric1")
    result = dtw(a, b)
    assert abs(result.distance - ref.distance) <= 1e-9
    np.testing.assert_array_equal(result.path, np.column_stack([ref.index1, ref.index2]))


def test_one_dimensional_input_and_bad_input():
    assert dtw(np.array([0.0, 1.0, 2.0]), np.array([0.0, 2.0])).distance == pytest.approx(1.0)
    with pytest.raises(ValueError, match="3 dimensions per point, b has 2"):
        dtw(np.zeros((4, 3)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="b has NaN or inf at point 2"):
        dtw(np.zeros((4, 3)), np.array([[0, 0, 0], [0, 0, 0], [np.nan, 0, 0]]))
    with pytest.raises(ValueError, match="downsample"):
        dtw(np.zeros((20_000, 1)), np.zeros((20_000, 1)))


def test_similarity_matrix_uses_the_reports_normalisation():
    rng = np.random.default_rng(3)
    base = _walk(rng, 60)
    seqs = [base, base + 0.001, base + 0.05, base[::2] + 0.02]
    sim = dtw_similarity(seqs, ["a", "b", "c", "d"])
    d = sim.normalized_distance
    for i in range(4):
        for j in range(4):
            if i != j:
                assert d[i, j] == pytest.approx(dtw(seqs[i], seqs[j]).normalized_distance)
    off = ~np.eye(4, dtype=bool)
    lo, hi = d[off].min(), d[off].max()
    np.testing.assert_allclose(sim.similarity[off], 1 - (d[off] - lo) / (hi - lo))
    np.testing.assert_array_equal(np.diag(sim.similarity), 1.0)
    assert sim.most_similar == ("a", "b")
    assert sim.similarity[0, 1] == 1.0 and sim.similarity[off].min() == 0.0
    np.testing.assert_array_equal(sim.similarity, sim.similarity.T)


def test_similarity_needs_two_sequences_and_matching_names():
    with pytest.raises(ValueError, match="at least 2"):
        dtw_similarity([np.zeros((3, 3))])
    with pytest.raises(ValueError, match="1 names for 2"):
        dtw_similarity([np.zeros((3, 3))] * 2, ["x"])
    assert dtw_similarity([np.zeros((3, 3))] * 2).similarity.tolist() == [[1, 1], [1, 1]]


def test_dtw_on_strings_is_a_clear_error():
    import pytest

    from segdmp.compare import dtw

    with pytest.raises(ValueError, match="must hold numbers .* got dtype <U"):
        dtw(["a", "b"], ["c"])
