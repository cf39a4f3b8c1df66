"""Stepping a primitive in a control loop: ``runner.step(dt)``."""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp import quaternion as quat
from segdmp.dmp import _system
from segdmp.dmp import _validate as check
from segdmp.dmp._canonical import SegmentClock
from segdmp.dmp._moves import position_turns

__all__ = ["Runner", "Setpoint"]


@dataclasses.dataclass(frozen=True, eq=False)
class Setpoint:
    """The output of one step.

    Attributes
    ----------
    t_s : float
        Time since the runner started, s.
    position : (D,) array
        Position setpoint (after the force coupling, eq. 13, when there is one).
    velocity : (D,) array
        The DMP's velocity.
    quaternion : (4,) array or None
        Orientation setpoint (after eq. 14), for a Cartesian primitive.
    angular_velocity : (3,) array or None
        Base-frame angular velocity, for a Cartesian primitive.
    """

    t_s: float
    position: np.ndarray
    velocity: np.ndarray
    quaternion: np.ndarray | None = None
    angular_velocity: np.ndarray | None = None


class Runner:
    """Advances a primitive step by step, with coupling terms.

    Each step integrates exactly over ``dt`` (as :meth:`DMP.rollout` does), with the
    acceleration couplings evaluated at the step's start and held over it. Without couplings,
    stepping at the rollout's sample times gives the rollout's numbers.

    Use :meth:`segdmp.dmp.DMP.runner` or :meth:`segdmp.dmp.CartesianDMP.runner` to make one.

    Parameters
    ----------
    primitive : DMP or CartesianDMP
    tau : float or sequence
        Temporal scaling, as in ``rollout``.
    couplings : sequence
        Objects with ``acceleration(position, velocity) -> (3,)`` (or (D,) for a DMP),
        added to the acceleration of the position dimensions.
    start_velocity : (D,) array, optional
    force_coupling : ForceCoupling, optional
        Eqs. 13-14 at the output (Cartesian primitives; pass the wrench to :meth:`step`).
    """

    def __init__(self, primitive, tau=1.0, couplings=(), start_velocity=None, force_coupling=None):
        self._primitive = primitive
        self._system = primitive.system
        self._taus = _system.as_taus(tau, self._system.n_segments)
        self._couplings = tuple(couplings)
        for c in self._couplings:
            if not callable(getattr(c, "acceleration", None)):
                raise TypeError(f"couplings: {type(c).__name__} has no acceleration(position, v)")
        self._force = force_coupling
        self._cartesian = hasattr(primitive, "_to_poses")
        if force_coupling is not None and not self._cartesian:
            raise TypeError("force_coupling: needs a CartesianDMP (eqs. 13-14 act on a pose)")
        n = self._system.n_dims
        self._coupled = slice(0, 3) if self._cartesian else slice(0, n)
        self.t_s = 0.0
        self.y = self._system.start.copy()
        self.v = np.zeros(n) if start_velocity is None else check.vector(start_velocity, n, "v0")

    @property
    def duration_s(self) -> float:
        """Real-time length of the primitive (it keeps holding the goal after that)."""
        return _system.real_duration(self._system, self._taus)

    def step(self, dt: float, force_N=None, torque_Nm=None) -> Setpoint:
        """Advance by ``dt`` seconds and return the new setpoint.

        Parameters
        ----------
        dt : float
            Step, s (> 0).
        force_N, torque_Nm : (3,) arrays, optional
            Tool-frame wrench for the force coupling (zero when not given).
        """
        dt = check.positive(dt, "dt")
        drive = _system.input_at(self._system, self._taus, np.array([self.t_s, self.t_s + dt]))
        # A step straddling a junction uses the tau at its middle (rollout splits it there).
        clock = SegmentClock(self._system.durations_s, self._taus)
        tau = float(self._taus[clock.segment_of(self.t_s + 0.5 * dt)])
        u = drive / tau**2
        if self._couplings:
            # Couplings see the output (segment moves applied); their accelerations are turned
            # back into the primitive's own frame when a move rotates.
            p, v, turn = self._output_state()
            extra = np.zeros_like(self.y)
            for c in self._couplings:
                a = np.asarray(c.acceleration(p, v), dtype=np.float64)
                extra[self._coupled] += a if turn is None else quat.rotate(quat.conjugate(turn), a)
            u = u + extra[None, :]
        phi, b0, b1 = self._system.settings.spring.step_matrices(dt, float(tau))
        y = phi[0, 0] * self.y + phi[0, 1] * self.v + b0[0] * u[0] + b1[0] * u[1]
        v = phi[1, 0] * self.y + phi[1, 1] * self.v + b0[1] * u[0] + b1[1] * u[1]
        self.y, self.v = y, v
        self.t_s += dt
        return self.setpoint(force_N, torque_Nm)

    def _phase(self):
        clock = SegmentClock(self._system.durations_s, self._taus)
        t = np.array([self.t_s])
        return clock.phase(t), 1.0 / self._taus[clock.segment_of(t)]

    def _output_state(self):
        """Coupled position and velocity after the segment moves, and the moves' rotation."""
        phase, rate = self._phase()
        y, v = self.y[None, :], self.v[None, :]
        if not self._primitive.moves:
            return self.y[self._coupled].copy(), self.v[self._coupled].copy(), None
        y, v, _, _ = self._primitive._moved(phase, rate, y, v, dims=self._coupled)
        turn = position_turns(self._primitive.moves, phase, self._system.durations_s)
        return y[0, self._coupled], v[0, self._coupled], turn[0]

    def setpoint(self, force_N=None, torque_Nm=None) -> Setpoint:
        """The current setpoint (without stepping)."""
        phase, rate = self._phase()
        if not self._cartesian:
            y, v, _, _ = self._primitive._moved(phase, rate, self.y[None, :], self.v[None, :])
            return Setpoint(self.t_s, y[0].copy(), v[0].copy())
        pose = self._primitive._to_poses(
            np.array([self.t_s]), self.y[None, :], self.v[None, :], phase, rate
        )
        position, q = pose.positions[0].copy(), pose.quaternions[0].copy()
        if self._force is not None and self._force.active(self.t_s):
            position, q = self._force.setpoint(
                position,
                q,
                np.zeros(3) if force_N is None else force_N,
                np.zeros(3) if torque_Nm is None else torque_Nm,
            )
        return Setpoint(
            self.t_s, position, pose.velocities[0].copy(), q, pose.angular_velocities[0].copy()
        )
