"""Insertion detection with a 1-D CNN on F/T and velocity signals (paper Sec. IV, Table I).

The network (:class:`InsertionCNN`) looks at 8 s windows (1000 samples at 125 Hz) of
``Fx Fy Fz Tx Ty Tz Vx Vy Vz`` and says whether an insertion is in the window and where.
:func:`detect_insertions` slides it over a whole demonstration (stride 10, the trunk run once) and
merges the confident windows into one segment per insertion; :func:`score_detections` scores
detections exactly as the paper's Table I (plus IoU, timing errors and Wilson intervals);
:class:`ForceThresholdDetector` is the simple baseline. Training: :func:`train_detector`;
weights: :func:`save_detector` / :func:`load_detector`.

This package imports torch; the evaluation and baseline functions themselves are pure numpy.
"""

from segdmp.cnn._baseline import ForceThresholdDetector, fit_force_threshold, hysteresis_segments
from segdmp.cnn._evaluation import (
    DetectionScores,
    coverage_ratio,
    intersection_over_union,
    match_segments,
    score_detections,
    wilson_interval,
)
from segdmp.cnn._inference import (
    DETECTION_THRESHOLD,
    MIN_WINDOWS,
    Detection,
    demonstration_signals,
    detect_insertions,
    detection_from_outputs,
    merge_window_segments,
    window_outputs,
)
from segdmp.cnn._model import N_SIGNALS, SIGNAL_NAMES, InsertionCNN
from segdmp.cnn._training import (
    TrainingConfig,
    TrainingResult,
    WindowSet,
    cosine_learning_rate,
    selection_key,
    signal_statistics,
    train_detector,
    validation_report,
)
from segdmp.cnn._weights import (
    MAX_WEIGHTS_BYTES,
    WeightsError,
    default_weights_path,
    load_detector,
    save_detector,
)
from segdmp.cnn._windows import (
    NEGATIVE_COVERAGE,
    POSITIVE_COVERAGE,
    WINDOW_SAMPLES,
    WINDOW_STRIDE,
    insertion_coverage,
    pad_signals,
    padded_length,
    window_labels,
    window_starts,
)

__all__ = [
    "DETECTION_THRESHOLD",
    "Detection",
    "DetectionScores",
    "ForceThresholdDetector",
    "InsertionCNN",
    "MAX_WEIGHTS_BYTES",
    "MIN_WINDOWS",
    "NEGATIVE_COVERAGE",
    "N_SIGNALS",
    "POSITIVE_COVERAGE",
    "SIGNAL_NAMES",
    "TrainingConfig",
    "TrainingResult",
    "WINDOW_SAMPLES",
    "WINDOW_STRIDE",
    "WeightsError",
    "WindowSet",
    "cosine_learning_rate",
    "coverage_ratio",
    "default_weights_path",
    "demonstration_signals",
    "detect_insertions",
    "detection_from_outputs",
    "fit_force_threshold",
    "hysteresis_segments",
    "insertion_coverage",
    "intersection_over_union",
    "load_detector",
    "match_segments",
    "merge_window_segments",
    "pad_signals",
    "padded_length",
    "save_detector",
    "score_detections",
    "selection_key",
    "signal_statistics",
    "train_detector",
    "validation_report",
    "wilson_interval",
    "window_labels",
    "window_outputs",
    "window_starts",
]
