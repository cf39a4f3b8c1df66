"""The reproduction error of a DMP fitted on a segment, measured on one time base.

The course report (Sec. 3.2) fitted each DMP on gap-cleaned, resampled time, rolled it out on
that time base and compared the rollout with the original samples re-interpolated on the
*original* clock's normalised time: the two time bases differ wherever a gap was cleaned, so its
147 mm "error" is mostly a time shift. Here the demonstration is preprocessed once
(:func:`segdmp.preprocess.clean_gaps`, :func:`segdmp.preprocess.resample_uniform`), the DMP is
fitted on it and rolled out on exactly the same times, and the error is

.. math:: e = \\frac{1}{n} \\sum_{k} \\lVert y_{\\mathrm{DMP}}(t_k) - y(t_k) \\rVert \\quad [mm]

on that single grid.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.data import Demonstration
from segdmp.preprocess import clean_gaps, resample_uniform

__all__ = ["DMPReproduction", "dmp_reproduction_error"]


@dataclasses.dataclass(frozen=True)
class DMPReproduction:
    """The outcome of :func:`dmp_reproduction_error`.

    Attributes
    ----------
    error_mm : float
        Mean Euclidean distance between rollout and demonstration on the common grid, mm.
    max_error_mm : float
        Largest distance on the grid, mm.
    t_s : (n,) array
        The common time grid (gap-cleaned, uniform), seconds.
    demonstrated_m, reproduced_m : (n, 3) arrays
        The preprocessed demonstration and the DMP rollout on ``t_s``.
    """

    error_mm: float
    max_error_mm: float
    t_s: np.ndarray
    demonstrated_m: np.ndarray
    reproduced_m: np.ndarray


def dmp_reproduction_error(
    segment: Demonstration,
    *,
    n_kernels: int = 50,
    gap_threshold_s: float = 0.15,
    nominal_step_s: float = 0.05,
    step_s: float = 0.01,
) -> DMPReproduction:
    """Fit a :class:`segdmp.dmp.DMP` to a segment's positions and measure it on one time base.

    Parameters
    ----------
    segment : Demonstration
        The samples to reproduce (e.g. ``Segment.of(demo)``).
    n_kernels : int
        Basis functions per dimension (the report: 50).
    gap_threshold_s, nominal_step_s, step_s : float
        Preprocessing, as the report (0.15 s, 0.05 s, 0.01 s).
    """
    from segdmp.dmp import DMP

    cleaned = clean_gaps(
        segment.t_s, gap_threshold_s=gap_threshold_s, nominal_step_s=nominal_step_s
    )
    t, y = resample_uniform(cleaned.t_s, segment.position_m, step_s=step_s)
    dmp = DMP.fit(t, y, n_kernels=n_kernels)
    rollout = dmp.rollout(t_s=t)
    reproduced = np.asarray(rollout.y, dtype=np.float64)
    if reproduced.shape != y.shape or not np.allclose(np.asarray(rollout.t), t):
        raise RuntimeError(
            f"DMP rollout returned shape {reproduced.shape} on its own times; expected {y.shape} "
            "on the requested grid"
        )
    distance = np.linalg.norm(reproduced - y, axis=1) * 1000.0
    return DMPReproduction(float(distance.mean()), float(distance.max()), t, y, reproduced)
