"""Controllers that follow a trajectory, and the registry ``segdmp replay --controller`` uses.

:class:`TrajectoryTracker` follows a TCP pose trajectory on the 125 Hz grid, stiffly (position
control through the joint PD), pressing the gripper button at its events; :class:`ForceControlled`
wraps it with the paper's force P-controller (eqs. 13-14). A controller *factory* takes the
:class:`ReferenceTrajectory` to follow and returns a :class:`~segdmp.sim.Controller`;
:func:`register_controller` makes one available by name (see the :mod:`segdmp.sim` docstring).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Sequence
from typing import ClassVar

import numpy as np

from segdmp import quaternion
from segdmp._units import check_position_metres
from segdmp.data import Demonstration
from segdmp.dmp import ForceCoupling
from segdmp.segment import GripperEvent
from segdmp.sim import _robot
from segdmp.sim._cell import Cell
from segdmp.sim._episode import Command, Controller, Observation
from segdmp.sim._robot import CONTROL_HZ

__all__ = [
    "WINDOW_LEAD_S",
    "ReferenceTrajectory",
    "TrajectoryTracker",
    "InsertionGuard",
    "ForceControlled",
    "ControllerFactory",
    "CONTROLLERS",
    "register_controller",
    "controller_factory",
    "force_controlled",
    "guarded_force_control",
    "tcp_stiffness",
    "filter_factor",
    "force_loop_gain",
    "force_ringing_N",
]

SETTLE_S = 0.5
"""Time the last pose is held after a trajectory ends, before the outcome is judged."""
START_SETTLE_S = 0.2
"""Time the arm rests at the first pose before the trajectory starts."""
WINDOW_LEAD_S = 0.25
"""The force controller is switched on this long before the insertion's labelled start (the
demonstration's first contact), so a replay that touches a few ticks early is already
compliant; in free space it sees only the sensor's noise and bias (a shift of a few micrometres
at the default gains)."""


def _as_pose_trajectory(trajectory) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Accept a (t_s, positions_m, quaternions_wxyz) tuple, a Demonstration (``t_s``,
    ``position_m``, ``quaternion_wxyz``) or a :class:`segdmp.dmp.PoseTrajectory` rollout
    (``t``, ``positions``, ``quaternions``)."""
    if isinstance(trajectory, Demonstration) or hasattr(trajectory, "position_m"):
        t, pos, quat = trajectory.t_s, trajectory.position_m, trajectory.quaternion_wxyz
    elif hasattr(trajectory, "positions") and hasattr(trajectory, "quaternions"):
        if trajectory.positions is None:
            raise ValueError("trajectory has no positions (a QuaternionDMP rollout?)")
        t, pos, quat = trajectory.t, trajectory.positions, trajectory.quaternions
    else:
        try:
            t, pos, quat = trajectory
        except (TypeError, ValueError) as err:
            raise ValueError(
                "trajectory must be (t_s, positions_m, quaternions_wxyz), a Demonstration or an "
                "object with t_s, position_m and quaternion_wxyz"
            ) from err
    t = np.asarray(t, dtype=np.float64)
    pos = np.asarray(pos, dtype=np.float64)
    quat = np.asarray(quat, dtype=np.float64)
    n = t.shape[0] if t.ndim == 1 else -1
    if t.ndim != 1 or n < 2:
        raise ValueError(f"trajectory t_s must be 1-D with >= 2 samples, got shape {t.shape}")
    if pos.shape != (n, 3):
        raise ValueError(f"trajectory positions_m must have shape ({n}, 3), got {pos.shape}")
    if quat.shape != (n, 4):
        raise ValueError(f"trajectory quaternions_wxyz must have shape ({n}, 4), got {quat.shape}")
    for name, arr in (("t_s", t), ("positions_m", pos), ("quaternions_wxyz", quat)):
        if not np.all(np.isfinite(arr)):
            k = int(np.argwhere(~np.isfinite(arr))[0][0])
            raise ValueError(f"trajectory {name} has NaN or inf at sample {k}")
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ValueError(f"trajectory t_s is not strictly increasing at samples {k}, {k + 1}")
    check_position_metres(pos, "trajectory positions_m")
    norms = np.linalg.norm(quat, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-3):
        k = int(np.argmax(np.abs(norms - 1.0)))
        raise ValueError(
            f"trajectory quaternion {k} has norm {norms[k]:.4f}; unit [w, x, y, z] expected"
        )
    return t, pos, quat / norms[:, None]


