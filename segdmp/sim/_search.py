"""Force-controlled search when an insertion stalls: a spiral in the plane of the hole, a
rocking (tilt) about the part's tip.

Both wrap the paper's force-controlled insertion (:class:`~segdmp.sim.ForceControlled` around a
:class:`~segdmp.sim.TrajectoryTracker`) and stay out of the way until a :class:`StallDetector`
says the insertion has stalled: in the insertion window the part presses along the hole axis,
the reference goes on deeper and the part does not. Then the reference is held, the push along
the axis is regulated to ``press_force_N`` and the search moves the part until it drops (depth
progress of ``drop_m``); the search's last offset is kept and the reference resumes down to the
seat (one search an episode: a part that sticks again further down is left to eq. 13). A search
that runs out of radius, amplitude or time lifts the part ``lift_m`` off the rim and ends the
episode holding it (``stuck_on_rim``; the recording's ``metadata["controller_notes"]`` say
``"gave_up"``) rather than pressing on.

The push regulation is an integral on top of eq. 13: ``d <- d + k_I (F_press - F_axis) T``
shifts the held reference along the axis, with ``F_axis`` the push filtered as eq. 13's wrench
and ``k_I`` = :attr:`SpiralSearch.PRESS_GAIN_M_PER_NS`.

The hole axis is the reference's tool z at the stall (tool z points down, base -z, in this
cell); depth is the TCP position along it.
"""

from __future__ import annotations

import collections
import dataclasses
import math

import numpy as np

from segdmp import quaternion
from segdmp.dmp import ForceCoupling
from segdmp.sim._cell import Cell
from segdmp.sim._controllers import (
    WINDOW_LEAD_S,
    ForceControlled,
    InsertionGuard,
    ReferenceTrajectory,
    TrajectoryTracker,
    filter_factor,
    register_controller,
)
from segdmp.sim._episode import Command, Observation
from segdmp.sim._robot import CONTROL_HZ

__all__ = [
    "StallDetector",
    "SpiralSearch",
    "TiltSearch",
    "spiral_offsets",
    "spiral_search",
    "tilt_search",
    "guarded_spiral_search",
    "guarded_tilt_search",
]


@dataclasses.dataclass
class StallDetector:
    """Says when an insertion has stalled: pushing, the reference going on, the part not.

    :meth:`update` is fed one tick at a time; it fires when, over the last ``dwell_s``,

    - the push along the hole axis stayed above ``force_N`` (contact, not free space),
    - the part's depth advanced less than ``progress_m`` (no progress), and
    - the reference's depth advanced at least ``reference_lead_m`` (the plan expected progress;
      a part pressed home at the seat, where the reference stands, is not a stall), or an
      :class:`~segdmp.sim.InsertionGuard` held the reference's clock throughout.

    Parameters
    ----------
    force_N : float
        Push threshold, N (default 20 N). The force controller gets its chance first: while
        the part slides down the chamfer towards the bore it lags the reference, and the push
        grows with the lag (about 7 kN/m: arm and eq. 13 in series), so 20 N is a part about
        3 mm behind. The replay of USB seed 0 with the goal 1.3 mm sideways drops in at 20 N;
        at 1.5 mm it stays on the rim and the push climbs on to the 60 N force limit.
    progress_m : float
        Depth progress below which the part counts as stopped, m (default 0.5 mm). A part
        pressed on the rim still creeps about 1 mm/s deeper as the push grows (the contact and
        the grasp give); a part that finds the bore drops millimetres in a tenth of a second.
    dwell_s : float
        How long the three conditions must hold, s (default 0.25 s, about 10 N more push at
        the rate a stalled replay builds it).
    reference_lead_m : float
        Depth the reference must advance over the dwell, m (default 0.5 mm; a replay's
        insertion runs at about 6 mm/s).
    """

    force_N: float = 20.0
    progress_m: float = 0.0005
    dwell_s: float = 0.25
    reference_lead_m: float = 0.0005

    def __post_init__(self) -> None:
        for name in ("force_N", "progress_m", "dwell_s", "reference_lead_m"):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"StallDetector.{name} must be finite and > 0, got {value}")
        self._window: collections.deque = collections.deque()

    def reset(self) -> None:
        self._window.clear()

    def update(
        self,
        t_s: float,
        push_N: float,
        depth_m: float,
        reference_depth_m: float,
        waiting: bool = False,
    ) -> bool:
        """One tick: the time (s), the push along the axis (N, positive into the hole), the
        part's and the reference's depth along the axis (m), and whether an
        :class:`~segdmp.sim.InsertionGuard` is holding the reference's clock (it then stands
        in for the reference's lead: the plan waits for the part instead of running ahead).
        True when stalled."""
        if not push_N > self.force_N:
            self._window.clear()
            return False
        window = self._window
        window.append((float(t_s), float(depth_m), float(reference_depth_m), bool(waiting)))
        # keep exactly one sample at or before the dwell's start
        while len(window) > 1 and window[1][0] <= t_s - self.dwell_s + 1e-9:
            window.popleft()
        t0, depth0, reference0, _ = window[0]
        if t_s - t0 < self.dwell_s - 1e-9:
            return False
        led = reference_depth_m - reference0 >= self.reference_lead_m
        waited = all(sample[3] for sample in window)
        return depth_m - depth0 < self.progress_m and (led or waited)


