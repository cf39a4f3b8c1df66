"""The orientation DMP (paper eqs. 4-5) on unit quaternions ``[w, x, y, z]``."""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp import quaternion as quat
from segdmp.dmp import _system
from segdmp.dmp import _validate as check
from segdmp.dmp._base import SegmentedPrimitive, make_settings
from segdmp.dmp._orientation import angular_velocity, chart_exp, chart_log, log_near
from segdmp.dmp._results import PoseTrajectory
from segdmp.dmp._system import Settings

__all__ = ["QuaternionDMP"]


@dataclasses.dataclass(frozen=True, eq=False)
class QuaternionDMP(SegmentedPrimitive):
    """Kulvicius-style orientation primitive (paper eqs. 4-5, Sec. III-A.2).

    ``tau omega' = K e - D omega + f``, ``q' = 1/2 omega q``, with the orientation error
    ``e = log(r q^-1)`` (:func:`~segdmp.dmp.orientation_error`) and the reference ``r`` slerped
    from the start orientation ``s`` to the goal ``g`` over ``T``. It is integrated in the
    tangent space at ``s`` (see :mod:`segdmp.dmp._orientation` for the coordinates and what is
    exact), with the same spring, damping, canonical system and kernels as :class:`DMP`.
    Input quaternions are made sign-continuous (:func:`segdmp.quaternion.make_continuous`)
    before learning; non-unit input is refused.

    Attributes
    ----------
    start_wxyz : (4,) array
        The start orientation, origin of the tangent-space coordinates.
    """

    start_wxyz: np.ndarray = dataclasses.field(default_factory=lambda: quat.IDENTITY.copy())

    @classmethod
    def fit(
        cls,
        t_s,
        quaternions_wxyz,
        n_kernels: int | None = 50,
        method: str = "lstsq",
        *,
        settings: Settings | None = None,
        iterations: int = 300,
        learning_rate: float | None = None,
    ) -> QuaternionDMP:
        """Learn from one demonstration of orientations (see :meth:`DMP.fit` for the options)."""
        t = check.times(t_s, "t_s", demonstration=True)
        q = check.quaternion_samples(quaternions_wxyz, t.size, "quaternions_wxyz")
        settings = make_settings(settings, n_kernels)
        eta = chart_log(q, q[0])
        t_rel = t - t[0]
        system = _system.fit_one_segment(settings, t_rel, eta, method, iterations, learning_rate)
        return cls(system, t_rel, eta, start_wxyz=q[0].copy())

    @property
    def start(self) -> np.ndarray:
        """Start orientation ``[w, x, y, z]``."""
        return self.start_wxyz.copy()

    @property
    def goals(self) -> np.ndarray:
        """Goal orientation of every segment, (m, 4)."""
        return chart_exp(self.system.goals, self.start_wxyz)

    @property
    def goal(self) -> np.ndarray:
        """Final goal orientation ``[w, x, y, z]``."""
        return self.goals[-1]

    def _generalised(self, start, goal) -> QuaternionDMP:
        primitive = self
        if start is not None:
            primitive = primitive.with_start(start)
        if goal is not None:
            primitive = primitive.with_goal(goal)
        return primitive

    def with_start(self, start_wxyz) -> QuaternionDMP:
        """A copy starting at a new orientation; the goals stay where they are."""
        new_start = check.unit_quaternions(start_wxyz, "start")
        if new_start.shape != (4,):
            raise check.DMPInputError(f"start: must be one quaternion (4,), got {new_start.shape}")
        goals_q = self.goals
        eta_goals = np.array(
            [
                log_near(quat.multiply(g, quat.conjugate(new_start)), old)
                for g, old in zip(goals_q, self.system.goals, strict=True)
            ]
        )
        system = self.system.replace(start=np.zeros(3), goals=eta_goals)
        return dataclasses.replace(self, system=system, start_wxyz=new_start)

    def with_goal(self, goal_wxyz, segment: int = -1) -> QuaternionDMP:
        """A copy with segment ``segment``'s goal orientation moved."""
        j = self._segment(segment)
        g = check.unit_quaternions(goal_wxyz, "goal")
        if g.shape != (4,):
            raise check.DMPInputError(f"goal: must be one quaternion (4,), got {g.shape}")
        goals = self.system.goals.copy()
        goals[j] = log_near(quat.multiply(g, quat.conjugate(self.start_wxyz)), goals[j])
        return self._with_system(self.system.replace(goals=goals))

    def rotated(self, rotation_wxyz) -> QuaternionDMP:
        """Rigidly rotate the whole primitive: every orientation becomes ``rotation * q``."""
        q_r = check.unit_quaternions(rotation_wxyz, "rotation_wxyz")
        matrix = quat.to_matrix(q_r)
        system = self.system.replace(
            start=self.system.start @ matrix.T,
            goals=self.system.goals @ matrix.T,
            weights=self._rotate_weights(matrix, slice(None)),
        )
        return dataclasses.replace(
            self, system=system, start_wxyz=quat.multiply(q_r, self.start_wxyz)
        )

    def rollout(self, t_s=None, start=None, goal=None, tau=1.0) -> PoseTrajectory:
        """Integrate; see :meth:`DMP.rollout`. ``start``/``goal`` are quaternions.

        Returns
        -------
        PoseTrajectory
            ``.quaternions`` and ``.angular_velocities`` (positions and velocities ``None``).
        """
        primitive = self._generalised(start, goal)
        t, eta, eta_dot, _, _ = primitive._simulate(t_s, tau, None)
        return PoseTrajectory(
            t=t,
            positions=None,
            quaternions=chart_exp(eta, primitive.start_wxyz),
            velocities=None,
            angular_velocities=angular_velocity(eta, eta_dot),
        )
