"""The paper's task segmentation: five phases from gripper events and the detected insertion.

Sec. IV-B of the paper splits one kinesthetic demonstration into *initial approach - pickup -
insertion approach - insertion - retraction*, using the gripper activations and the insertion
that the CNN finds in the force-torque signal. The approach point is found "by taking the robot
position at the insertion and retreating a certain distance along the approach path": from the
detected insertion's **end** (more reliable than its start, Sec. VI-A), 50 mm back along the
demonstrated path, measured as the sum of point-to-point Euclidean distances. The paper names an
alternative, "to retreat a set distance vertically" (``approach_rule="height"``): the approach
point is then the last sample at least that distance above the insertion end. The two differ
where the path near the seat is long and low: a demonstrator who bounces on the seat or wiggles
spends the 50 mm of path within a few millimetres of the bottom, and the path rule then puts the
whole descent into the insertion approach.

Phase boundaries (sample indices, half-open ranges ``[start, stop)``):

==================== ===============================================================
phase                range
==================== ===============================================================
initial approach     ``[0, close)``: from the start to the gripper close command
pickup               ``[close, lift_end)``: the grasp, then the lift-off until the TCP
                     has travelled ``pickup_lift_m`` (50 mm) of path from the grasp
insertion approach   ``[lift_end, approach_point)``
insertion            ``[approach_point, insertion_end)``
retraction           ``[insertion_end, N)``
==================== ===============================================================

The pickup phase is not defined in the paper beyond its name; ending it a fixed path length after
the grasp mirrors the approach-point rule and keeps the pause while the gripper closes inside
its own primitive, so it stays a pause when a later goal moves (the sliding of the paper's
Figs. 1-2).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from segdmp.data import Demonstration, DemonstrationError, Phase
from segdmp.segment._gripper import gripper_events

__all__ = [
    "PHASE_NAMES",
    "TaskSegmentation",
    "SegmentationError",
    "segment_task",
    "APPROACH_RULES",
    "retreat_along_path",
    "retreat_vertically",
    "advance_along_path",
    "ground_truth_detector",
]

PHASE_NAMES = ("initial_approach", "pickup", "insertion_approach", "insertion", "retraction")
_PHASE_CODES = dict(zip(PHASE_NAMES, (p for p in Phase if p != Phase.OTHER), strict=True))

APPROACH_RULES = ("path", "height")
"""How the approach point retreats from the insertion end: along the path, or vertically."""

Detector = Callable[[Demonstration], np.ndarray]
"""A detector maps a demonstration to its insertions, a (K, 2) array of [start, end) indices."""


class SegmentationError(DemonstrationError):
    """A phase cannot be found; the message says which phase, and where in which file."""


@dataclasses.dataclass(frozen=True)
class TaskSegmentation:
    """The five phases of one demonstration, as half-open sample ranges.

    Attributes
    ----------
    phases : dict of str -> (int, int)
        ``[start, stop)`` per phase name, in :data:`PHASE_NAMES` order; they tile ``[0, N)``.
    grasp_index, release_index : int
        First samples with the gripper command closed, then open again (``release_index`` is
        ``None`` when the part is never released).
    insertion_interval : (int, int)
        The detected insertion ``[start, end)``.
    approach_point_index : int
        Start of the insertion phase: ``approach_distance_m`` before the insertion end, along
        the path or vertically (``approach_rule`` of :func:`segment_task`).
    """

    phases: dict[str, tuple[int, int]]
    grasp_index: int
    release_index: int | None
    insertion_interval: tuple[int, int]
    approach_point_index: int

    def phase_codes(self, n_samples: int) -> np.ndarray:
        """(N,) int8 array of :class:`segdmp.data.Phase` codes, one per sample."""
        codes = np.zeros(n_samples, dtype=np.int8)
        for name, (start, stop) in self.phases.items():
            codes[start:stop] = int(_PHASE_CODES[name])
        return codes

    def split(self, demo: Demonstration) -> dict[str, Demonstration]:
        """The demonstration cut into one Demonstration per phase.

        Consecutive pieces share their boundary sample, so each primitive learned from a piece
        starts exactly where the previous one ends.
        """
        pieces = {}
        for name, (start, stop) in self.phases.items():
            pieces[name] = demo.slice(start, min(stop + 1, demo.n_samples))
        return pieces


def _path_lengths(positions_m: np.ndarray) -> np.ndarray:
    steps = np.linalg.norm(np.diff(positions_m, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(steps)])


def retreat_along_path(positions_m: np.ndarray, end_index: int, distance_m: float) -> int:
    """The last sample at least ``distance_m`` of path before ``end_index``.

    The path length between samples ``i < j`` is :math:`\\sum_{k=i}^{j-1} \\lVert p_{k+1} -
    p_k \\rVert`, the paper's "point-to-point Euclidean distance". Returns 0 when the whole path
    before ``end_index`` is shorter than ``distance_m``.
    """
    positions_m = np.asarray(positions_m, dtype=float)
    if not 0 <= end_index < len(positions_m):
        raise IndexError(f"end_index {end_index} outside [0, {len(positions_m)})")
    if distance_m < 0:
        raise ValueError(f"distance_m must be >= 0, got {distance_m}")
    travelled = _path_lengths(positions_m)
    remaining = travelled[end_index] - travelled[: end_index + 1]
    candidates = np.flatnonzero(remaining >= distance_m)
    return int(candidates[-1]) if candidates.size else 0


def retreat_vertically(
    positions_m: np.ndarray, end_index: int, height_m: float, start_index: int = 0
) -> int:
    r"""The last sample in ``[start_index, end_index]`` at least ``height_m`` above ``end_index``.

    :math:`\max \{ s \le i \le e : z_i - z_e \ge h \}` (z up). When no sample in the range is
    that high (a part carried lower than ``height_m`` above its seat), the highest one (the
    last of equals): the approach point is then where the descent to the seat begins.
    """
    positions_m = np.asarray(positions_m, dtype=float)
    if not 0 <= start_index <= end_index < len(positions_m):
        raise IndexError(
            f"need 0 <= start_index {start_index} <= end_index {end_index} < {len(positions_m)}"
        )
    if height_m < 0:
        raise ValueError(f"height_m must be >= 0, got {height_m}")
    rise = positions_m[start_index : end_index + 1, 2] - positions_m[end_index, 2]
    candidates = np.flatnonzero(rise >= height_m)
    if candidates.size:
        return start_index + int(candidates[-1])
    return start_index + int(len(rise) - 1 - np.argmax(rise[::-1]))


def advance_along_path(positions_m: np.ndarray, start_index: int, distance_m: float) -> int:
    """The first sample at least ``distance_m`` of path after ``start_index`` (or the last one)."""
    positions_m = np.asarray(positions_m, dtype=float)
    if not 0 <= start_index < len(positions_m):
        raise IndexError(f"start_index {start_index} outside [0, {len(positions_m)})")
    travelled = _path_lengths(positions_m)
    ahead = travelled[start_index:] - travelled[start_index]
    candidates = np.flatnonzero(ahead >= distance_m)
    return start_index + int(candidates[0]) if candidates.size else len(positions_m) - 1


def ground_truth_detector(demo: Demonstration) -> np.ndarray:
    """The simulator's ground-truth insertions: a detector for teaching and for tests."""
    if demo.insertion_intervals is None:
        raise SegmentationError(f"{demo.source}: no ground-truth insertion_intervals recorded")
    return np.asarray(demo.insertion_intervals)


