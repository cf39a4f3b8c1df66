"""Dynamic time warping (DTW), exact, with the warping path.

With the local cost :math:`c_{ij} = \\lVert a_i - b_j \\rVert_2` (Euclidean, as the course
report's Listing 3), the cumulative cost is

.. math:: D_{ij} = c_{ij} + \\min(D_{i-1,j},\\; D_{i,j-1},\\; D_{i-1,j-1}),\\qquad D_{00} = c_{00},

(the "symmetric1" step pattern: every matched pair counts once) and the DTW distance is
:math:`D_{n-1,m-1}`, the sum of the costs along the best monotone path. The report normalises it
by :math:`n + m`.

Vectorisation. Every cell of an anti-diagonal :math:`i + j = d` depends only on diagonals
:math:`d-1` and :math:`d-2`, so each diagonal is one vectorised step and the arithmetic is the
same, operation for operation, as the double loop: the result is exact, not an approximation.
(A row-by-row scan with ``np.minimum.accumulate`` needs differences of running sums for the
horizontal move, which changes the rounding.) The cumulative costs are stored skewed,
``Q[d, i] = D[i, d - i]``, so each diagonal is a contiguous row.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.distance import cdist

__all__ = ["DTWResult", "dtw"]

# The skewed table holds (n + m + 1) * (n + 1) float64; refuse sizes that would not fit a laptop.
_MAX_TABLE_CELLS = 30_000_000


@dataclasses.dataclass(frozen=True)
class DTWResult:
    """The outcome of :func:`dtw`.

    Attributes
    ----------
    distance : float
        Sum of Euclidean costs along the optimal warping path (same unit as the inputs).
    normalized_distance : float
        ``distance / (n + m)``: the course report's normalisation.
    path : (L, 2) int array
        Index pairs ``(i, j)`` from ``(0, 0)`` to ``(n - 1, m - 1)``, each step advancing
        ``i``, ``j`` or both by one.
    """

    distance: float
    normalized_distance: float
    path: np.ndarray


def dtw(a: np.ndarray, b: np.ndarray) -> DTWResult:
    """Exact DTW between two sequences of points, Euclidean local cost.

    Parameters
    ----------
    a : (n, D) or (n,) array
        First sequence (e.g. positions in metres).
    b : (m, D) or (m,) array
        Second sequence, same D.

    Returns
    -------
    DTWResult
        ``.distance``, ``.normalized_distance`` (distance / (n + m)) and ``.path``.

    Notes
    -----
    Ties between predecessors in the path are broken towards the diagonal move, then the move
    that advances ``a``, as dtw-python does.
    """
    a2, b2 = _points(a, "a"), _points(b, "b")
    if a2.shape[1] != b2.shape[1]:
        raise ValueError(f"dtw: a has {a2.shape[1]} dimensions per point, b has {b2.shape[1]}")
    n, m = a2.shape[0], b2.shape[0]
    if (n + m + 1) * (n + 1) > _MAX_TABLE_CELLS:
        raise ValueError(
            f"dtw: {n} x {m} points need a {(n + m + 1) * (n + 1) * 8 / 1e9:.1f} GB table; "
            "downsample the sequences (every k-th sample) first"
        )
    cost = cdist(a2, b2, metric="euclidean")
    table = _cumulative_skewed(cost)
    distance = float(table[n + m, n])
    return DTWResult(distance, distance / (n + m), _backtrack(table, n, m))


def _points(x: np.ndarray, name: str) -> np.ndarray:
    raw = np.asarray(x)
    if raw.dtype.kind not in "biuf":
        raise ValueError(
            f"dtw: {name} must hold numbers (points of an (N, D) or (N,) array), "
            f"got dtype {raw.dtype}"
        )
    arr = raw.astype(np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] < 1:
        raise ValueError(f"dtw: {name} must be (N, D) or (N,) with N >= 1, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        k = int(np.argwhere(~np.isfinite(arr))[0][0])
        raise ValueError(f"dtw: {name} has NaN or inf at point {k}")
    return arr


def _cumulative_skewed(cost: np.ndarray) -> np.ndarray:
    """Cumulative costs with a padding row/column, skewed: ``Q[d, i] = P[i, d - i]``.

    ``P`` is the padded table, ``P[0, 0] = 0``, ``P[0, j] = P[i, 0] = inf`` otherwise, and
    ``P[i, j] = cost[i-1, j-1] + min(P[i-1, j], P[i, j-1], P[i-1, j-1])`` for i, j >= 1.
    """
    n, m = cost.shape
    q = np.full((n + m + 1, n + 1), np.inf)
    q[0, 0] = 0.0
    # Skewed costs: row d holds cost[i-1, d-i-1] at column i; written through a strided view.
    skewed_cost = np.full((n + m + 1) * (n + 1), np.inf)
    itemsize = skewed_cost.itemsize
    # Element (i, j) of cost goes to flat position (i + j + 2) * (n + 1) + (i + 1).
    view = np.lib.stride_tricks.as_strided(
        skewed_cost[2 * (n + 1) + 1 :],
        shape=(n, m),
        strides=((n + 2) * itemsize, (n + 1) * itemsize),
        writeable=True,
    )
    view[...] = cost
    skewed_cost = skewed_cost.reshape(n + m + 1, n + 1)
    # Full rows (length n) instead of each diagonal's valid band: cells outside the band have
    # infinite cost and stay infinite, and fixed-length views keep the Python loop minimal.
    up_or_diag, here = q[:, :-1], q[:, 1:]  # here[d, i-1] = P[i, d-i]; up_or_diag: P[i-1, .]
    row_cost = skewed_cost[:, 1:]
    best = np.empty(n)
    for d in range(2, n + m + 1):
        np.minimum(up_or_diag[d - 1], here[d - 1], out=best)  # P[i-1, j], P[i, j-1]
        np.minimum(best, up_or_diag[d - 2], out=best)  # P[i-1, j-1]
        np.add(row_cost[d], best, out=here[d])
    return q


def _backtrack(q: np.ndarray, n: int, m: int) -> np.ndarray:
    """The optimal path from the skewed table, as 0-based index pairs."""
    i, j = n, m
    path = [(n - 1, m - 1)]
    while (i, j) != (1, 1):
        d = i + j
        diag = q[d - 2, i - 1]  # P[i-1, j-1]
        up = q[d - 1, i - 1]  # P[i-1, j]
        left = q[d - 1, i]  # P[i, j-1]
        if diag <= up and diag <= left:
            i, j = i - 1, j - 1
        elif up <= left:
            i -= 1
        else:
            j -= 1
        path.append((i - 1, j - 1))
    return np.array(path[::-1], dtype=np.int64)