def spiral_offsets(
    pitch_m: float, speed_m_per_s: float, max_radius_m: float, rate_hz: float = CONTROL_HZ
) -> np.ndarray:
    """The per-tick waypoints of an Archimedean spiral from its centre out to ``max_radius_m``.

    ``r = p theta / (2 pi)``: the radius grows by the pitch ``p`` every turn, so no point of the
    disc is farther than ``p / 2`` from the path. The path is walked at a constant speed ``v``
    along its arc: with ``b = p / (2 pi)``, ``s(theta) = b / 2 (theta sqrt(1 + theta^2) +
    asinh theta)``, and waypoint ``k`` is at ``s = k v T`` (``T = 1 / rate_hz``), so
    ``dtheta / dt = v / sqrt(r^2 + b^2)``.

    Parameters
    ----------
    pitch_m : float
        ``p``, the radial distance between turns, m.
    speed_m_per_s : float
        ``v``, the speed along the path, m/s.
    max_radius_m : float
        The last waypoint is the first at or beyond this radius, clipped to it, m.
    rate_hz : float
        Waypoints per second (the 125 Hz control rate by default).

    Returns
    -------
    (N, 2) array
        Offsets in the plane of the hole, m; the first is ``(0, 0)``.
    """
    for name, value in (
        ("pitch_m", pitch_m),
        ("speed_m_per_s", speed_m_per_s),
        ("max_radius_m", max_radius_m),
        ("rate_hz", rate_hz),
    ):
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"{name} must be finite and > 0, got {value}")
    b = pitch_m / (2.0 * math.pi)
    step = speed_m_per_s / rate_hz
    if step > pitch_m:
        raise ValueError(
            f"a step of {step:g} m per tick is longer than the pitch {pitch_m:g} m: slow down"
        )
    theta_max = max_radius_m / b
    # s(theta) = b / 2 (theta sqrt(1 + theta^2) + asinh theta) inverted by Newton's method, so
    # each tick covers exactly v T of the arc, also near the centre where the spiral curls
    s_max = 0.5 * b * (theta_max * math.sqrt(1.0 + theta_max**2) + math.asinh(theta_max))
    targets = np.append(np.arange(0.0, s_max, step), s_max)
    theta_arr = np.sqrt(2.0 * targets / b)
    for _ in range(50):
        arc = 0.5 * b * (theta_arr * np.sqrt(1.0 + theta_arr**2) + np.arcsinh(theta_arr))
        change = (arc - targets) / (b * np.sqrt(1.0 + theta_arr**2))
        theta_arr = np.clip(theta_arr - change, 0.0, theta_max)
        if np.max(np.abs(change)) < 1e-12:
            break
    r = b * theta_arr
    return np.column_stack([r * np.cos(theta_arr), r * np.sin(theta_arr)])