def _resample(t, pos, quat) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Onto the 125 Hz grid from t[0]; positions linear, quaternions normalised linear
    (neighbouring samples are close, so this equals slerp to well below a micro-radian)."""
    grid = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * CONTROL_HZ + 1e-9)) + 1) / CONTROL_HZ
    if grid.shape == t.shape and np.allclose(grid, t, atol=1e-9, rtol=0):
        return t, pos, quat
    quat = quat.copy()
    for k in range(1, len(quat)):
        if np.dot(quat[k], quat[k - 1]) < 0:
            quat[k] = -quat[k]
    pos_g = np.column_stack([np.interp(grid, t, pos[:, i]) for i in range(3)])
    quat_g = np.column_stack([np.interp(grid, t, quat[:, i]) for i in range(4)])
    quat_g /= np.linalg.norm(quat_g, axis=1)[:, None]
    return grid, pos_g, quat_g


def _validate_events(events) -> tuple[GripperEvent, ...]:
    parsed = tuple(GripperEvent.of(item) for item in events)
    times = [e.t_s for e in parsed]
    if times != sorted(times):
        raise ValueError(f"gripper events must be sorted by time, got {times}")
    return parsed


def _validate_window(window) -> tuple[float, float] | None:
    if window is None:
        return None
    try:
        start, end = (float(v) for v in window)
    except (TypeError, ValueError):
        raise ValueError(
            f"insertion_window_s must be (start_s, end_s) or None, got {window!r}"
        ) from None
    if not (np.isfinite(start) and np.isfinite(end)) or end < start:
        raise ValueError(
            f"insertion_window_s = ({start}, {end}): must be finite with start_s <= end_s"
        )
    return start, end


@dataclasses.dataclass(frozen=True, eq=False)
class ReferenceTrajectory:
    """A TCP pose trajectory on the 125 Hz grid with its gripper events: what to follow.

    Build it with :meth:`of`. Attributes: ``t_s`` (N,), ``position_m`` (N, 3),
    ``quaternion_wxyz`` (N, 4) and ``rotation`` (N, 3, 3), base frame; ``gripper_events``,
    :class:`segdmp.segment.GripperEvent` on the trajectory's clock; ``settle_s``, how long the
    last pose is held before the outcome is judged; ``insertion_window_s``, the
    ``(start_s, end_s)`` of the insertion on the trajectory's clock (None: the trajectory has
    none), where the force controller acts.
    """

    t_s: np.ndarray
    position_m: np.ndarray
    quaternion_wxyz: np.ndarray
    rotation: np.ndarray
    gripper_events: tuple[GripperEvent, ...]
    settle_s: float = SETTLE_S
    insertion_window_s: tuple[float, float] | None = None

    @classmethod
    def of(
        cls,
        trajectory,
        gripper_events: Sequence = (),
        settle_s: float = SETTLE_S,
        insertion_window_s: tuple[float, float] | None = None,
    ):
        """Validate and resample a trajectory (see :func:`segdmp.sim.execute`)."""
        if not np.isfinite(settle_s) or not 0.0 <= settle_s <= 60.0:
            raise ValueError(f"settle_s must be in [0, 60] s, got {settle_s}")
        t, pos, quat = _resample(*_as_pose_trajectory(trajectory))
        rotation = np.array([quaternion.to_matrix(q) for q in quat])
        return cls(
            t,
            pos,
            quat,
            rotation,
            _validate_events(gripper_events),
            float(settle_s),
            _validate_window(insertion_window_s),
        )

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0])


class TrajectoryTracker:
    """Follow the path stiffly (position control), pressing the gripper at its events.

    ``reset`` puts the arm at rest at the first pose (damped-least-squares IK from the home
    pose) and lets it settle for 0.2 s; then one pose per tick, the last one held for
    ``settle_s``. The trajectory's clock advances by ``rate`` ticks per tick (1 unless a
    wrapper slows it, as :class:`InsertionGuard` does; between grid samples the pose is
    interpolated, positions linearly and quaternions normalised linearly). While ``held`` is
    True the clock stands: every tick repeats the current pose and no gripper event falls due
    (a search wrapper holds the reference while it searches). ``target_position_m`` is the
    reference position of the last tick (before any wrapper shifted it).
    """

    def __init__(self, reference: ReferenceTrajectory) -> None:
        self.reference = reference
        self._n = len(reference.t_s) + int(round(reference.settle_s * CONTROL_HZ))
        self._reset_clock()
        self.target_position_m = reference.position_m[0]

    def _reset_clock(self) -> None:
        self._clock = 0.0  # grid ticks of the trajectory elapsed; fractional when slowed
        self._ticks = 0
        self._event = 0
        self._press: bool | None = None
        self._press_tick = -1
        self._rate = 1.0
        self.trajectory_time_s = float(self.reference.t_s[0])
        self.held = False

    @property
    def rate(self) -> float:
        """Grid ticks the trajectory's clock advances per control tick, in [0, 1]."""
        return self._rate

    @rate.setter
    def rate(self, value: float) -> None:
        value = float(value)
        if not 0.0 <= value <= 1.0:
            raise ValueError(f"the tracker's clock rate must be in [0, 1], got {value}")
        self._rate = value

    @property
    def clock_time_s(self) -> float:
        """The trajectory time of the pose the next tick commands."""
        return float(self.reference.t_s[0] + self._clock / CONTROL_HZ)

    def reference_speed_mps(self) -> float:
        """Speed of the reference path at the clock (the grid step there), m/s."""
        position = self.reference.position_m
        i = min(int(self._clock), len(position) - 2)
        return float(np.linalg.norm(position[i + 1] - position[i]) * CONTROL_HZ)

    def reset(self, cell: Cell) -> np.ndarray:
        ref = self.reference
        q_start = _robot.solve_ik(ref.position_m[0], ref.rotation[0], cell.q_home, iterations=100)
        cell.reset_arm(q_start)
        for _ in range(int(START_SETTLE_S * CONTROL_HZ)):
            cell.step(q_start)
        self._reset_clock()
        return q_start

    def done(self) -> bool:
        return self._clock >= self._n

    def scheduled_gripper(self) -> bool | None:
        """The gripper event due at this tick (the last one, if several), or None: pressed at
        the start of the tick, before the robot senses it."""
        if self.held:
            return None
        if self._press_tick != self._ticks:
            t_k = self.clock_time_s
            events = self.reference.gripper_events
            self._press = None
            while self._event < len(events) and events[self._event].t_s <= t_k + 1e-9:
                self._press = events[self._event].closes
                self._event += 1
            self._press_tick = self._ticks
        return self._press

    def _pose_at_clock(self) -> tuple[np.ndarray, np.ndarray]:
        ref = self.reference
        last = len(ref.t_s) - 1
        i = min(int(self._clock), last)
        frac = self._clock - i if i < last else 0.0
        if frac == 0.0:
            return ref.position_m[i], ref.rotation[i]
        position = (1.0 - frac) * ref.position_m[i] + frac * ref.position_m[i + 1]
        q0, q1 = ref.quaternion_wxyz[i], ref.quaternion_wxyz[i + 1]
        q = (1.0 - frac) * q0 + frac * (q1 if np.dot(q0, q1) >= 0.0 else -q1)
        return position, quaternion.to_matrix(q / np.linalg.norm(q))

    def act(self, observation: Observation) -> Command:
        self.trajectory_time_s = self.clock_time_s
        press = self.scheduled_gripper()
        position, rotation = self._pose_at_clock()
        if not self.held:
            self._clock += self._rate
        self._ticks += 1
        self.target_position_m = position
        return Command(position, rotation, gripper_closed=press)


