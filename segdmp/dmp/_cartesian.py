"""The Cartesian DMP: position and orientation with one timing (what the robot runs)."""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp import quaternion as quat
from segdmp._units import check_position_metres
from segdmp.dmp import _system
from segdmp.dmp import _validate as check
from segdmp.dmp._base import SegmentedPrimitive, make_settings
from segdmp.dmp._orientation import angular_velocity, chart_exp, chart_log, log_near
from segdmp.dmp._results import PoseTrajectory
from segdmp.dmp._system import SegmentedSystem, Settings

__all__ = ["CartesianDMP"]

_POS = slice(0, 3)
_ROT = slice(3, 6)


def _pose(value, name: str) -> tuple[np.ndarray, np.ndarray]:
    arr = check.vector(value, 7, name)
    q = check.unit_quaternions(arr[3:], f"{name}[3:]")
    return arr[:3], q


@dataclasses.dataclass(frozen=True, eq=False)
class CartesianDMP(SegmentedPrimitive):
    """A 3-D position DMP and an orientation DMP sharing one canonical system and timing.

    The state is six linear coordinates: the position (eqs. 1-3) and the orientation's
    tangent-space coordinates (eqs. 4-5; see :class:`QuaternionDMP`), integrated together, so
    temporal scaling, joining and stepping act on both at once. Poses are 7-vectors
    ``[x, y, z, qw, qx, qy, qz]`` (metres, unit quaternion), as
    :attr:`segdmp.data.Demonstration.pose`.

    Attributes
    ----------
    start_wxyz : (4,) array
        The start orientation (origin of the orientation coordinates).
    """

    start_wxyz: np.ndarray = dataclasses.field(default_factory=lambda: quat.IDENTITY.copy())

    @classmethod
    def fit(
        cls,
        t_s,
        positions_m,
        quaternions_wxyz,
        n_kernels: int | None = 50,
        method: str = "lstsq",
        *,
        settings: Settings | None = None,
        iterations: int = 300,
        learning_rate: float | None = None,
    ) -> CartesianDMP:
        """Learn from one demonstration of TCP poses.

        Parameters
        ----------
        t_s : (N,) array
            Strictly increasing times, s.
        positions_m : (N, 3) array
            Positions, m.
        quaternions_wxyz : (N, 4) array
            Unit quaternions (made sign-continuous here).
        n_kernels, method, settings, iterations, learning_rate
            As :meth:`DMP.fit`; ``n_kernels`` is per dimension.
        """
        t = check.times(t_s, "t_s", demonstration=True)
        p = check.samples(positions_m, t.size, "positions_m", columns=3)
        check_position_metres(p, "positions_m", check.DMPInputError)
        q = check.quaternion_samples(quaternions_wxyz, t.size, "quaternions_wxyz")
        values = np.hstack([p, chart_log(q, q[0])])
        settings = make_settings(settings, n_kernels)
        t_rel = t - t[0]
        system = _system.fit_one_segment(settings, t_rel, values, method, iterations, learning_rate)
        return cls(system, t_rel, values, start_wxyz=q[0].copy())

    # -- coordinates ----------------------------------------------------------------------
    @property
    def start(self) -> np.ndarray:
        """Start pose ``[x, y, z, qw, qx, qy, qz]`` (segment moves applied)."""
        return self._poses_at(np.zeros(1), self.system.start[None, :])[0]

    @property
    def goals(self) -> np.ndarray:
        """Goal pose of every segment, (m, 7) (segment moves applied)."""
        return self._poses_at(self._segment_end_phases(), self.system.goals)

    def _poses_at(self, phase: np.ndarray, values: np.ndarray) -> np.ndarray:
        """Poses (k, 7) of linear coordinates ``values`` (k, 6) at rest at phase times."""
        q = chart_exp(values[:, _ROT], self.start_wxyz)
        y = values.copy()
        zeros = np.zeros_like(values)
        y, _, q, _ = self._moved(phase, np.ones_like(phase), y, zeros, q, zeros[:, :3], _POS)
        return np.hstack([y[:, _POS], q])

    def _end_positions(self) -> np.ndarray:
        return np.vstack([self.start[None, :3], self.goals[:, :3]])

    @property
    def goal(self) -> np.ndarray:
        """Final goal pose (7,)."""
        return self.goals[-1]

    @property
    def position(self):
        """The position part as a :class:`DMP` (same timing; segment moves not included)."""
        from segdmp.dmp._dmp import DMP

        return DMP(self._sub_system(_POS), self.demo_t_s, self._sub_demo(_POS))

    @property
    def orientation(self):
        """The orientation part as a :class:`QuaternionDMP` (same timing; segment moves not
        included)."""
        from segdmp.dmp._quaternion_dmp import QuaternionDMP

        return QuaternionDMP(
            self._sub_system(_ROT),
            self.demo_t_s,
            self._sub_demo(_ROT),
            start_wxyz=self.start_wxyz.copy(),
        )

    def _sub_system(self, dims: slice) -> SegmentedSystem:
        s = self.system
        return s.replace(start=s.start[dims], goals=s.goals[:, dims], weights=s.weights[:, dims])

    def _sub_demo(self, dims: slice):
        return None if self.demo_values is None else self.demo_values[:, dims]

    # -- generalisation -------------------------------------------------------------------
    def _with_orientations(self, start_wxyz: np.ndarray, goals_wxyz: np.ndarray, system=None):
        """Re-express orientation goals in the chart of ``start_wxyz``."""
        system = self.system if system is None else system
        start = system.start.copy()
        goals = system.goals.copy()
        start[_ROT] = 0.0
        for j, g in enumerate(goals_wxyz):
            goals[j, _ROT] = log_near(quat.multiply(g, quat.conjugate(start_wxyz)), goals[j, _ROT])
        return dataclasses.replace(
            self, system=system.replace(start=start, goals=goals), start_wxyz=start_wxyz
        )

    def _generalised(self, start, goal) -> CartesianDMP:
        primitive = self
        if start is not None:
            primitive = primitive.with_start(start)
        if goal is not None:
            primitive = primitive.with_goal(goal)
        return primitive

    def with_start(self, start_pose) -> CartesianDMP:
        """A copy starting at a new pose (7,); the goals stay where they are."""
        p, q = _pose(start_pose, "start")
        goals_q = chart_exp(self.system.goals[:, _ROT], self.start_wxyz)
        start = self.system.start.copy()
        start[_POS] = p
        return self._with_orientations(q, goals_q, self.system.replace(start=start))

    def with_goal(self, goal_pose, segment: int = -1) -> CartesianDMP:
        """A copy with segment ``segment``'s goal pose (7,) moved (Kulvicius generalisation:
        the change spreads along the ramps; on a primitive with segment moves it sets the
        goal under the moves)."""
        j = self._segment(segment)
        p, q = _pose(goal_pose, "goal")
        goals = self.system.goals.copy()
        goals[j, _POS] = p
        goals[j, _ROT] = log_near(quat.multiply(q, quat.conjugate(self.start_wxyz)), goals[j, _ROT])
        return self._with_system(self.system.replace(goals=goals))

    def translated(self, offset_m, segment=None) -> CartesianDMP:
        """Translate the whole primitive, or rigidly one segment (or consecutive segments).

        See :meth:`DMP.translated`: a moved segment's poses move by ``offset_m`` exactly, its
        neighbours blend with minimum jerk (:mod:`segdmp.dmp._moves`).
        """
        offset = check.vector(offset_m, 3, "offset_m")
        if segment is None:
            moves = tuple(mv.translated(offset) for mv in self.moves)
            system = self._translate_linear(offset, _POS)
            return dataclasses.replace(self, system=system, moves=moves)
        return self._with_move(segment, offset, np.zeros(3), np.zeros(3))

    def rotated(self, rotation_wxyz, segment=None, centre_m=None) -> CartesianDMP:
        """Rigidly rotate the whole primitive, or one segment (or consecutive segments).

        Whole primitive (``segment=None``, centre default the origin): positions, goals,
        orientations and the forcing weights all turn, so the rollout of the result is the
        rotated rollout (to round-off).

        Segment ``j``: its poses turn exactly about the point ``centre_m`` (default the
        segment's start position) -- e.g. an insertion following a rotated hole, with
        ``centre_m`` on the hole's axis -- and its neighbours blend in and out with minimum
        jerk: over their whole length they carry the junction's displacement and the
        orientation change, and they turn their path's heading about the junction only in
        the last (first) 0.2 s before (after) it, so a neighbour strays from the original by
        about the junction's displacement, not by the rotation of far-away points
        (:mod:`segdmp.dmp._moves`).
        """
        q_r = check.unit_quaternions(rotation_wxyz, "rotation_wxyz")
        matrix = quat.to_matrix(q_r)
        if segment is not None:
            first, _ = self._block(segment)
            c = (self.goals[first - 1] if first > 0 else self.start)[:3]
            c = c if centre_m is None else check.vector(centre_m, 3, "centre_m")
            return self._with_move(segment, np.zeros(3), quat.log(q_r), c)
        c = np.zeros(3) if centre_m is None else check.vector(centre_m, 3, "centre_m")
        start = self.system.start.copy()
        goals = self.system.goals.copy()
        start[_POS] = c + matrix @ (start[_POS] - c)
        goals[:, _POS] = c + (goals[:, _POS] - c) @ matrix.T
        start[_ROT] = matrix @ start[_ROT]
        goals[:, _ROT] = goals[:, _ROT] @ matrix.T
        weights = self._rotate_weights(matrix, _POS)
        weights[:, _ROT] = weights[:, _ROT] @ matrix.T
        moves = tuple(mv.rotated(matrix, c) for mv in self.moves)
        system = self.system.replace(start=start, goals=goals, weights=weights)
        return dataclasses.replace(
            self, system=system, start_wxyz=quat.multiply(q_r, self.start_wxyz), moves=moves
        )

    # -- rollout --------------------------------------------------------------------------
    def rollout(self, t_s=None, start=None, goal=None, tau=1.0, start_velocity=None):
        """Integrate; see :meth:`DMP.rollout`. ``start``/``goal`` are poses (7,).

        ``start_velocity`` is a 6-vector: linear (m/s), then the rate of the orientation
        coordinates (rad/s; equal to the angular velocity at the start orientation).

        Returns
        -------
        PoseTrajectory
            ``.t``, ``.positions``, ``.quaternions``, ``.velocities``, ``.angular_velocities``.
        """
        primitive = self._generalised(start, goal)
        t, y, v, phase, rate = primitive._simulate(t_s, tau, start_velocity)
        return primitive._to_poses(t, y, v, phase, rate)

    def _to_poses(self, t, y, v, phase, rate) -> PoseTrajectory:
        q = chart_exp(y[:, _ROT], self.start_wxyz)
        w = angular_velocity(y[:, _ROT], v[:, _ROT])
        y, v, q, w = self._moved(phase, rate, y, v, q, w, _POS)
        return PoseTrajectory(
            t=t, positions=y[:, _POS], quaternions=q, velocities=v[:, _POS], angular_velocities=w
        )

    def runner(self, start=None, goal=None, tau=1.0, couplings=(), force_coupling=None):
        """A :class:`~segdmp.dmp.Runner` stepping this primitive, with optional couplings."""
        from segdmp.dmp._runner import Runner

        return Runner(self._generalised(start, goal), tau, couplings, None, force_coupling)