def segment_task(
    demo: Demonstration,
    detector: Detector = ground_truth_detector,
    approach_distance_m: float = 0.05,
    pickup_lift_m: float = 0.05,
    approach_rule: str = "path",
) -> TaskSegmentation:
    """Split one insertion demonstration into the paper's five phases (Sec. IV-B.3).

    Parameters
    ----------
    demo : Demonstration
        Needs ``gripper_command``.
    detector : callable
        ``detector(demo) -> (K, 2)`` insertion intervals: the CNN's
        (``segdmp.cnn.detect_insertions(model, demo).segments``), a force-threshold baseline, or
        :func:`ground_truth_detector`. Exactly one insertion must be found.
    approach_distance_m : float
        Distance retreated from the insertion end to the approach point (paper: 50 mm).
    pickup_lift_m : float
        Path length after the grasp that ends the pickup phase.
    approach_rule : {"path", "height"}
        ``"path"`` (the paper's): ``approach_distance_m`` of path back
        (:func:`retreat_along_path`); ``"height"`` (the paper's alternative): the last sample
        ``approach_distance_m`` above the insertion end after the pickup, or the highest one if
        none is that high (:func:`retreat_vertically`).

    Raises
    ------
    SegmentationError
        No gripper close, no or several insertions, an insertion before the grasp, or phases
        too short to learn (fewer than 2 samples), with the file and sample indices named.
    """
    where = demo.source
    if approach_rule not in APPROACH_RULES:
        raise ValueError(f"approach_rule must be one of {APPROACH_RULES}, got {approach_rule!r}")
    n = demo.n_samples
    grasps = [e for e in gripper_events(demo) if e.closes]
    if not grasps:
        raise SegmentationError(
            f"{where}: no gripper close in gripper_command, so the pickup cannot be found"
        )
    grasp = grasps[0].index
    releases = [e.index for e in gripper_events(demo) if not e.closes and e.index > grasp]
    release = releases[0] if releases else None

    intervals = np.asarray(detector(demo), dtype=np.int64).reshape(-1, 2)
    if len(intervals) == 0:
        raise SegmentationError(f"{where}: no insertion detected, so the task cannot be segmented")
    if len(intervals) > 1:
        spans = ", ".join(f"[{a}, {b})" for a, b in intervals.tolist())
        raise SegmentationError(
            f"{where}: {len(intervals)} insertions detected (samples {spans}); segment_task "
            "expects one insertion per demonstration"
        )
    insertion_start, insertion_end = (int(v) for v in intervals[0])
    if not 0 <= insertion_start < insertion_end <= n:
        raise SegmentationError(
            f"{where}: detected insertion [{insertion_start}, {insertion_end}) is outside [0, {n}]"
        )
    if insertion_start <= grasp:
        raise SegmentationError(
            f"{where}: the detected insertion starts at sample {insertion_start}, before the "
            f"gripper closes at sample {grasp}"
        )
    end = min(insertion_end, n - 2)  # keep at least a 2-sample retraction
    lift_end = advance_along_path(demo.position_m, grasp, pickup_lift_m)
    if approach_rule == "path":
        approach = retreat_along_path(demo.position_m, end, approach_distance_m)
    else:
        # an insertion inside the lift leaves no insertion approach: the check below says so
        approach = retreat_vertically(demo.position_m, end, approach_distance_m, min(lift_end, end))
    bounds = {
        "initial_approach": (0, grasp),
        "pickup": (grasp, lift_end),
        "insertion_approach": (lift_end, approach),
        "insertion": (approach, end),
        "retraction": (end, n),
    }
    for name, (start, stop) in bounds.items():
        if stop - start < 2:
            raise SegmentationError(
                f"{where}: phase {name} spans samples [{start}, {stop}), fewer than 2; "
                f"(grasp {grasp}, lift end {lift_end}, approach point {approach}, insertion end "
                f"{end}); is approach_distance_m={approach_distance_m} (rule "
                f"{approach_rule!r}) or pickup_lift_m={pickup_lift_m} more than the demonstration "
                "holds?"
            )
    return TaskSegmentation(
        phases=bounds,
        grasp_index=grasp,
        release_index=release,
        insertion_interval=(insertion_start, insertion_end),
        approach_point_index=approach,
    )