@dataclasses.dataclass(frozen=True)
class InsertionGuard:
    """Slow the trajectory's clock in the insertion so the reference cannot run ahead of a part
    that does not move: a speed cap and a phase stop on the push.

    Each tick of the force-controlled window the tracker's clock advances at

    ``rate = min(1, v_max / |v_ref|) * clip((F_stop - |F_z|) / (F_stop - F_slow), 0, 1)``

    grid ticks per tick, with ``v_ref`` the reference path's speed at the clock and ``F_z``
    the wrist force along the tool's z axis (the push along the part's axis, unfiltered, so
    the stop acts in the tick the push rises). It is the phase stopping of Ijspeert et al.
    (2013, *Neural Computation* 25(2)), which slows a DMP's phase while the tracking error is
    large, driven here by the contact force: below ``slow_force_N`` the path runs at its own
    speed (capped at ``max_speed_mps``), above ``stop_force_N`` it waits, in between it slows.

    Why. A demonstration whose part stuck on the rim and then gave way records that release
    as a plunge of several millimetres in a few ticks (the pipe taught with seed 3 in Bullet's
    own contact model moves at over 100 mm/s in its insertion); a replay whose part has not
    given way yet follows the plunge into the rim, and eq. 13 alone lets the force rise
    towards the reference's lead over ``K_F`` (a lead of 8 mm at the default 8e-5 m/N is
    100 N): that replay stops at the force limit (both in ``tests/test_sim_force_control.py``).
    With the guard the push stays near ``stop_force_N``, and a part that still does not move
    mostly ends as ``stuck_on_rim`` or ``jammed`` instead. The force limit is on the sum of
    the contact's normal forces, which a part held at the bore's entry makes larger than the
    push it feels (over 40 N of contact at the 25 N stop for that pipe, held by a contact
    point Bullet kept from the chamfer the pipe had passed: see
    :class:`segdmp.sim.CellConfig`, ``contact_breaking_threshold_m``), so such a replay can
    still reach it.
    ``bench/replay_success.py`` measures what the guard changes.

    A wait has an end: once the clock has run slower than :attr:`WAITING_RATE` for
    ``max_wait_s`` in one stretch, the controller gives the insertion up and the episode ends
    with the part where it is (a part that has not moved in that time under the stop force is
    judged as it lies, ``stuck_on_rim`` or ``jammed``, instead of being held there until the
    episode's time runs out).

    Parameters
    ----------
    max_speed_mps : float
        The reference's top speed in the window, m/s (default 20 mm/s, several times a
        careful descent and a fifth of the plunges above).
    slow_force_N, stop_force_N : float
        The push at which the clock starts to slow, and at which it stops, N
        (``0 <= slow_force_N < stop_force_N <= PART_FORCE_LIMIT_N``).
    max_wait_s : float or None
        The longest wait in one stretch, s (default 5 s; None: no limit).
    """

    WAITING_RATE: ClassVar[float] = 0.05
    """A clock running slower than this (grid ticks per tick) is waiting for the part."""

    max_speed_mps: float = 0.02
    slow_force_N: float = 10.0
    stop_force_N: float = 25.0
    max_wait_s: float | None = 5.0

    def __post_init__(self) -> None:
        from segdmp.sim._outcome import PART_FORCE_LIMIT_N

        names = ["max_speed_mps", "slow_force_N", "stop_force_N"]
        if self.max_wait_s is not None:
            names.append("max_wait_s")
        for name in names:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
                raise TypeError(f"InsertionGuard.{name} must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"InsertionGuard.{name} must be finite, got {value}")
        if not 0.0 < self.max_speed_mps <= 1.0:
            raise ValueError(
                f"InsertionGuard.max_speed_mps = {self.max_speed_mps}: must be in (0, 1] m/s"
            )
        if self.max_wait_s is not None and not self.max_wait_s > 0.0:
            raise ValueError(
                f"InsertionGuard.max_wait_s = {self.max_wait_s}: must be > 0 s (or None)"
            )
        if not 0.0 <= self.slow_force_N < self.stop_force_N <= PART_FORCE_LIMIT_N:
            raise ValueError(
                f"InsertionGuard: need 0 <= slow_force_N < stop_force_N <= "
                f"{PART_FORCE_LIMIT_N:g} N (the part force limit), got {self.slow_force_N} "
                f"and {self.stop_force_N}"
            )

    def clock_rate(self, reference_speed_mps: float, axial_force_N: float) -> float:
        """The clock's rate for a reference speed (m/s) and a push along the tool axis (N)."""
        speed = abs(float(reference_speed_mps))
        rate = 1.0 if speed <= self.max_speed_mps else self.max_speed_mps / speed
        span = self.stop_force_N - self.slow_force_N
        give = (self.stop_force_N - abs(float(axial_force_N))) / span
        return float(rate * min(1.0, max(0.0, give)))


class ForceControlled:
    """The paper's force P-controller (eqs. 13-14) around a :class:`TrajectoryTracker`.

    While ``coupling.active(t)`` on the trajectory's clock, the wrench, taken about the
    compliance centre ``centre_in_tool_m`` (tool frame; the held part's leading point in an
    execution, see :func:`segdmp.sim.execute`) and low-passed at ``cutoff_hz`` (default
    :attr:`CUTOFF_HZ`, 2 Hz; :func:`filter_factor` gives its per-tick factor), shifts
    and turns the tracker's target: ``y = y_T + K_F q F q^-1`` and ``q = exp(K_M q M q^-1)
    q_T``, the turn made about the centre, with ``q`` the measured orientation
    (:meth:`segdmp.dmp.ForceCoupling.offset`). A lateral force at the part's tip then moves
    the part sideways without tilting it, and a torque about the tip turns it about the tip,
    the remote-compliance-centre behaviour the teaching admittance has too. After the window the
    correction fades with the filter instead of jumping back. With an :class:`InsertionGuard`
    the tracker's clock slows and stops in the window while the part pushes back (past the
    paper, which runs the trajectory on its own clock), and a wait of the guard's
    ``max_wait_s`` gives the insertion up: :meth:`done` turns True (``gave_up``) and
    :meth:`episode_notes` says so.

    Stability. In contact the target shift closes a loop through the arm's stiffness ``k``;
    against a rigid contact, with the filter's per-tick factor ``alpha = 1 - exp(-2 pi f_c T)``,
    its gain per control period is ``g = K_F k alpha`` (``K_M k_rot alpha`` for the turn). The
    arm is stiffest along its extended axis (:func:`tcp_stiffness` of
    :data:`segdmp.sim.EXECUTION_GAINS`: 45-63 kN/m and 0.9-2 kN m/rad at the tasks' goals).
    Behind a 20 Hz filter (alpha = 0.63) K_F = 5e-5 m/N already has g > 1 along that axis;
    behind the 2 Hz filter (alpha = 0.096) the default gains keep g <= 0.5 along every axis.
    The rigid-contact figure is conservative: notebook 06's gain sweep still seats the USB plug
    of seed 0 at g = 3, ringing more, and runs away far past it (``bench/force_control.py``
    sweeps the gains in the cell).
    """

    CUTOFF_HZ = 2.0
    """The default cutoff of the wrench's low-pass filter (``cutoff_hz`` replaces it)."""

    def __init__(
        self,
        tracker: TrajectoryTracker,
        coupling: ForceCoupling,
        centre_in_tool_m=None,
        cutoff_hz: float | None = None,
        guard: InsertionGuard | None = None,
    ) -> None:
        if guard is not None and not isinstance(guard, InsertionGuard):
            raise TypeError(f"guard must be an InsertionGuard or None, got {type(guard).__name__}")
        cutoff_hz = self.CUTOFF_HZ if cutoff_hz is None else float(cutoff_hz)
        if not np.isfinite(cutoff_hz) or not 0.0 < cutoff_hz <= CONTROL_HZ / 2:
            raise ValueError(
                f"cutoff_hz must be in (0, {CONTROL_HZ / 2:g}] Hz (half the control rate), "
                f"got {cutoff_hz}"
            )
        if not isinstance(coupling, ForceCoupling):
            raise TypeError(f"coupling must be a ForceCoupling, got {type(coupling).__name__}")
        centre = np.zeros(3) if centre_in_tool_m is None else np.asarray(centre_in_tool_m, float)
        if centre.shape != (3,) or not np.all(np.isfinite(centre)) or np.max(np.abs(centre)) > 0.5:
            raise ValueError(
                f"centre_in_tool_m must be 3 finite numbers within 0.5 m of the TCP, got "
                f"{centre_in_tool_m!r}"
            )
        self.tracker = tracker
        self.coupling = coupling
        self.centre_in_tool_m = centre
        self.cutoff_hz = cutoff_hz
        self.guard = guard
        self._alpha = filter_factor(cutoff_hz)
        # the sensor's measuring origin seen from the centre, for the torque about the centre
        self._sensor_from_centre = -_robot.TCP_IN_SENSOR_M - centre
        self._filtered = np.zeros(6)
        self._reset_wait()

    def _reset_wait(self) -> None:
        self._wait_ticks = 0
        self._longest_wait_ticks = 0
        self.gave_up = False

    def reset(self, cell: Cell) -> np.ndarray:
        self._filtered = np.zeros(6)
        self._reset_wait()
        return self.tracker.reset(cell)

    def done(self) -> bool:
        return self.gave_up or self.tracker.done()

    def episode_notes(self) -> dict | None:
        """With a guard: its longest wait in one stretch (s) and whether the insertion was
        given up after ``max_wait_s``; None without one."""
        if self.guard is None:
            return None
        return {
            "guard": "gave_up" if self.gave_up else "finished",
            "longest_wait_s": self._longest_wait_ticks / CONTROL_HZ,
        }

    def scheduled_gripper(self) -> bool | None:
        return self.tracker.scheduled_gripper()

    def act(self, observation: Observation) -> Command:
        if self.guard is not None:
            clock_s = self.tracker.clock_time_s
            # past the path's last pose the settle runs on, so an episode always ends
            guarding = self.coupling.active(clock_s) and clock_s < self.tracker.reference.t_s[-1]
            self.tracker.rate = (
                self.guard.clock_rate(
                    self.tracker.reference_speed_mps(), float(observation.wrench[2])
                )
                if guarding
                else 1.0
            )
            self._count_wait(guarding and self.tracker.rate < self.guard.WAITING_RATE)
        command = self.tracker.act(observation)
        if self.coupling.active(self.tracker.trajectory_time_s):
            wrench = np.asarray(observation.wrench, dtype=np.float64)
            about_centre = np.concatenate(
                [wrench[:3], wrench[3:] + _robot.cross(self._sensor_from_centre, wrench[:3])]
            )
            self._filtered += self._alpha * (about_centre - self._filtered)
        elif np.any(self._filtered):
            self._filtered *= 1.0 - self._alpha
            if np.max(np.abs(self._filtered)) < 1e-9:
                self._filtered[:] = 0.0
        if not np.any(self._filtered):
            return command
        shift, turn = self.coupling.offset(
            quaternion.from_matrix(observation.rotation), self._filtered[:3], self._filtered[3:]
        )
        turn_matrix = quaternion.to_matrix(turn)
        centre = command.rotation @ self.centre_in_tool_m
        return dataclasses.replace(
            command,
            position_m=command.position_m + (shift + (centre - turn_matrix @ centre)),
            rotation=turn_matrix @ command.rotation,
        )

    def _count_wait(self, waiting: bool) -> None:
        self._wait_ticks = self._wait_ticks + 1 if waiting else 0
        self._longest_wait_ticks = max(self._longest_wait_ticks, self._wait_ticks)
        limit_s = self.guard.max_wait_s
        if limit_s is not None and self._wait_ticks >= round(limit_s * CONTROL_HZ):
            self.gave_up = True


def tcp_stiffness(q_rad, gains) -> tuple[np.ndarray, np.ndarray]:
    """Principal stiffnesses of the arm at the TCP for joint gains ``gains`` at ``q_rad``:
    ``(translational N/m, rotational N m/rad)``, each sorted, from the compliance
    ``C = J Kp^-1 J^T`` (the static stiffness the joint PD gives the TCP)."""
    _, _, jac = _robot.forward_kinematics(q_rad)
    compliance = jac @ np.diag(1.0 / np.asarray(gains.kp_Nm_per_rad)) @ jac.T
    return (
        np.sort(1.0 / np.linalg.eigvalsh(compliance[:3, :3])),
        np.sort(1.0 / np.linalg.eigvalsh(compliance[3:, 3:])),
    )


def filter_factor(cutoff_hz: float, rate_hz: float = CONTROL_HZ) -> float:
    """The per-tick factor ``alpha`` of a first-order low-pass filter.

    The filter is ``y[k+1] = y[k] + alpha (u[k] - y[k])``, the exact discretisation of a
    first-order lag with cutoff ``f_c`` sampled at ``rate_hz``.

    Parameters
    ----------
    cutoff_hz : float
        The filter's cutoff frequency ``f_c``, Hz (> 0).
    rate_hz : float
        The sampling rate, Hz; the 125 Hz control rate by default.

    Returns
    -------
    float
        ``alpha = 1 - exp(-2 pi f_c / rate_hz)``, in (0, 1).
    """
    if not (np.isfinite(cutoff_hz) and np.isfinite(rate_hz)) or cutoff_hz <= 0 or rate_hz <= 0:
        raise ValueError(f"cutoff_hz and rate_hz must be > 0, got {cutoff_hz} and {rate_hz}")
    return float(1.0 - np.exp(-2.0 * np.pi * cutoff_hz / rate_hz))


def force_loop_gain(gain, stiffness, cutoff_hz: float = ForceControlled.CUTOFF_HZ) -> float:
    """The force controller's loop gain per control period against a rigid contact.

    In contact the setpoint shift of eq. 13 (or the turn of eq. 14) closes a loop through the
    arm's stiffness; behind the wrench filter its gain per tick is ``g = K k alpha`` along the
    stiffest axis (see :class:`ForceControlled`, "Stability").

    Parameters
    ----------
    gain : float
        ``K_F`` in m/N (or ``K_M`` in rad/(N m)).
    stiffness : float or array
        The arm's stiffness at the TCP, N/m (or N m/rad), e.g. the first array of
        :func:`tcp_stiffness`; the largest entry is used.
    cutoff_hz : float
        The wrench filter's cutoff, Hz (the controller's 2 Hz by default).

    Returns
    -------
    float
        ``g = gain * max(stiffness) * filter_factor(cutoff_hz)``, dimensionless.
    """
    return float(gain) * float(np.max(stiffness)) * filter_factor(cutoff_hz)


def force_ringing_N(recording: Demonstration, window_s, start_s: float = 0.0) -> float:
    """How much the measured force rings in a time window of an execution.

    The RMS over the window of the tick-to-tick change of the wrist force,
    ``sqrt(mean_k |F[k+1] - F[k]|^2)``. A steady insertion gives little more than the sensor's
    noise (about 0.14 N in the cell); a force loop past its stability bound rings at up to half
    the control rate and gives several times that.

    Parameters
    ----------
    recording : Demonstration
        The execution's log (``ExecutionOutcome.recording``), with ``force_N``.
    window_s : (start_s, end_s)
        The window on the trajectory's clock, e.g. :func:`segdmp.sim.insertion_window_of` of
        the replayed demonstration.
    start_s : float
        The trajectory time of the recording's first sample (a replay of a demonstration
        starts at the demonstration's first sample, ``demo.t_s[0]``).

    Returns
    -------
    float
        The RMS force change per tick, N; 0.0 when the window holds fewer than two samples.
    """
    if recording.force_N is None:
        raise ValueError(f"{recording.source}: the recording has no force_N")
    begin, end = (float(v) for v in window_s)
    t = recording.t_s - recording.t_s[0] + float(start_s)
    inside = (t >= begin) & (t <= end)
    steps = np.diff(recording.force_N[inside], axis=0)
    return float(np.sqrt(np.mean(np.sum(steps**2, axis=1)))) if len(steps) else 0.0


ControllerFactory = Callable[[ReferenceTrajectory], Controller]
"""Makes the controller of one episode from the trajectory it is to follow."""

CONTROLLERS: dict[str, ControllerFactory] = {}
"""Controllers by name, for ``segdmp replay --controller NAME`` (use :func:`register_controller`
to add one)."""
_NAME = re.compile(r"^[a-z][a-z0-9_-]{0,39}$")


def register_controller(name: str, factory: ControllerFactory, replace: bool = False) -> None:
    """Make ``factory`` available as ``name`` (lower case letters, digits, ``-`` and ``_``).

    Raises ValueError for a bad name, a name already taken (unless ``replace``) or a factory
    that is not callable.
    """
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(
            f"controller name {name!r}: use 1-40 lower-case letters, digits, '-' or '_', "
            "starting with a letter"
        )
    if not callable(factory):
        raise ValueError(f"controller {name!r}: the factory must be callable, got {factory!r}")
    if name in CONTROLLERS and not replace:
        raise ValueError(f"controller {name!r} is already registered (pass replace=True)")
    CONTROLLERS[name] = factory


def controller_factory(name: str) -> ControllerFactory:
    """The factory registered as ``name``, with a clear error listing the others."""
    try:
        return CONTROLLERS[name]
    except KeyError:
        raise ValueError(
            f"unknown controller {name!r}; registered: {', '.join(sorted(CONTROLLERS))}"
        ) from None


def force_controlled(
    reference: ReferenceTrajectory,
    coupling: ForceCoupling | None = None,
    centre_in_tool_m=None,
    cutoff_hz: float | None = None,
) -> ForceControlled | TrajectoryTracker:
    """Track the path, with the force P-controller (eqs. 13-14) in the insertion window.

    ``coupling`` (default gains when None) acts in ``reference.insertion_window_s``, from
    :data:`WINDOW_LEAD_S` before its start; ``centre_in_tool_m`` is the compliance centre
    (the TCP when None); ``cutoff_hz`` the wrench filter's cutoff (2 Hz when None). A
    reference without an insertion is tracked by position throughout. Other gains in a
    replay, e.g. for a gain sweep::

        factory = functools.partial(sim.force_controlled, coupling=ForceCoupling(3e-4),
                                    centre_in_tool_m=sim.compliance_centre_in_tool("usb"))
        sim.replay(demo, controller=factory)
    """
    if reference.insertion_window_s is None:
        return TrajectoryTracker(reference)
    start, end = reference.insertion_window_s
    coupling = (ForceCoupling() if coupling is None else coupling).within(
        start - WINDOW_LEAD_S, end
    )
    return ForceControlled(TrajectoryTracker(reference), coupling, centre_in_tool_m, cutoff_hz)


def guarded_force_control(
    reference: ReferenceTrajectory,
    coupling: ForceCoupling | None = None,
    centre_in_tool_m=None,
    cutoff_hz: float | None = None,
    guard: InsertionGuard | None = None,
) -> ForceControlled | TrajectoryTracker:
    """As :func:`force_controlled`, with an :class:`InsertionGuard` (default settings when
    None) slowing the trajectory's clock in the insertion window (``segdmp replay --controller
    guarded-force-control``)."""
    if guard is not None and not isinstance(guard, InsertionGuard):
        raise TypeError(f"guard must be an InsertionGuard or None, got {guard!r}")
    made = force_controlled(reference, coupling, centre_in_tool_m, cutoff_hz)
    if isinstance(made, ForceControlled):
        made.guard = InsertionGuard() if guard is None else guard
    return made


register_controller("track", TrajectoryTracker)
register_controller("force-control", force_controlled)
register_controller("guarded-force-control", guarded_force_control)