class _InsertionSearch:
    """The shared machinery: stall detection, holding the reference, regulating the push,
    detecting the drop, resuming, giving up. A subclass gives the search's motion."""

    name = "search"

    PRESS_GAIN_M_PER_NS = 5e-4
    """Integral gain of the push regulation, m/(N s): against the cell's 7 kN/m from the
    setpoint to the contact force (arm and eq. 13 in series) it settles in about 0.3 s, slow
    beside the wrench filter's 0.08 s."""
    LIFT_S = 1.0
    """A search that gave up lifts the part at ``lift_m / LIFT_S`` until it is ``lift_m`` above
    where it stalled (measured), holds it there for ``LIFT_S`` and ends the episode (at the
    latest ``4 LIFT_S`` after giving up)."""

    def __init__(
        self,
        reference: ReferenceTrajectory,
        coupling: ForceCoupling | None = None,
        centre_in_tool_m=None,
        cutoff_hz: float | None = None,
        detector: StallDetector | None = None,
        press_force_N: float = 8.0,
        drop_m: float = 0.001,
        max_duration_s: float = 20.0,
        lift_m: float = 0.002,
        guard: InsertionGuard | None = None,
    ) -> None:
        if guard is not None and not isinstance(guard, InsertionGuard):
            raise TypeError(f"guard must be an InsertionGuard or None, got {guard!r}")
        if reference.insertion_window_s is None:
            raise ValueError(f"{self.name}: the reference has no insertion window to search in")
        for label, value in (
            ("press_force_N", press_force_N),
            ("drop_m", drop_m),
            ("max_duration_s", max_duration_s),
            ("lift_m", lift_m),
        ):
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"{self.name}: {label} must be finite and > 0, got {value}")
        start, end = reference.insertion_window_s
        self.coupling = (ForceCoupling() if coupling is None else coupling).within(
            start - WINDOW_LEAD_S, end
        )
        self.reference = reference
        self.tracker = TrajectoryTracker(reference)
        self._centre_given = None if centre_in_tool_m is None else np.asarray(centre_in_tool_m)
        self.cutoff_hz = cutoff_hz
        self.detector = StallDetector() if detector is None else detector
        self.press_force_N = float(press_force_N)
        self.drop_m = float(drop_m)
        self.max_duration_s = float(max_duration_s)
        self.lift_m = float(lift_m)
        self._alpha = filter_factor(ForceControlled.CUTOFF_HZ if cutoff_hz is None else cutoff_hz)
        self.guard = guard
        self.inner: ForceControlled | None = None
        if self._centre_given is not None:
            # checks the centre now; reset builds it again with the same centre
            self.inner = ForceControlled(
                self.tracker, self.coupling, self._centre_given, cutoff_hz, guard
            )
        self._reset_state()

    def _reset_state(self) -> None:
        self.state = "tracking"  # tracking -> searching -> found | gave_up
        self.search_start_s: float | None = None
        self.search_end_s: float | None = None
        self._push_N = 0.0
        self._press_m = 0.0
        self._axis = np.array([0.0, 0.0, -1.0])
        self._plane = np.eye(3)[:, :2]
        self._depth0 = 0.0
        self._shift = np.zeros(3)
        self._turn = np.eye(3)
        self._lift_ticks = 0
        self._lifted_ticks = 0
        self.detector.reset()

    # -- the Controller protocol ----------------------------------------------------------------
    def reset(self, cell: Cell) -> np.ndarray:
        from segdmp.sim._execute import compliance_centre_in_tool

        centre = self._centre_given
        if centre is None:
            centre = compliance_centre_in_tool(cell.config.task)
        self.centre_in_tool_m = np.asarray(centre, dtype=np.float64)
        self.inner = ForceControlled(
            self.tracker, self.coupling, centre, self.cutoff_hz, self.guard
        )
        self._reset_state()
        return self.inner.reset(cell)

    def done(self) -> bool:
        if self.state == "gave_up":
            ticks = int(self.LIFT_S * CONTROL_HZ)
            return self._lifted_ticks >= ticks or self._lift_ticks >= 4 * ticks
        # a guarded wait that outlasts the guard's max_wait_s (a part that sticks again after
        # the search found the hole) ends the episode as it ends a guarded replay
        if self.inner is not None and self.inner.gave_up and self.state != "searching":
            return True
        return self.tracker.done()

    def scheduled_gripper(self) -> bool | None:
        return None if self.state == "gave_up" else self.tracker.scheduled_gripper()

    def episode_notes(self) -> dict:
        """What the search did: ``state`` (``tracking``: never stalled, ``searching``: still
        at it when the episode ended, ``found``, ``gave_up``), when it started and ended on the
        episode's clock (s), and its offset when it ended (m, rad); with a guard, also its
        notes (:meth:`segdmp.sim.ForceControlled.episode_notes`)."""
        notes = {
            "search": self.name,
            "state": self.state,
            "search_start_s": self.search_start_s,
            "search_end_s": self.search_end_s,
            "shift_m": [float(v) for v in self._shift],
            "tilt_rad": float(math.acos(max(-1.0, min(1.0, self._turn[2, 2])))),
        }
        if self.guard is not None and self.inner is not None:
            notes.update(self.inner.episode_notes())
        return notes

    def act(self, observation: Observation) -> Command:
        self.tracker.held = self.state in ("searching", "gave_up")
        command = self.inner.act(observation)
        axis = command.rotation[:, 2] if self.state == "tracking" else self._axis
        force_base = observation.rotation @ np.asarray(observation.force_N, dtype=np.float64)
        self._push_N += self._alpha * (-float(force_base @ axis) - self._push_N)
        depth = float(observation.position_m @ axis)
        t_s = observation.t_s

        if self.state == "tracking":
            active = self.coupling.active(self.tracker.trajectory_time_s)
            # the reference itself, not eq. 13's setpoint, which backs off as the push grows
            reference_depth = float(self.tracker.target_position_m @ axis)
            waiting = self.guard is not None and self.tracker.rate < InsertionGuard.WAITING_RATE
            if active and self.detector.update(t_s, self._push_N, depth, reference_depth, waiting):
                self._start(command, t_s, depth)
        elif self.state == "searching":
            # regulate the push: the held reference is deeper than the part
            self._press_m += (
                self.PRESS_GAIN_M_PER_NS * (self.press_force_N - self._push_N) / CONTROL_HZ
            )
            elapsed = t_s - self.search_start_s
            if depth - self._depth0 >= self.drop_m:
                self.state = "found"
                self.search_end_s = t_s
                self.tracker.held = False
            else:
                motion = self._motion(elapsed) if elapsed <= self.max_duration_s else None
                if motion is None:
                    self.state = "gave_up"
                    self.search_end_s = t_s
                else:
                    self._shift, self._turn = motion
        elif self.state == "found":
            # the part is in: let go of the push regulation over the filter's time scale
            self._press_m *= 1.0 - self._alpha
        else:
            # by the measured depth: the held reference is millimetres below the rim
            self._lift_ticks += 1
            if depth > self._depth0 - self.lift_m:
                self._press_m -= self.lift_m / (self.LIFT_S * CONTROL_HZ)
            else:
                self._lifted_ticks += 1
        if self.state == "tracking":
            return command
        return self._apply(command, self._press_m)

    # -- the search -----------------------------------------------------------------------------
    def _start(self, command: Command, t_s: float, depth: float) -> None:
        self.state = "searching"
        self.search_start_s = t_s
        self._axis = command.rotation[:, 2].copy()
        self._plane = command.rotation[:, :2].copy()
        self._depth0 = depth
        self._press_m = 0.0
        self.tracker.held = True

    def _motion(self, elapsed_s: float) -> tuple[np.ndarray, np.ndarray] | None:
        """The search's (base-frame shift m, turn about the compliance centre) at
        ``elapsed_s`` into it, or None when it is exhausted."""
        raise NotImplementedError

    def _apply(self, command: Command, press_m: float) -> Command:
        centre = command.rotation @ self.centre_in_tool_m
        turned = self._turn @ command.rotation
        position = (
            command.position_m + self._shift + press_m * self._axis + (centre - self._turn @ centre)
        )
        return dataclasses.replace(command, position_m=position, rotation=turned)


