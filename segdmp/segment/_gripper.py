"""Gripper-event segmentation: split where the gripper command changes.

When a demonstration records its gripper button (``Demonstration.gripper_command``, as the
simulated cell does; the report's pose logs had none), the grasp and release moments are known
exactly and no heuristic is needed: every change of the command starts a new segment.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.data import Demonstration, DemonstrationError
from segdmp.segment._pauses import Segment

__all__ = ["GripperEvent", "gripper_events", "segment_at_gripper_events"]


@dataclasses.dataclass(frozen=True)
class GripperEvent:
    """The command changed at sample ``index`` (the first sample with the new command).

    Attributes
    ----------
    index : int
    t_s : float
    command : int
        The new command: 1 close (grasp), 0 open (release).
    """

    index: int
    t_s: float
    command: int

    @property
    def kind(self) -> str:
        """``"grasp"`` or ``"release"``."""
        return "grasp" if self.command == 1 else "release"


def gripper_events(demo: Demonstration) -> list[GripperEvent]:
    """Every change of ``gripper_command``, in time order."""
    if demo.gripper_command is None:
        raise DemonstrationError(
            f"{demo.source}: no gripper_command channel; use segment_at_pauses or "
            "points_of_interest for logs without one"
        )
    cmd = demo.gripper_command
    index = np.flatnonzero(cmd[1:] != cmd[:-1]) + 1
    return [GripperEvent(int(k), float(demo.t_s[k]), int(cmd[k])) for k in index]


def segment_at_gripper_events(demo: Demonstration) -> list[Segment]:
    """Segments between consecutive gripper events (and from the start / to the end).

    With events at samples :math:`e_1 < \\dots < e_K` the segments are
    :math:`[0, e_1), [e_1, e_2), \\dots, [e_K, N)`; a segment of fewer than 2 samples is merged
    into the next one. Every segment is ``kept``; there are no acceptance criteria.
    """
    bounds = [0] + [e.index for e in gripper_events(demo)] + [demo.n_samples]
    segments = []
    start = 0
    for stop in bounds[1:]:
        if stop - start >= 2:
            segments.append(Segment.measure(demo, start, stop))
            start = stop
    if start < demo.n_samples and segments:
        # A one-sample tail joins the last segment.
        last = segments.pop()
        segments.append(Segment.measure(demo, last.start, demo.n_samples))
    return segments
