"""Pause-based segmentation: the course report's rule (Sec. 3.3.1, Listing 1).

A ROS pose logger stops writing while the gripper actuates, so the moments of grasping and
releasing show up as *pauses*: a time gap between two consecutive samples longer than 0.5 s
across which the tool moved less than 15 mm. The stretch between two consecutive pauses is a
candidate pick-to-place motion; it is kept when its end points are more than 0.15 m apart, it
lasts more than 3 s and its height varies by more than 0.03 m (so it picks or places).

One deliberate difference from the report: its segments start at the sample *before* the first
pause's gap, so each segment begins with a jump of seconds in time. Here a segment runs from the
first sample after one pause's gap to the last sample before the next pause's gap, so no
segment contains a pause. Durations are measured the same way.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.data import Demonstration

__all__ = ["Pause", "Segment", "PauseSegmentation", "find_pauses", "segment_at_pauses"]


@dataclasses.dataclass(frozen=True)
class Pause:
    """A gap in the log between samples ``index`` and ``index + 1``.

    Attributes
    ----------
    index : int
        The last sample before the gap.
    t_s : float
        Time of that sample, seconds.
    gap_s : float
        Length of the gap, seconds.
    motion_m : float
        Distance the tool moved across the gap, metres.
    """

    index: int
    t_s: float
    gap_s: float
    motion_m: float


@dataclasses.dataclass(frozen=True)
class Segment:
    """Samples ``[start, stop)`` of a demonstration, with the report's acceptance measures.

    Attributes
    ----------
    start, stop : int
        Half-open sample-index range.
    duration_s : float
        Time from the first to the last sample of the segment, seconds.
    displacement_m : float
        Straight-line distance between the first and last position, metres: the report's
        "travel distance" (Listing 1 compares end points, not path length).
    z_range_m : float
        Largest minus smallest height within the segment, metres.
    kept : bool
        Whether the segment met the acceptance criteria it was tested against.
    """

    start: int
    stop: int
    duration_s: float
    displacement_m: float
    z_range_m: float
    kept: bool = True

    def of(self, demo: Demonstration) -> Demonstration:
        """The segment's samples of ``demo`` as a new Demonstration."""
        return demo.slice(self.start, self.stop)

    @classmethod
    def measure(cls, demo: Demonstration, start: int, stop: int, kept: bool = True) -> Segment:
        """A Segment over ``[start, stop)`` of ``demo`` with its measures computed."""
        pos = demo.position_m[start:stop]
        t = demo.t_s[start:stop]
        return cls(
            start=int(start),
            stop=int(stop),
            duration_s=float(t[-1] - t[0]),
            displacement_m=float(np.linalg.norm(pos[-1] - pos[0])),
            z_range_m=float(np.ptp(pos[:, 2])),
            kept=kept,
        )


@dataclasses.dataclass(frozen=True)
class PauseSegmentation:
    """The result of :func:`segment_at_pauses`.

    Attributes
    ----------
    pauses : list of Pause
        Every pause found, in time order.
    candidates : list of Segment
        Every stretch between consecutive pauses, kept or not (``Segment.kept``).
    """

    pauses: list[Pause]
    candidates: list[Segment]

    @property
    def segments(self) -> list[Segment]:
        """The candidates that met all three criteria."""
        return [c for c in self.candidates if c.kept]


def find_pauses(
    t_s: np.ndarray,
    position_m: np.ndarray,
    *,
    min_gap_s: float = 0.5,
    max_motion_m: float = 0.015,
) -> list[Pause]:
    """Gaps longer than ``min_gap_s`` across which the tool moved less than ``max_motion_m``.

    A pause between samples :math:`k` and :math:`k+1` satisfies
    :math:`t_{k+1} - t_k > \\text{min\\_gap\\_s}` and
    :math:`\\lVert p_{k+1} - p_k \\rVert < \\text{max\\_motion\\_m}` (the report's 0.5 s and
    15 mm).
    """
    t = np.asarray(t_s, dtype=np.float64)
    pos = np.asarray(position_m, dtype=np.float64)
    if t.ndim != 1 or pos.shape != (t.shape[0], 3):
        raise ValueError(
            f"find_pauses: need t_s (N,) and position_m (N, 3), got {t.shape} and {pos.shape}"
        )
    gap = np.diff(t)
    motion = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    index = np.flatnonzero((gap > min_gap_s) & (motion < max_motion_m))
    return [Pause(int(k), float(t[k]), float(gap[k]), float(motion[k])) for k in index]


def segment_at_pauses(
    demo: Demonstration,
    *,
    min_gap_s: float = 0.5,
    max_motion_m: float = 0.015,
    min_displacement_m: float = 0.15,
    min_duration_s: float = 3.0,
    min_z_range_m: float = 0.03,
) -> PauseSegmentation:
    """Split a demonstration at its pauses and keep the report's pick-to-place candidates.

    Parameters
    ----------
    demo : Demonstration
        Needs only ``t_s`` and ``position_m``.
    min_gap_s, max_motion_m : float
        The pause rule, see :func:`find_pauses`.
    min_displacement_m, min_duration_s, min_z_range_m : float
        A candidate is kept when all three of its measures exceed these (strictly, as the
        report's ``>``): 0.15 m, 3 s and 0.03 m by default.

    Returns
    -------
    PauseSegmentation
        The pauses and every candidate; ``.segments`` are the kept ones.
    """
    pauses = find_pauses(demo.t_s, demo.position_m, min_gap_s=min_gap_s, max_motion_m=max_motion_m)
    candidates = []
    for before, after in zip(pauses[:-1], pauses[1:], strict=True):
        start, stop = before.index + 1, after.index + 1
        if stop - start < 2:
            continue  # two gaps back to back: nothing recorded between them
        seg = Segment.measure(demo, start, stop)
        kept = (
            seg.displacement_m > min_displacement_m
            and seg.duration_s > min_duration_s
            and seg.z_range_m > min_z_range_m
        )
        candidates.append(dataclasses.replace(seg, kept=kept))
    return PauseSegmentation(pauses=pauses, candidates=candidates)