class SpiralSearch(_InsertionSearch):
    """Force-controlled insertion that searches along a spiral when the insertion stalls.

    Until a :class:`StallDetector` fires this is :class:`~segdmp.sim.ForceControlled` (eqs.
    13-14 around the tracker, compliance centre at the part's leading point). On a stall the
    reference is held; the push along the hole axis is regulated to ``press_force_N`` (an
    integral on the filtered push, on top of eq. 13) and the part is moved along an
    Archimedean spiral in the plane of the hole (:func:`spiral_offsets`),

    ``r = p theta / (2 pi)``, walked at ``v = speed_m_per_s`` along its arc
    (``dtheta / dt = v / sqrt(r^2 + (p / 2 pi)^2)``),

    until the part drops ``drop_m`` deeper than at the stall; the spiral's offset is kept and
    the reference resumes to the seat. Past ``max_radius_m`` or ``max_duration_s`` it gives up
    (lifts the part ``lift_m`` and ends the episode).

    Parameters
    ----------
    reference : ReferenceTrajectory
        With an insertion window.
    coupling, centre_in_tool_m, cutoff_hz
        As :func:`segdmp.sim.force_controlled`; the centre defaults to the task's
        :func:`segdmp.sim.compliance_centre_in_tool` (taken from the cell at ``reset``).
    pitch_m : float or None
        ``p``, m. None: 0.8 of the fit's capture width ``clearance_m + chamfer_m`` (0.36 mm
        for the USB plug, 0.56 mm for the pipe): a part whose tip comes within the chamfer of
        the bore slides in, and a pitch under the capture width leaves no gap between turns
        for the hole to hide in (the brief margin covers the force loop's drag on the path).
    speed_m_per_s : float
        ``v``, m/s (default 4 mm/s: the spiral out to a 1.5 mm error, ``pi r^2 / p`` = 20 mm
        of path at the USB pitch, takes about 5 s; a step is 32 um a tick, a tenth of the
        pitch).
    max_radius_m : float
        The search's reach, m (default 3 mm).
    detector, press_force_N, drop_m, max_duration_s, lift_m
        The stall detector; the push during the search (N, default 8 N); the depth progress
        that counts as found (m, default 1 mm, over the 0.3-0.5 mm chamfers and the part's
        springing back when it leaves the rim); the search's time limit (s, default 20 s);
        how far a search that gave up lifts the part (m, default 2 mm).
    guard : InsertionGuard or None
        Slows the reference's clock while the part pushes back (None: the path runs on its
        own clock, as the paper's does); a guarded wait without depth progress is a stall.
    """

    name = "spiral-search"

    def __init__(
        self,
        reference: ReferenceTrajectory,
        coupling: ForceCoupling | None = None,
        centre_in_tool_m=None,
        cutoff_hz: float | None = None,
        *,
        pitch_m: float | None = None,
        speed_m_per_s: float = 0.004,
        max_radius_m: float = 0.003,
        detector: StallDetector | None = None,
        press_force_N: float = 8.0,
        drop_m: float = 0.001,
        max_duration_s: float = 20.0,
        lift_m: float = 0.002,
        guard: InsertionGuard | None = None,
    ) -> None:
        super().__init__(
            reference,
            coupling,
            centre_in_tool_m,
            cutoff_hz,
            detector,
            press_force_N,
            drop_m,
            max_duration_s,
            lift_m,
            guard,
        )
        self.pitch_m = pitch_m
        self.speed_m_per_s = float(speed_m_per_s)
        self.max_radius_m = float(max_radius_m)
        # checked now, so a bad pitch fails at construction rather than in the episode
        if pitch_m is not None:
            spiral_offsets(pitch_m, speed_m_per_s, max_radius_m)
        self._pitch_used_m = None if pitch_m is None else float(pitch_m)
        self._waypoints = None

    def reset(self, cell: Cell) -> np.ndarray:
        q = super().reset(cell)
        pitch = self.pitch_m
        if pitch is None:
            piece = cell.piece
            pitch = 0.8 * (piece.clearance_m + piece.chamfer_m)
        self._pitch_used_m = float(pitch)
        self._waypoints = spiral_offsets(pitch, self.speed_m_per_s, self.max_radius_m)
        return q

    def episode_notes(self) -> dict:
        notes = super().episode_notes()
        notes["pitch_m"] = self._pitch_used_m
        return notes

    def _motion(self, elapsed_s: float):
        k = int(round(elapsed_s * CONTROL_HZ))
        if k >= len(self._waypoints):
            return None
        return self._plane @ self._waypoints[k], np.eye(3)


