"""Experiments on the simulated cell: the segmented-DMP pipeline and the paper's Experiment 2.

:func:`run_pipeline` is the paper's method end to end (teach, detect, segment, learn,
generalize, execute, report); :func:`run_generalization` is its Experiment 2 / Fig. 7 (regular
vs segmented DMPs as the insertion target moves); :func:`run_table2` its Table II (success
rates at the original goal, a new position, a new position and yaw). These import the
simulator (pybullet).
"""

from segdmp.experiments._generalization import (
    DEFAULT_OFFSETS_MM,
    GeneralizationRecord,
    execute_primitive,
    plot_generalization,
    run_generalization,
)
from segdmp.experiments._pipeline import (
    DETECTORS,
    PIPELINE_FILES,
    PipelineResult,
    make_detector,
    plot_phases,
    run_pipeline,
)
from segdmp.experiments._report import (
    PATH_ERROR_TOLERANCE_MM,
    compare_with_report,
    format_records,
    generalization_report,
    read_generalization_report,
)
from segdmp.experiments._table2 import (
    COMPLIANT_GRASP_FORCE_LIMIT_N,
    CONDITIONS,
    MAX_GRASP_TILT_DEG,
    METHODS,
    PAPER_CONDITIONS,
    PAPER_TABLE2,
    Method,
    Table2FileError,
    Table2Record,
    demonstration_seeds,
    draw_grasp_tilt_deg,
    draw_targets,
    execute_with_guarded_search,
    execute_with_search,
    format_table2,
    run_demonstration,
    run_table2,
    summarize_table2,
    table2_report,
    wilson_interval,
)
from segdmp.experiments._task_primitive import (
    DEFAULT_SPEED_FACTORS,
    TaskPrimitive,
    insertion_path_error_m,
    learn_regular,
    learn_segmented,
    learn_segmented_height,
)

__all__ = [
    "COMPLIANT_GRASP_FORCE_LIMIT_N",
    "CONDITIONS",
    "MAX_GRASP_TILT_DEG",
    "METHODS",
    "Method",
    "PAPER_CONDITIONS",
    "PAPER_TABLE2",
    "Table2FileError",
    "Table2Record",
    "demonstration_seeds",
    "draw_grasp_tilt_deg",
    "draw_targets",
    "execute_with_search",
    "execute_with_guarded_search",
    "format_table2",
    "run_demonstration",
    "run_table2",
    "summarize_table2",
    "table2_report",
    "wilson_interval",
    "DEFAULT_OFFSETS_MM",
    "DEFAULT_SPEED_FACTORS",
    "DETECTORS",
    "GeneralizationRecord",
    "PATH_ERROR_TOLERANCE_MM",
    "PIPELINE_FILES",
    "PipelineResult",
    "TaskPrimitive",
    "compare_with_report",
    "execute_primitive",
    "format_records",
    "generalization_report",
    "insertion_path_error_m",
    "learn_regular",
    "learn_segmented",
    "learn_segmented_height",
    "make_detector",
    "plot_generalization",
    "plot_phases",
    "read_generalization_report",
    "run_generalization",
    "run_pipeline",
]
