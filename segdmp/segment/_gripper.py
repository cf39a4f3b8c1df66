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

__all__ = ["GRIPPER_ACTIONS", "GripperEvent", "gripper_events", "segment_at_gripper_events"]


GRIPPER_ACTIONS = ("close", "open")


@dataclasses.dataclass(frozen=True)
class GripperEvent:
    """A press of the gripper button: the one representation of gripper events in the kit.

    Recordings (:func:`gripper_events`), task primitives, :func:`segdmp.sim.execute` and
    :func:`segdmp.sim.replay` all use it. It unpacks as the pair ``t_s, kind``, the form
    ``execute`` also accepts.

    Attributes
    ----------
    t_s : float
        When, s (on the recording's or the trajectory's clock).
    kind : {"close", "open"}
        The button pressed.
    index : int or None
        For an event found in a recording, the first sample with the new command.
    """

    t_s: float
    kind: str
    index: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in GRIPPER_ACTIONS:
            raise ValueError(f"gripper event action must be 'close' or 'open', got {self.kind!r}")
        if isinstance(self.t_s, bool) or not np.isfinite(self.t_s):
            raise ValueError(f"gripper event time {self.t_s!r} is not finite")

    @property
    def closes(self) -> bool:
        """True for a close, False for an open."""
        return self.kind == "close"

    def __iter__(self):
        return iter((self.t_s, self.kind))

    @classmethod
    def of(cls, item) -> GripperEvent:
        """An event from a GripperEvent or a ``(t_s, "close" | "open")`` pair."""
        if isinstance(item, cls):
            return item
        try:
            t_s, kind = item
        except (TypeError, ValueError) as err:
            raise ValueError(f"gripper event {item!r} must be (time_s, 'close'|'open')") from err
        try:
            t_s = float(t_s)
        except (TypeError, ValueError) as err:
            raise ValueError(f"gripper event time {t_s!r} is not a number") from err
        return cls(t_s, kind)


def gripper_events(demo: Demonstration) -> list[GripperEvent]:
    """Every change of ``gripper_command``, in time order (with its sample ``index``)."""
    if demo.gripper_command is None:
        raise DemonstrationError(
            f"{demo.source}: no gripper_command channel; use segment_at_pauses or "
            "points_of_interest for logs without one"
        )
    cmd = demo.gripper_command
    index = np.flatnonzero(cmd[1:] != cmd[:-1]) + 1
    return [GripperEvent(float(demo.t_s[k]), "close" if cmd[k] else "open", int(k)) for k in index]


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
