"""Segmenting demonstrations into motions.

Rules from the course report (pauses, points of interest) for pose logs without a gripper
channel, gripper-event segmentation for recordings that have one, and the paper's five task
phases (:func:`segment_task`) from gripper events plus a detected insertion.
"""

from segdmp.segment._contact import contact_force_N, contact_onset
from segdmp.segment._gripper import GripperEvent, gripper_events, segment_at_gripper_events
from segdmp.segment._pauses import (
    Pause,
    PauseSegmentation,
    Segment,
    find_pauses,
    segment_at_pauses,
)
from segdmp.segment._points_of_interest import PointOfInterest, points_of_interest, speed_mps
from segdmp.segment._task import (
    APPROACH_RULES,
    PHASE_NAMES,
    SegmentationError,
    TaskSegmentation,
    advance_along_path,
    ground_truth_detector,
    retreat_along_path,
    retreat_vertically,
    segment_task,
)

__all__ = [
    "Pause",
    "PauseSegmentation",
    "Segment",
    "find_pauses",
    "segment_at_pauses",
    "PointOfInterest",
    "points_of_interest",
    "speed_mps",
    "GripperEvent",
    "gripper_events",
    "segment_at_gripper_events",
    "contact_onset",
    "contact_force_N",
    "PHASE_NAMES",
    "SegmentationError",
    "TaskSegmentation",
    "segment_task",
    "APPROACH_RULES",
    "retreat_along_path",
    "retreat_vertically",
    "advance_along_path",
    "ground_truth_detector",
]
