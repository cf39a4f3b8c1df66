"""The position DMP (paper eqs. 1-3, 6-9), for any number of dimensions."""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp import quaternion as quat
from segdmp.dmp import _system
from segdmp.dmp import _validate as check
from segdmp.dmp._base import SegmentedPrimitive, make_settings
from segdmp.dmp._results import Trajectory
from segdmp.dmp._system import Settings

__all__ = ["DMP"]


@dataclasses.dataclass(frozen=True, eq=False)
class DMP(SegmentedPrimitive):
    """Kulvicius-style movement primitive of a D-dimensional position (paper Sec. III-A).

    Transformation system (eqs. 1-2) with spring ``K`` and damping ``D``, temporal scaling
    ``tau``::

        tau z' = K (r - y) - D z + f(v),      tau y' = z,

    where the reference ``r`` ramps linearly from the start ``s`` to the goal ``g`` over the
    duration ``T`` and is then held (eq. 3: ``r`` grows by ``Delta t / T (g - s)`` per step of
    ``Delta t`` until ``t = T``), ``v`` is the sigmoidal canonical system (eq. 6) and ``f`` the
    normalised sum of Gaussian kernels in normalised time ``t / T`` (eqs. 7-8). The forcing term
    is *not* scaled by ``g - s``: a new goal bends the path through the ramp, never through a
    division by ``g - s`` (which is zero when start and goal heights are equal).

    Defaults (all in :class:`Settings`): ``K = 400 /s^2``, ``D = 2 sqrt(K) = 40 /s`` (critically
    damped), ``alpha_v = 20 /s``, ``t_delay = 0.3 s``, 50 kernels per segment and dimension with
    centres at ``(i - 1) / (n - 1)`` (both ends included) and standard deviation ``0.7 / (n -
    1)`` in normalised time. Integration is exact for a piecewise-linear input (see
    :mod:`segdmp.dmp._transformation`).

    A ``DMP`` is immutable; :meth:`fit` builds one, :meth:`with_goal`, :meth:`translated` and
    :meth:`rotated` return new ones, :func:`segdmp.dmp.join` joins several. Two kinds of
    generalisation: a new start or goal (``rollout(start=, goal=)``, :meth:`with_goal`) adapts
    through the ramped reference, the Kulvicius way; a rigid move of a segment of a joined
    primitive (:meth:`translated` / :meth:`rotated` with ``segment=``) keeps that segment's
    samples exactly and blends its neighbours (:mod:`segdmp.dmp._moves`).
    """

    @classmethod
    def fit(
        cls,
        t_s,
        y,
        n_kernels: int | None = 50,
        method: str = "lstsq",
        *,
        settings: Settings | None = None,
        iterations: int = 300,
        learning_rate: float | None = None,
    ) -> DMP:
        """Learn a primitive from one demonstration.

        Parameters
        ----------
        t_s : (N,) array
            Strictly increasing sample times, s (need not start at 0; the duration is
            ``t_s[-1] - t_s[0]``).
        y : (N, D) or (N,) array
            Demonstrated positions. The start is ``y[0]``, the goal ``y[-1]``.
        n_kernels : int or None
            Kernels per dimension (``None``: the one in ``settings``).
        method : {"lstsq", "delta"}
            Ridge least squares on the reproduction, or the paper's delta rule (eq. 9) with
            ``iterations`` (L) and ``learning_rate`` (mu, default ``K``). On the benchmark
            trajectory both reproduce it to < 0.1 mm RMSE (the tests check that they agree to
            0.25 mm).
        settings : Settings, optional
            Spring-damper, canonical system, kernel width, integration step.
        """
        t = check.times(t_s, "t_s", demonstration=True)
        values = check.samples(y, t.size, "y")
        settings = make_settings(settings, n_kernels)
        t_rel = t - t[0]
        system = _system.fit_one_segment(settings, t_rel, values, method, iterations, learning_rate)
        return cls(system, t_rel, values)

    # -- coordinates ----------------------------------------------------------------------
    @property
    def n_dims(self) -> int:
        """Number of dimensions D."""
        return self.system.n_dims

    @property
    def start(self) -> np.ndarray:
        """Start position ``s`` (D,) (moved if a segment move includes the first segment)."""
        start = self.system.start[None, :].copy()
        if self.moves:
            start, _, _, _ = self._moved(np.zeros(1), np.ones(1), start, np.zeros_like(start))
        return start[0]

    @property
    def goal(self) -> np.ndarray:
        """Final goal ``g`` (D,) (the last segment's goal, moves applied)."""
        return self.goals[-1]

    @property
    def goals(self) -> np.ndarray:
        """Goal of every segment, (m, D), with the segment moves applied."""
        goals = self.system.goals.copy()
        if self.moves:
            phase = self._segment_end_phases()
            goals, _, _, _ = self._moved(phase, np.ones_like(phase), goals, np.zeros_like(goals))
        return goals

    def _end_positions(self) -> np.ndarray:
        return np.vstack([self.start, self.goals])

    # -- rollout --------------------------------------------------------------------------
    def rollout(self, t_s=None, start=None, goal=None, tau=1.0, start_velocity=None):
        """Integrate the primitive.

        Parameters
        ----------
        t_s : (N,) array, optional
            Times to sample at; the system starts at ``t_s[0]``. Default: the demonstration's
            sample spacing over the (scaled) duration ``sum tau_j T_j``.
        start, goal : (D,) array, optional
            A new start and/or final goal ("regular" DMP generalisation). Intermediate goals of
            a joined primitive stay where they are; use :meth:`with_goal` to move them.
        tau : float or sequence of float
            Temporal scaling, one for all or one per segment (> 1 slower, < 1 faster).
        start_velocity : (D,) array, optional
            Initial velocity (default at rest).

        Returns
        -------
        Trajectory
            ``.t``, ``.y``, ``.velocities``.
        """
        primitive = self._generalised(start, goal)
        t, y, v, phase, rate = primitive._simulate(t_s, tau, start_velocity)
        y, v, _, _ = primitive._moved(phase, rate, y, v)
        return Trajectory(t=t, y=y, velocities=v)

    def _generalised(self, start, goal) -> DMP:
        system = self.system
        if start is not None:
            system = system.replace(start=check.vector(start, self.n_dims, "start"))
        if goal is not None:
            goals = system.goals.copy()
            goals[-1] = check.vector(goal, self.n_dims, "goal")
            system = system.replace(goals=goals)
        return self._with_system(system)

    def runner(self, start=None, goal=None, tau=1.0, couplings=(), start_velocity=None):
        """A :class:`~segdmp.dmp.Runner` that advances this primitive with ``step(dt)``."""
        from segdmp.dmp._runner import Runner

        return Runner(self._generalised(start, goal), tau, couplings, start_velocity)

    # -- generalisation -------------------------------------------------------------------
    def with_goal(self, goal, segment: int = -1) -> DMP:
        """A copy with segment ``segment``'s goal moved (the next segment then starts there).

        This is the Kulvicius generalisation: the change spreads along the ramps of the segment
        and the next one. (On a primitive with segment moves it sets the goal under the moves.)
        """
        j = self._segment(segment)
        goals = self.system.goals.copy()
        goals[j] = check.vector(goal, self.n_dims, "goal")
        return self._with_system(self.system.replace(goals=goals))

    def with_start(self, start) -> DMP:
        """A copy with a new start."""
        return self._generalised(start, None)

    def translated(self, offset, segment=None) -> DMP:
        """Rigidly translate the whole primitive, or one segment (or consecutive segments).

        Whole primitive: start and goals move, so the rollout moves by ``offset`` exactly.
        Segment ``j`` (or a list of consecutive indices): its samples move by ``offset``
        exactly; the segment before carries the rollout there and the one after carries it back,
        with minimum-jerk blending (see :mod:`segdmp.dmp._moves`); the rest is untouched.
        """
        offset = check.vector(offset, self.n_dims, "offset")
        if segment is None:
            moves = tuple(mv.translated(offset) for mv in self.moves)
            return dataclasses.replace(
                self._with_system(self._translate_linear(offset, slice(None))), moves=moves
            )
        return self._with_move(segment, offset, np.zeros(3), np.zeros(self.n_dims))

    def rotated(self, rotation_wxyz, segment=None, centre=None) -> DMP:
        """Rigidly rotate a 3-D primitive (or one or more consecutive segments) about ``centre``.

        Whole primitive (``centre`` default the origin): the start, goals and the forcing
        weights (vectors in the same frame) are rotated, so the rollout of the rotated
        primitive is the rotated rollout. Segment ``j``: its samples are rotated exactly about
        ``centre`` (default the segment's start), its neighbours blend, as :meth:`translated`
        (turning their heading about the junction only near it; see :mod:`segdmp.dmp._moves`).
        """
        if self.n_dims != 3:
            raise ValueError(f"rotated: needs a 3-D primitive, this one has {self.n_dims} dims")
        q = check.unit_quaternions(rotation_wxyz, "rotation_wxyz")
        matrix = quat.to_matrix(q)
        if segment is not None:
            first, _ = self._block(segment)
            c = self.goals[first - 1] if first > 0 else self.start
            c = c if centre is None else check.vector(centre, 3, "centre")
            return self._with_move(segment, np.zeros(3), quat.log(q), c)
        c = np.zeros(3) if centre is None else check.vector(centre, 3, "centre")
        start = c + matrix @ (self.system.start - c)
        goals = c + (self.system.goals - c) @ matrix.T
        weights = self._rotate_weights(matrix, slice(None))
        moves = tuple(mv.rotated(matrix, c) for mv in self.moves)
        system = self.system.replace(start=start, goals=goals, weights=weights)
        return dataclasses.replace(self._with_system(system), moves=moves)