class TiltSearch(_InsertionSearch):
    """Force-controlled insertion that rocks the part about its tip when the insertion stalls.

    As :class:`SpiralSearch` (stall detection, held reference, push regulated to
    ``press_force_N``, drop, resume, give up), but the search turns the part about the two
    horizontal axes through the compliance centre, ``u`` and ``w`` (the tool's x and y at the
    stall), a cone of decaying amplitude: the turn is ``exp(a_x u + a_y w)`` with

    ``a_x(t) = A(t) sin(2 pi f t)``, ``a_y(t) = A(t) cos(2 pi f t)``,
    ``A(t) = A0 min(f t, 1) exp(-t / tau)``

    (the amplitude ramps in over the first period, so the turn starts from zero). It gives up
    when ``A`` has decayed below ``min_fraction A0`` or after ``max_duration_s``. It is meant
    for a part that meets the bore tilted, one edge on the rim: rocked, the edge comes off the
    rim onto the chamfer. The turn is kept as it was at the drop while the reference resumes.
    Rocking does not bridge a lateral error of a millimetre or more (the spiral does).

    Parameters
    ----------
    reference, coupling, centre_in_tool_m, cutoff_hz, detector, press_force_N, drop_m,
    max_duration_s, lift_m, guard
        As :class:`SpiralSearch`.
    amplitude_rad : float
        ``A0``, rad (default 2 degrees: turned about the centre of the USB plug's 12 mm face,
        its ends rise and fall 6 mm sin 2 deg = 0.2 mm, less than the 0.3 mm chamfer).
    frequency_hz : float
        ``f``, Hz (default 1 Hz, under the wrench filter's 2 Hz cutoff, so eq. 14 sees the
        torques the rocking raises with little lag).
    decay_s : float
        ``tau``, s (default 4 s).
    min_fraction : float
        Give up when ``A < min_fraction A0`` (default 0.1: after about 9 s).
    """

    name = "tilt-search"

    def __init__(
        self,
        reference: ReferenceTrajectory,
        coupling: ForceCoupling | None = None,
        centre_in_tool_m=None,
        cutoff_hz: float | None = None,
        *,
        amplitude_rad: float = math.radians(2.0),
        frequency_hz: float = 1.0,
        decay_s: float = 4.0,
        min_fraction: float = 0.1,
        detector: StallDetector | None = None,
        press_force_N: float = 8.0,
        drop_m: float = 0.001,
        max_duration_s: float = 20.0,
        lift_m: float = 0.002,
        guard: InsertionGuard | None = None,
    ) -> None:
        super().__init__(
            reference,
            coupling,
            centre_in_tool_m,
            cutoff_hz,
            detector,
            press_force_N,
            drop_m,
            max_duration_s,
            lift_m,
            guard,
        )
        for label, value in (
            ("amplitude_rad", amplitude_rad),
            ("frequency_hz", frequency_hz),
            ("decay_s", decay_s),
        ):
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"{self.name}: {label} must be finite and > 0, got {value}")
        if not 0.0 < min_fraction < 1.0:
            raise ValueError(f"{self.name}: min_fraction must be in (0, 1), got {min_fraction}")
        if amplitude_rad > math.radians(10.0):
            raise ValueError(f"{self.name}: amplitude_rad over 10 degrees, got {amplitude_rad}")
        self.amplitude_rad = float(amplitude_rad)
        self.frequency_hz = float(frequency_hz)
        self.decay_s = float(decay_s)
        self.min_fraction = float(min_fraction)

    def tilt_angles_rad(self, elapsed_s: float) -> tuple[float, float, float]:
        """``(a_x, a_y, A)`` at ``elapsed_s`` into the search, rad."""
        t = max(float(elapsed_s), 0.0)
        amplitude = (
            self.amplitude_rad * min(self.frequency_hz * t, 1.0) * math.exp(-t / self.decay_s)
        )
        phase = 2.0 * math.pi * self.frequency_hz * t
        return amplitude * math.sin(phase), amplitude * math.cos(phase), amplitude

    def _motion(self, elapsed_s: float):
        a_x, a_y, amplitude = self.tilt_angles_rad(elapsed_s)
        ramped = self.frequency_hz * elapsed_s >= 1.0
        if ramped and amplitude < self.min_fraction * self.amplitude_rad:
            return None
        axis = self._plane @ np.array([a_x, a_y])
        return np.zeros(3), quaternion.to_matrix(quaternion.exp(axis))


