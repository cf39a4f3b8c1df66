"""Monitors of an episode: the ground truth no controller sees.

:class:`OutcomeMonitor` keeps the books an outcome is judged from: the peak contact force
between part and fixture, the part's path in the fixture frame from the entrance on, whether the
robot itself touched the fixture or bench (a collision), and, when asked, the cell's protective
stop. :class:`GroundTruthLabels` labels every sample with its task phase and finds the
insertion: from the first part-fixture contact in the insertion approach to the release, or to
the moment the part came to rest on its seat.
"""

from __future__ import annotations

import numpy as np

from segdmp.data import Phase
from segdmp.sim._cell import Cell
from segdmp.sim._episode import Command, Observation
from segdmp.sim._outcome import PART_FORCE_LIMIT_N, ROBOT_CONTACT_LIMIT_N, SEAT_TOLERANCE_M

__all__ = ["OutcomeMonitor", "GroundTruthLabels"]

_ENTRANCE_XY_M = 0.01
_ENTRANCE_ABOVE_M = 0.005


class OutcomeMonitor:
    """Contact, peak force, insertion path and collisions; optionally a protective stop.

    Parameters
    ----------
    protective_stop : bool
        Stop the episode after a tick with a collision or a part contact force above
        :data:`segdmp.sim.PART_FORCE_LIMIT_N` (60 N), as a real cell would; the outcome is then
        ``collision`` or ``force_limit``. A teaching human is never stopped (and its runs are
        never judged by the limit).

    Attributes
    ----------
    peak_force_N : float
        Largest total normal force between the part and the fixture so far.
    path_m : list of (3,) arrays
        The part frame in the fixture frame, every tick from the first part-fixture contact
        (or, for an insertion, the part within 10 mm of the axis and 5 mm above the entrance).
    collided : bool
        The robot (not the part) has touched the fixture, holder or bench with more than
        :data:`segdmp.sim._outcome.ROBOT_CONTACT_LIMIT_N`.
    force_limit : (time_s, force_N) or None
        The first tick whose part contact force exceeded the limit (only with
        ``protective_stop``).
    """

    def __init__(self, protective_stop: bool = True) -> None:
        self.protective_stop = bool(protective_stop)
        self.reset(None)

    def reset(self, cell: Cell | None) -> None:
        self.peak_force_N = 0.0
        self.path_m: list[np.ndarray] = []
        self.collided = False
        self.force_limit: tuple[float, float] | None = None
        self._entrance_seen = False
        self._stop = False

    def observe(self, cell: Cell, observation: Observation, command: Command, index: int) -> None:
        contact = cell.contact_force_N(cell.part, cell.fixture)
        self.peak_force_N = max(self.peak_force_N, contact)
        rel, _ = cell.part_in_fixture()
        if contact > 0 or (
            cell.piece.insertion
            and abs(rel[0]) < _ENTRANCE_XY_M
            and abs(rel[1]) < _ENTRANCE_XY_M
            and rel[2] < _ENTRANCE_ABOVE_M
        ):
            self._entrance_seen = True
        if self._entrance_seen:
            self.path_m.append(rel)
        self.collided = self.collided or cell.robot_contact_force_N() > ROBOT_CONTACT_LIMIT_N
        if self.protective_stop and self.force_limit is None and contact > PART_FORCE_LIMIT_N:
            self.force_limit = (float(observation.t_s), float(contact))
        self._stop = self.protective_stop and (self.collided or self.force_limit is not None)

    @property
    def stop_requested(self) -> bool:
        return self._stop


INSERTION_ENDS = ("release", "seated")
"""Where :class:`GroundTruthLabels` ends an insertion."""


class GroundTruthLabels:
    """The task phase of every sample and the insertion interval.

    The phase is the one the controller reports (:attr:`Command.phase`), except from the first
    contact between part and fixture while the controller is in the insertion approach up to
    the insertion's end: that is the insertion, ``[start, end)`` in sample indices.

    Parameters
    ----------
    insertion_end : {"release", "seated"}
        ``"release"`` (default, the rule of the course report and of ``insertion-v1``): the
        insertion ends at the release of the gripper. ``"seated"``: it ends where the part came
        to rest on its seat for good, the first sample of the last run of seated samples (part
        depth within 0.5 mm of the seat, :data:`segdmp.sim._outcome.SEAT_TOLERANCE_M`) that
        lasts up to the release; a part not seated at the release ends there as with
        ``"release"``. The two agree up to the human's last moments in the hole; they differ
        by the pause of a human who holds the seated part before letting go
        (:attr:`DemonstratorStyle.hold_in_hole_s`).
    """

    def __init__(self, insertion_end: str = "release") -> None:
        if insertion_end not in INSERTION_ENDS:
            raise ValueError(
                f"insertion_end must be one of {', '.join(INSERTION_ENDS)}, got {insertion_end!r}"
            )
        self.insertion_end = insertion_end
        self.reset(None)

    def reset(self, cell: Cell | None) -> None:
        self._phases: list[int] = []
        self._seated: list[bool] = []
        self._start: int | None = None
        self._release: int | None = None

    def observe(self, cell: Cell, observation: Observation, command: Command, index: int) -> None:
        phase = Phase.OTHER if command.phase is None else command.phase
        if (
            cell.piece.insertion
            and self._start is None
            and phase == Phase.INSERTION_APPROACH
            and cell.contact_force_N(cell.part, cell.fixture) > 0
        ):
            self._start = index
        if self._start is not None and self._release is None and not cell.gripper_closed:
            self._release = index
        self._phases.append(int(phase))
        if self.insertion_end == "seated":
            rel, _ = cell.part_in_fixture()
            seat_m = cell.piece.seat_depth_m
            self._seated.append(bool(cell.piece.insertion and -rel[2] >= seat_m - SEAT_TOLERANCE_M))

    @property
    def stop_requested(self) -> bool:
        return False

    def labels(self, n_samples: int) -> tuple[np.ndarray, list[list[int]]]:
        """``(phase per sample, insertion intervals)``; an insertion still under way at the end
        ends with the recording."""
        if len(self._phases) != n_samples:
            raise RuntimeError(f"labelled {len(self._phases)} ticks of {n_samples} samples")
        phases = np.asarray(self._phases)
        if self._start is None:
            return phases, []
        end = n_samples if self._release is None else self._release
        if self.insertion_end == "seated" and end > self._start and self._seated[end - 1]:
            while end - 1 > self._start and self._seated[end - 2]:
                end -= 1
        phases[self._start : end] = int(Phase.INSERTION)
        return phases, [[self._start, end]]
