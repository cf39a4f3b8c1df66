"""Benchmark: exact DTW and GMR prediction, segdmp against its peers, in one run.

DTW on 700 x 900 three-dimensional points (random walks with 1 cm steps, seed 0), Euclidean
local cost, symmetric1 steps, distance *and* warping path:

- segdmp.compare.dtw (anti-diagonal vectorised numpy, exact),
- pure-Python double loops: the textbook one (lists, ``math.dist``, ``min``), the course
  report's Listing 3 (scipy ``cdist``, then a Python loop over a numpy table), and a hand-tuned
  one (costs from ``cdist``, two rolling rows of floats, no ``min`` call),
- dtw-python (``dtw(a, b, step_pattern="symmetric1")``, C core).

GMR: 14 components fitted (seeded) to 2200 x 4 samples (11 demonstrations x 200 points of
``[phase, x, y, z]``); prediction at 200 query times by segdmp.compare.GMR (mean and covariance)
and by the ``gmr`` package (mean only).

Each timing is the median of 15 (DTW) or 21 (GMR) calls after one warm-up call; the slow
Python loops get one warm-up and one timed call. Ratios are computed within this run, because
the machine is shared. Run with ``OMP_NUM_THREADS=1``:

    OMP_NUM_THREADS=1 .venv/bin/python bench/dtw_peers.py
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np
from scipy.spatial.distance import cdist

from segdmp.compare import GMR, dtw, fit_gmm


def textbook_loop_dtw(a: np.ndarray, b: np.ndarray) -> float:
    """The recurrence as a textbook pure-Python double loop: lists, math.dist, min()."""
    pa, pb = a.tolist(), b.tolist()
    n, m = len(pa), len(pb)
    inf = float("inf")
    d = [[inf] * (m + 1) for _ in range(n + 1)]
    d[0][0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost = math.dist(pa[i - 1], pb[j - 1])
            d[i][j] = cost + min(d[i - 1][j], d[i][j - 1], d[i - 1][j - 1])
    return d[n][m]


def report_loop_dtw(a: np.ndarray, b: np.ndarray) -> float:
    """The course report's Listing 3: scipy cdist, then a Python loop over a numpy table."""
    dist_matrix = cdist(a, b, metric="euclidean")
    n, m = dist_matrix.shape
    table = np.full((n + 1, m + 1), np.inf)
    table[0, 0] = 0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost = dist_matrix[i - 1, j - 1]
            table[i, j] = cost + min(table[i - 1, j], table[i, j - 1], table[i - 1, j - 1])
    return float(table[n, m])


def tuned_loop_dtw(a: np.ndarray, b: np.ndarray) -> float:
    """A hand-tuned pure-Python loop: costs from C (cdist), two rolling rows, no min()."""
    cost = cdist(a, b).tolist()
    n, m = len(cost), len(cost[0])
    inf = float("inf")
    prev = [0.0] + [inf] * m
    for i in range(n):
        row = cost[i]
        cur = [inf] * (m + 1)
        for j in range(m):
            best = prev[j + 1]
            if cur[j] < best:
                best = cur[j]
            if prev[j] < best:
                best = prev[j]
            cur[j + 1] = row[j] + best
        prev = cur
    return prev[m]


def median_ms(fn, repeats: int) -> tuple[float, object]:
    result = fn()  # warm-up (imports, caches)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times), result


def bench_dtw() -> None:
    rng = np.random.default_rng(0)
    a = np.cumsum(rng.normal(scale=0.01, size=(700, 3)), axis=0)
    b = np.cumsum(rng.normal(scale=0.01, size=(900, 3)), axis=0)
    rows = []
    ms, ours = median_ms(lambda: dtw(a, b), 15)
    rows.append(("segdmp.compare.dtw (distance + path)", ms, ours.distance))
    for label, loop in (
        ("pure-Python double loop, textbook (distance)", textbook_loop_dtw),
        ("the report's Listing 3 loop (distance)", report_loop_dtw),
        ("pure-Python loop, hand-tuned (distance)", tuned_loop_dtw),
    ):
        ms, distance = median_ms(lambda loop=loop: loop(a, b), 1)
        rows.append((label, ms, distance))
    try:
        import dtw as dtw_python
    except ImportError:
        print("dtw-python is not installed: its row is skipped (pip install dtw-python)")
    else:
        ms, ref = median_ms(lambda: dtw_python.dtw(a, b, step_pattern="symmetric1"), 15)
        rows.append(("dtw-python 1.x, symmetric1 (distance + path)", ms, ref.distance))

    print("DTW, 700 x 900 points in 3-D, Euclidean cost")
    print(f"{'implementation':<48} {'ms':>9} {'distance':>14} {'x segdmp time':>14}")
    base = rows[0][1]
    for name, ms, distance in rows:
        print(f"{name:<48} {ms:9.1f} {distance:14.6f} {ms / base:14.2f}")
    print(
        f"segdmp is {rows[1][1] / base:.1f}x faster than the textbook pure-Python loop, "
        f"{rows[2][1] / base:.1f}x than the report's loop, {rows[3][1] / base:.1f}x than the "
        "hand-tuned loop"
    )
    if len(rows) == 5:
        print(f"segdmp takes {base / rows[4][1]:.2f}x dtw-python's time")
    print(f"largest distance difference: {max(abs(r[2] - ours.distance) for r in rows):.2e}")


def bench_gmr() -> None:
    rng = np.random.default_rng(0)
    phase = np.tile(np.linspace(0.0, 1.0, 200), 11)
    shift = np.repeat(rng.normal(scale=0.02, size=(11, 3)), 200, axis=0)
    curve = np.column_stack(
        [0.3 * np.sin(np.pi * phase), 0.4 * phase, 0.1 * np.sin(2 * np.pi * phase) ** 2]
    )
    data = np.column_stack([phase, curve + shift])
    model = fit_gmm(data, 14, seed=0)
    queries = np.linspace(0.0, 1.0, 200)
    ours = GMR.from_sklearn(model, input_range=[[0.0], [1.0]])
    rows = []
    ms, (mean, _) = median_ms(lambda: ours.predict(queries), 21)
    rows.append(("segdmp.compare.GMR.predict (mean + covariance)", ms, 0.0))
    try:
        from gmr import GMM
    except ImportError:
        print("gmr is not installed: its row is skipped (pip install gmr)")
    else:
        ref = GMM(model.n_components, model.weights_, model.means_, model.covariances_)
        ms, ref_mean = median_ms(lambda: ref.predict(np.array([0]), queries[:, None]), 21)
        rows.append(("gmr 2.x GMM.predict (mean only)", ms, float(np.max(np.abs(ref_mean - mean)))))
    print()
    print("GMR, 14 components, 2200 x 4 training samples, 200 query times")
    print(f"{'implementation':<48} {'ms':>9} {'max |mean diff|':>16} {'x segdmp time':>14}")
    base = rows[0][1]
    for name, ms, diff in rows:
        print(f"{name:<48} {ms:9.2f} {diff:16.1e} {ms / base:14.2f}")


if __name__ == "__main__":
    bench_dtw()
    bench_gmr()