def spiral_search(reference: ReferenceTrajectory, **options) -> SpiralSearch | TrajectoryTracker:
    """Force control in the insertion, a spiral search for the hole when it stalls.

    The factory of :class:`SpiralSearch` (``segdmp replay --controller spiral-search``);
    ``options`` go to its constructor, e.g. ``functools.partial(sim.spiral_search,
    pitch_m=3e-4)``. A reference without an insertion is tracked by position throughout, as
    :func:`segdmp.sim.force_controlled` does."""
    if reference.insertion_window_s is None:
        return TrajectoryTracker(reference)
    return SpiralSearch(reference, **options)


def tilt_search(reference: ReferenceTrajectory, **options) -> TiltSearch | TrajectoryTracker:
    """Force control in the insertion, rocking the part about its tip when it stalls.

    The factory of :class:`TiltSearch` (``segdmp replay --controller tilt-search``), as
    :func:`spiral_search`."""
    if reference.insertion_window_s is None:
        return TrajectoryTracker(reference)
    return TiltSearch(reference, **options)


def guarded_spiral_search(reference: ReferenceTrajectory, **options):
    """:func:`spiral_search` with an :class:`~segdmp.sim.InsertionGuard` (default settings
    unless ``guard=`` is given): the path waits for a part that pushes back, and a wait without
    progress counts as the stall (``segdmp replay --controller guarded-spiral-search``)."""
    options.setdefault("guard", InsertionGuard())
    return spiral_search(reference, **options)


def guarded_tilt_search(reference: ReferenceTrajectory, **options):
    """:func:`tilt_search` with an :class:`~segdmp.sim.InsertionGuard`, as
    :func:`guarded_spiral_search` (``--controller guarded-tilt-search``)."""
    options.setdefault("guard", InsertionGuard())
    return tilt_search(reference, **options)


register_controller("spiral-search", spiral_search)
register_controller("tilt-search", tilt_search)
register_controller("guarded-spiral-search", guarded_spiral_search)
register_controller("guarded-tilt-search", guarded_tilt_search)
