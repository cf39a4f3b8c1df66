"""Keys each command's ``--json`` output must carry (the lists in the issues), shared by tests."""

COMPARE_KEYS = frozenset(
    {
        "n_demos",
        "segments",
        "dmp_error_mm",
        "dtw_similarity",
        "dtw_most_similar",
        "gmm_k_complete",
        "gmm_k_piecewise",
        "gmr_complete_error_mm",
        "gmr_piecewise_error_mm",
    }
)
"""``segdmp compare DIR --json``."""

CNN_EVALUATE_KEYS = frozenset(
    {
        "recall",
        "precision",
        "tp",
        "fp",
        "fn",
        "iou_recall",
        "iou_precision",
        "iou_recall_ci",
        "iou_precision_ci",
        "start_error_s",
        "end_error_s",
        "median_start_error_s",
        "p90_start_error_s",
        "p90_end_error_s",
        "by_task",
        "by_negative_kind",
        "headline",
        "detectors",
    }
)
"""``segdmp cnn evaluate --json``."""
