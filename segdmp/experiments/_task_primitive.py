"""A whole task as DMPs: the paper's segmented primitive and its "regular" counterpart.

The segmented primitive (paper Sec. IV-B.3) is one :class:`~segdmp.dmp.CartesianDMP` per phase
(initial approach, pickup, insertion approach, insertion, retraction), joined into one
full-task primitive (eqs. 10-12). The regular primitive is the paper's baseline of Experiment 2
(Sec. V-C.2): one CartesianDMP from the start of the demonstration to the end of the insertion
(where the part is released), its goal the demonstrated pose at the insertion end, followed by
the retraction as a second primitive, the two joined (eqs. 10-12) as the paper executes them.
Both have the same total number of kernels (default 5 x 50 = 125 + 125). Both carry the
demonstration's gripper button presses, mapped onto the clock of whatever temporal scaling
the rollout uses.

Generalization to a new insertion pose (paper Sec. V-C.2, Experiment 2):

- **segmented**: the insertion phase moves rigidly (translated by the offset, and rotated about
  the hole's vertical axis when the goal turns); its start is the insertion approach's goal, so
  the insertion approach is retargeted to the new approach point; the retraction starts from the
  moved insertion end and keeps its own goal; the initial approach and the pickup are unchanged.
- **regular**: the first primitive's goal moves to the new insertion end (the demonstrated
  insertion end plus the offset, its orientation turned by the yaw); the DMP's dynamics spread
  the change over the whole approach and insertion (Kulvicius' ramped goal, eq. 12), so the
  insertion is only as straight as the ramp makes it -- the paper's point that a regular DMP
  generalizes "only in the last stages, close to the insertion". The retraction starts from the
  moved insertion end and keeps its own goal, as in the segmented primitive.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from segdmp import quaternion as quat
from segdmp.data import Demonstration
from segdmp.dmp import CartesianDMP, PoseTrajectory, join
from segdmp.segment import (
    PHASE_NAMES,
    GripperEvent,
    TaskSegmentation,
    gripper_events,
    segment_task,
)

__all__ = [
    "TaskPrimitive",
    "learn_segmented",
    "learn_segmented_height",
    "learn_regular",
    "DEFAULT_SPEED_FACTORS",
    "insertion_path_error_m",
]

DEFAULT_SPEED_FACTORS: Mapping[str, float] = {
    "initial_approach": 1.5,
    "pickup": 1.0,
    "insertion_approach": 1.5,
    "insertion": 0.75,
    "retraction": 1.5,
}
"""Per-phase speed factors of the paper's Sec. IV-B.3 (faster approach and retraction, slower
insertion); 1.5 means 1.5 times as fast as demonstrated."""

_INSERTION = PHASE_NAMES.index("insertion")
_RETRACTION = PHASE_NAMES.index("retraction")


@dataclasses.dataclass(frozen=True)
class TaskPrimitive:
    """A task primitive with its phase timing and gripper events.

    Attributes
    ----------
    dmp : CartesianDMP
        Five joined segments (segmented), or two (regular: start to insertion end, then the
        retraction).
    method : {"segmented", "regular"}
    phase_names : tuple of str
        The paper's five phases, in order (both methods keep them for timing and metrics).
    phase_durations_s : (5,) array
        Demonstrated duration of each phase.
    gripper_events : tuple of GripperEvent
        Button presses on the demonstration's clock (from 0).
    demonstration_insertion_m : (M, 3) array
        The demonstrated TCP path of the insertion phase (for the path-error metric).
    """

    dmp: CartesianDMP
    method: str
    phase_names: tuple[str, ...]
    phase_durations_s: np.ndarray
    gripper_events: tuple[GripperEvent, ...]
    demonstration_insertion_m: np.ndarray

    def taus(self, speed_factors: Mapping[str, float] | None = None) -> np.ndarray:
        """Per-phase temporal scaling tau_j = 1 / speed_j (all ones without factors)."""
        speed = dict.fromkeys(self.phase_names, 1.0)
        if speed_factors:
            unknown = set(speed_factors) - set(self.phase_names)
            if unknown:
                raise ValueError(f"speed_factors: unknown phases {sorted(unknown)}")
            for name, value in speed_factors.items():
                if not np.isfinite(value) or value <= 0:
                    raise ValueError(f"speed_factors[{name!r}]: must be > 0, got {value}")
                speed[name] = float(value)
        return 1.0 / np.array([speed[name] for name in self.phase_names])

    def phase_windows_s(self, speed_factors=None) -> dict[str, tuple[float, float]]:
        """Start and end time of each phase on the execution clock."""
        scaled = self.phase_durations_s * self.taus(speed_factors)
        edges = np.concatenate([[0.0], np.cumsum(scaled)])
        return {
            name: (float(edges[j]), float(edges[j + 1])) for j, name in enumerate(self.phase_names)
        }

    def event_times(self, speed_factors=None) -> list[GripperEvent]:
        """The gripper events mapped onto the execution clock of the scaled phases.

        An event at demonstration time ``t`` in phase ``j`` (starting at ``S_j``) happens at
        ``sum_{k<j} tau_k T_k + tau_j (t - S_j)``.
        """
        taus = self.taus(speed_factors)
        starts = np.concatenate([[0.0], np.cumsum(self.phase_durations_s)])
        scaled_starts = np.concatenate([[0.0], np.cumsum(self.phase_durations_s * taus)])
        mapped = []
        for time_s, kind in self.gripper_events:
            j = int(np.clip(np.searchsorted(starts, time_s, side="right") - 1, 0, len(taus) - 1))
            mapped_s = float(scaled_starts[j] + taus[j] * (time_s - starts[j]))
            mapped.append(GripperEvent(mapped_s, kind))
        return mapped

    def segment_taus(self, speed_factors=None) -> np.ndarray:
        """The tau of each of the DMP's segments (one per phase, or the regular primitive's two).

        A regular primitive's first segment spans the first four phases, so they must share one
        speed; the retraction keeps its own.
        """
        taus = self.taus(speed_factors)
        if self.method == "segmented":
            return taus
        if not np.allclose(taus[:_RETRACTION], taus[0]):
            raise ValueError(
                "a regular primitive has one timing up to the insertion end: give one speed "
                f"for {list(self.phase_names[:_RETRACTION])}"
            )
        return np.array([taus[0], taus[_RETRACTION]])

    def rollout(self, speed_factors=None) -> PoseTrajectory:
        """Integrate at 125 Hz, each segment at its own tau (:meth:`segment_taus`)."""
        taus = self.taus(speed_factors)
        tau = self.segment_taus(speed_factors)
        duration = float(np.sum(self.phase_durations_s * taus))
        t = np.arange(int(np.floor(duration * 125.0 + 1e-9)) + 1) / 125.0
        return self.dmp.rollout(t_s=t, tau=tau)

    def generalized(self, offset_m, yaw_rad: float = 0.0) -> TaskPrimitive:
        """The primitive for an insertion target moved by ``offset_m`` and turned by ``yaw_rad``.

        See the module docstring for what moves. The rotation is about the vertical through the
        demonstrated insertion end, shifted by the offset: the TCP there, which a part held off
        centre puts up to about a millimetre from the hole axis (the part is then misplaced by
        ``2 d sin(|yaw| / 2)`` for a distance ``d``).
        """
        offset = np.asarray(offset_m, dtype=float).reshape(3)
        turn = quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), float(yaw_rad))
        if self.method == "segmented":
            dmp = self.dmp.translated(offset, segment=_INSERTION)
            if yaw_rad:
                centre = self.dmp.goals[_INSERTION, :3] + offset
                dmp = dmp.rotated(turn, segment=_INSERTION, centre_m=centre)
        else:
            # The first segment's goal is the insertion end; moving it also moves where the
            # retraction starts (its ramp runs from that goal to its own, eq. 12).
            goal = self.dmp.goals[0].copy()
            goal[:3] = goal[:3] + offset
            goal[3:] = quat.multiply(turn, goal[3:])
            dmp = self.dmp.with_goal(goal, segment=0)
        return dataclasses.replace(self, dmp=dmp)


def _pieces_fit(pieces: Mapping[str, Demonstration], n_kernels: int) -> list[CartesianDMP]:
    primitives = []
    for name in PHASE_NAMES:
        piece = pieces[name]
        primitives.append(
            CartesianDMP.fit(
                piece.t_s - piece.t_s[0], piece.position_m, piece.quaternion_wxyz, n_kernels
            )
        )
    return primitives


def _common(demo: Demonstration, segmentation: TaskSegmentation):
    t0 = demo.t_s[0]
    bounds = [segmentation.phases[name] for name in PHASE_NAMES]
    edges = [demo.t_s[start] for start, _ in bounds] + [demo.t_s[-1]]
    durations = np.diff(np.asarray(edges, dtype=float))
    events = tuple(GripperEvent(float(e.t_s - t0), e.kind) for e in gripper_events(demo))
    start, stop = segmentation.phases["insertion"]
    path = np.array(demo.position_m[start : stop + 1])
    return durations, events, path


def learn_segmented(
    demo: Demonstration, segmentation: TaskSegmentation, n_kernels: int = 50
) -> TaskPrimitive:
    """One CartesianDMP per phase (``n_kernels`` each), joined into the full-task primitive."""
    pieces = segmentation.split(demo)
    joined = join(_pieces_fit(pieces, n_kernels))
    durations, events, path = _common(demo, segmentation)
    return TaskPrimitive(joined, "segmented", PHASE_NAMES, durations, events, path)


def learn_segmented_height(
    demo: Demonstration, segmentation: TaskSegmentation, n_kernels: int = 50
) -> TaskPrimitive:
    """:func:`learn_segmented` with the approach point 50 mm *above* the insertion end.

    The paper's alternative ("retreat a set distance vertically", Sec. IV-B.2;
    ``segment_task(approach_rule="height")``), on the insertion that ``segmentation`` found.
    Where the demonstrator bounced or wiggled on the seat, the paper's 50 mm of path end a few
    millimetres above the bottom, and the descent, the alignment above the hole and the turn of
    a rotated goal fall into the insertion approach, which only blends into the moved insertion;
    measured from the height, they are in the insertion and move with it rigidly.
    """
    start, end = segmentation.insertion_interval
    by_height = segment_task(
        demo,
        detector=lambda _: np.array([[start, end]]),
        approach_rule="height",
    )
    return learn_segmented(demo, by_height, n_kernels)


def learn_regular(
    demo: Demonstration, segmentation: TaskSegmentation, n_kernels: int = 50
) -> TaskPrimitive:
    """The paper's regular DMP: one CartesianDMP up to the insertion end, then the retraction.

    The first primitive is fitted on the demonstration from its start to the end of the
    insertion phase (where the part is released), so its goal is the demonstrated pose at the
    insertion end; the retraction is a second primitive; the two are joined (eqs. 10-12,
    refitted as :func:`segdmp.dmp.join` does). A joined primitive has one kernel count per
    segment (eqs. 10-11), so the segmented primitive's total of ``5 * n_kernels`` is shared
    equally, ``5 * n_kernels // 2`` each (125 + 125 by default): the comparison is about
    segmentation, not capacity. ``segmentation`` supplies the insertion end and the phase
    timing used for event mapping and metrics.
    """
    _, end = segmentation.phases["insertion"]
    pieces = (demo.slice(0, end + 1), segmentation.split(demo)["retraction"])
    per_segment = max(2, 5 * int(n_kernels) // 2)
    fitted = [
        CartesianDMP.fit(
            piece.t_s - piece.t_s[0], piece.position_m, piece.quaternion_wxyz, per_segment
        )
        for piece in pieces
    ]
    durations, events, path = _common(demo, segmentation)
    return TaskPrimitive(join(fitted), "regular", PHASE_NAMES, durations, events, path)


def insertion_path_error_m(
    executed_m: np.ndarray, demonstrated_m: np.ndarray, offset_m, yaw_rad: float = 0.0
) -> float:
    """Largest distance from the executed insertion path to the demonstrated one, moved.

    The demonstrated path is translated by ``offset_m`` (and turned by ``yaw_rad`` about the
    vertical through its last point); the error is the one-sided Hausdorff distance
    ``max_i min_j d(e_i, segment_j)`` from each executed point to the demonstrated polyline,
    over the executed points that lie alongside it. Points beyond either end of the polyline
    (the executed phase window starting or ending a tick before or after the demonstrated
    one, at up to 70 mm/s) are left out: they measure where the windows were cut, not how far
    the path strays. When every point lies beyond an end, all are used.
    """
    executed = np.asarray(executed_m, dtype=float).reshape(-1, 3)
    demo_path = np.asarray(demonstrated_m, dtype=float).reshape(-1, 3)
    if len(executed) == 0 or len(demo_path) < 2:
        raise ValueError("insertion_path_error_m: needs executed points and a demonstrated path")
    centre = demo_path[-1]
    rotation = quat.to_matrix(quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), float(yaw_rad)))
    moved = centre + (demo_path - centre) @ rotation.T + np.asarray(offset_m, dtype=float)
    a, b = moved[:-1], moved[1:]
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-30)
    # Closest point on every segment for every executed point: (E, S) parameters.
    raw = np.einsum("eij,ij->ei", executed[:, None, :] - a[None], ab) / length2
    u = np.clip(raw, 0.0, 1.0)
    closest = a[None] + u[..., None] * ab[None]
    distances = np.linalg.norm(executed[:, None, :] - closest, axis=2)
    nearest = distances.argmin(axis=1)
    distance = distances[np.arange(len(executed)), nearest]
    rows = np.arange(len(executed))
    beyond = ((nearest == 0) & (raw[rows, 0] < 0.0)) | (
        (nearest == len(ab) - 1) & (raw[rows, len(ab) - 1] > 1.0)
    )
    alongside = distance[~beyond]
    return float(alongside.max() if alongside.size else distance.max())
