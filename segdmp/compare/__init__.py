"""Comparing several demonstrations: DTW, DTW similarity, GMM/GMR, complete vs piecewise.

Pure numpy/scipy (scikit-learn for the GMM fits, :mod:`segdmp.dmp` for the DMP reproduction
error); the analysis of the course report done with exact algorithms and like-for-like error
measures. :func:`analyse_demonstrations` is the report's whole analysis (``segdmp compare``).
"""

from segdmp.compare._analysis import (
    ComparisonAnalysis,
    analyse_demonstrations,
    load_demonstration_folder,
)
from segdmp.compare._complete_vs_piecewise import (
    GMRComparison,
    compare_complete_vs_piecewise,
    resample_on_phase,
)
from segdmp.compare._dmp_error import DMPReproduction, dmp_reproduction_error
from segdmp.compare._dtw import DTWResult, dtw
from segdmp.compare._gmm import GMR, BICSelection, fit_gmm, select_gmm_by_bic
from segdmp.compare._similarity import DTWSimilarity, dtw_similarity

__all__ = [
    "ComparisonAnalysis",
    "analyse_demonstrations",
    "load_demonstration_folder",
    "DTWResult",
    "dtw",
    "DTWSimilarity",
    "dtw_similarity",
    "GMR",
    "BICSelection",
    "fit_gmm",
    "select_gmm_by_bic",
    "GMRComparison",
    "compare_complete_vs_piecewise",
    "resample_on_phase",
    "DMPReproduction",
    "dmp_reproduction_error",
]
