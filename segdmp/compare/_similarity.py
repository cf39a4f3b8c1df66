"""DTW similarity over a set of demonstrations, normalised as the course report does.

For every pair the report computes the normalised DTW distance
:math:`\\bar d_{ij} = D_{ij} / (n_i + n_j)` (Sec. 4.3.1) and maps the distances of all pairs
:math:`i \\ne j` linearly onto [0, 1]:

.. math:: s_{ij} = 1 - \\frac{\\bar d_{ij} - \\min_{k \\ne l} \\bar d_{kl}}
                         {\\max_{k \\ne l} \\bar d_{kl} - \\min_{k \\ne l} \\bar d_{kl}},
          \\qquad s_{ii} = 1,

so the most similar pair scores exactly 1.000 and the least similar 0.000 (when all pairs are
equally far apart, every score is 1). The scores rank pairs *within one set*; they are not
comparable across sets, and 1.000 does not mean "identical" (the report's demo1/demo2).
:attr:`DTWSimilarity.pair_rank` states the same ranking without a score that reads as a
likeness: 1 for the most similar of the set's pairs, ``K (K - 1) / 2`` for the least similar.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from segdmp.compare._dtw import dtw

__all__ = ["DTWSimilarity", "dtw_similarity"]


@dataclasses.dataclass(frozen=True)
class DTWSimilarity:
    """The outcome of :func:`dtw_similarity`.

    Attributes
    ----------
    names : list of str
        One name per sequence, in matrix order.
    normalized_distance : (K, K) array
        :math:`\\bar d_{ij}`, zero on the diagonal.
    similarity : (K, K) array
        :math:`s_{ij}` as in the module docstring, one on the diagonal.
    most_similar : tuple of str
        The pair with the smallest normalised distance (the first such pair in row order).
    """

    names: list[str]
    normalized_distance: np.ndarray
    similarity: np.ndarray
    most_similar: tuple[str, str]

    @property
    def pair_rank(self) -> np.ndarray:
        """(K, K) int array: each pair's rank within the set by normalised distance.

        1 is the closest pair, ``K (K - 1) / 2`` the farthest; equal distances share the lower
        rank; 0 on the diagonal (a sequence is not ranked against itself).
        """
        k = len(self.names)
        upper = np.triu_indices(k, 1)
        distances = self.normalized_distance[upper]
        ranks = 1 + np.searchsorted(np.sort(distances), distances, side="left")
        out = np.zeros((k, k), dtype=np.int64)
        out[upper] = ranks
        return out + out.T


def dtw_similarity(
    sequences: Sequence[np.ndarray], names: Sequence[str] | None = None, progress: bool = False
) -> DTWSimilarity:
    """DTW over every pair of ``sequences`` and the report's similarity normalisation.

    Parameters
    ----------
    sequences : sequence of (N_k, D) arrays
        At least two, e.g. positions in metres.
    names : sequence of str, optional
        Labels; ``demo1``, ``demo2``, ... by default.
    progress : bool
        Show a tqdm bar over the pairs.
    """
    k = len(sequences)
    if k < 2:
        raise ValueError(f"dtw_similarity: needs at least 2 sequences, got {k}")
    labels = [f"demo{i + 1}" for i in range(k)] if names is None else [str(n) for n in names]
    if len(labels) != k:
        raise ValueError(f"dtw_similarity: {len(labels)} names for {k} sequences")
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    if progress:
        from tqdm.auto import tqdm

        pairs = tqdm(pairs, desc="DTW pairs", leave=False)
    dist = np.zeros((k, k))
    for i, j in pairs:
        dist[i, j] = dist[j, i] = dtw(sequences[i], sequences[j]).normalized_distance
    off = ~np.eye(k, dtype=bool)
    lo, hi = dist[off].min(), dist[off].max()
    sim = np.ones((k, k)) if hi == lo else 1.0 - (dist - lo) / (hi - lo)
    np.fill_diagonal(sim, 1.0)
    masked = np.where(off, dist, np.inf)
    i, j = np.unravel_index(int(np.argmin(masked)), masked.shape)
    return DTWSimilarity(labels, dist, sim, (labels[min(i, j)], labels[max(i, j)]))
