"""One episode loop for the cell: observe, command, record, solve IK, step, classify.

Every 125 Hz tick of an episode:

1. ``controller.done()``: the episode ends when the controller says so (or at
   ``max_duration_s``). A controller with a ``scheduled_gripper()`` method (the trajectory
   tracker: its events are on a clock) presses the gripper button here, before the tick is
   sensed.
2. Observe: joint angles and velocities, the TCP pose, its twist ``J qdot`` and the Jacobian
   (forward kinematics), one sample of the wrist F/T sensor.
3. ``controller.act(observation)`` returns a :class:`Command`: a TCP pose target, optionally a
   gripper button state, a hand wrench on the tool and the task phase it is in.
4. The gripper command is applied; every monitor observes the tick (ground truth the controller
   does not see); the tick is recorded; a monitor may stop the episode (a protective stop).
5. Damped-least-squares IK from the measured state gives the joint target; the cell steps,
   applying the hand wrench on every physics step.

At the end the outcome is judged (:func:`segdmp.sim._outcome.classify`) from the cell's final
state and the :class:`~segdmp.sim.OutcomeMonitor`'s books, and the recording becomes a
:class:`segdmp.data.Demonstration` with the labels of a :class:`~segdmp.sim.GroundTruthLabels`
monitor when there is one.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np

from segdmp.data import Phase
from segdmp.sim import _robot
from segdmp.sim._cell import Cell
from segdmp.sim._outcome import ExecutionOutcome, classify
from segdmp.sim._recorder import Recorder
from segdmp.sim._robot import CONTROL_HZ

__all__ = ["Observation", "Command", "Controller", "Monitor", "run_episode"]

DEFAULT_MAX_DURATION_S = 600.0


@dataclasses.dataclass(frozen=True)
class Observation:
    """What the robot senses at one control tick (base frame unless said otherwise).

    Attributes
    ----------
    t_s : float
        The cell's clock (0 at the first tick of the episode), s.
    tick : int
        Ticks since the start of the episode.
    q_rad, qd_rad : (6,) arrays
        Joint angles (rad) and velocities (rad/s).
    position_m : (3,) array
        TCP position, m.
    rotation : (3, 3) array
        TCP orientation (columns: the tool axes).
    jacobian : (6, 6) array
        Geometric Jacobian at ``q_rad``, linear rows first.
    twist : (6,) array
        ``J qdot``: TCP linear (m/s) and angular (rad/s) velocity.
    wrench : (6,) array
        The wrist F/T sample ``[Fx, Fy, Fz, Tx, Ty, Tz]`` (N, N m), tool frame, gravity of the
        tool and a held part removed.
    gripper_closed : bool
        The gripper button's state before this tick's command.
    """

    t_s: float
    tick: int
    q_rad: np.ndarray
    qd_rad: np.ndarray
    position_m: np.ndarray
    rotation: np.ndarray
    jacobian: np.ndarray
    twist: np.ndarray
    wrench: np.ndarray
    gripper_closed: bool

    @property
    def force_N(self) -> np.ndarray:
        return self.wrench[:3]

    @property
    def torque_Nm(self) -> np.ndarray:
        return self.wrench[3:]


@dataclasses.dataclass(frozen=True)
class Command:
    """What a controller wants at one tick.

    Attributes
    ----------
    position_m : (3,) array
        TCP position target, base frame, m.
    rotation : (3, 3) array
        TCP orientation target (``segdmp.quaternion.to_matrix`` of a ``[w, x, y, z]``).
    gripper_closed : bool or None
        Press the gripper button closed (True) or open (False); None leaves it.
    hand_force_N, hand_point_m, hand_torque_Nm : (3,) arrays or None
        A hand's wrench on the tool: a force (N) at a point (m) and a torque (N m), base frame,
        applied on every physics step of the tick (kinesthetic teaching). The force is recorded
        as ``human_force_N``.
    phase : Phase or None
        The task phase the controller is in, for ground-truth labelling.
    """

    position_m: np.ndarray
    rotation: np.ndarray
    gripper_closed: bool | None = None
    hand_force_N: np.ndarray | None = None
    hand_point_m: np.ndarray | None = None
    hand_torque_Nm: np.ndarray | None = None
    phase: Phase | None = None


@runtime_checkable
class Controller(Protocol):
    """Turns observations into commands, one 125 Hz tick at a time.

    ``reset(cell)`` is called once before the first tick; it may move the arm to its start
    (e.g. ``cell.reset_arm(q)`` and a few ``cell.step(q)`` to settle) and returns the joint
    angles the first IK step starts from, or None for the measured ones. ``done()`` is called at
    the start of every tick: True ends the episode. ``act(observation)`` is called once per
    tick after it and returns a :class:`Command`, whose gripper press takes effect after the
    tick was sensed. Optionally, ``scheduled_gripper()`` (called right after ``done()``) returns
    a press due at the start of the tick, before it is sensed (True close, False open, None
    none), for presses on a schedule, and ``episode_notes()`` a JSON-friendly dict (or None) the
    loop stores as the recording's ``metadata["controller_notes"]``.
    """

    def reset(self, cell: Cell) -> np.ndarray | None: ...

    def done(self) -> bool: ...

    def act(self, observation: Observation) -> Command: ...


@runtime_checkable
class Monitor(Protocol):
    """Watches the ground truth of every tick (what no controller sees).

    ``reset(cell)`` before the first tick; ``observe(cell, observation, command, index)`` every
    tick after the gripper command, before the tick is recorded as sample ``index``;
    ``stop_requested`` ends the episode after this tick's sample.
    """

    def reset(self, cell: Cell) -> None: ...

    def observe(
        self, cell: Cell, observation: Observation, command: Command, index: int
    ) -> None: ...

    @property
    def stop_requested(self) -> bool: ...


_NO_HAND = np.zeros(3)


def observe(cell: Cell, tick: int, gripper_closed: bool) -> Observation:
    """The robot's senses now: joint state, forward kinematics, one F/T sample."""
    q, qd = cell.joint_state()
    p, r, jac = _robot.forward_kinematics(q)
    twist = jac @ qd
    wrench = cell.read_wrench(r)
    return Observation(cell.time_s, tick, q, qd, p, r, jac, twist, wrench, gripper_closed)


def run_episode(
    cell: Cell,
    controller: Controller,
    monitors: Sequence[Monitor] = (),
    *,
    metadata: dict[str, Any] | None = None,
    max_duration_s: float | None = DEFAULT_MAX_DURATION_S,
    progress: str | None = None,
) -> ExecutionOutcome:
    """Run ``controller`` in ``cell`` until it is done; judge and return the outcome.

    Parameters
    ----------
    cell : Cell
        A freshly built cell (its clock is reset after ``controller.reset``).
    controller : Controller
    monitors : sequence of Monitor
        Must hold one :class:`~segdmp.sim.OutcomeMonitor` (its books decide the outcome); a
        :class:`~segdmp.sim.GroundTruthLabels` adds phase and insertion labels.
    metadata : dict, optional
        The recording's metadata; ``"cell"`` (the cell's :class:`CellConfig`) is added.
    max_duration_s : float or None
        End the episode after this much simulated time (None: only when the controller is
        done).
    progress : str, optional
        Show a tqdm bar of simulated seconds with this description.

    Returns
    -------
    ExecutionOutcome
        With ``recording`` the 125 Hz Demonstration of the episode (None when it has fewer than
        two samples).
    """
    from segdmp.sim._monitors import GroundTruthLabels, OutcomeMonitor

    books = [m for m in monitors if isinstance(m, OutcomeMonitor)]
    if len(books) != 1:
        raise ValueError(f"run_episode needs exactly one OutcomeMonitor, got {len(books)}")
    labels = [m for m in monitors if isinstance(m, GroundTruthLabels)]
    if max_duration_s is not None and not max_duration_s > 0:
        raise ValueError(f"max_duration_s must be > 0 or None, got {max_duration_s}")
    max_ticks = None if max_duration_s is None else int(round(max_duration_s * CONTROL_HZ))

    q_cmd = controller.reset(cell)
    cell.reset_clock()
    if q_cmd is None:
        q_cmd, _ = cell.joint_state()
    for monitor in monitors:
        monitor.reset(cell)
    recorder = Recorder()
    bar = None
    if progress is not None:
        from tqdm.auto import tqdm

        bar = tqdm(desc=progress, unit="sim s", total=None)
    try:
        tick = 0
        scheduled = getattr(controller, "scheduled_gripper", None)
        while not controller.done() and (max_ticks is None or tick < max_ticks):
            if scheduled is not None:
                press = scheduled()
                if press is not None and press != cell.gripper_closed:
                    cell.command_gripper(press)
            obs = observe(cell, tick, cell.gripper_closed)
            command = controller.act(obs)
            if command.gripper_closed is not None and command.gripper_closed != cell.gripper_closed:
                cell.command_gripper(command.gripper_closed)
            index = len(recorder)
            for monitor in monitors:
                monitor.observe(cell, obs, command, index)
            recorder.add(
                cell.time_s,
                obs.position_m,
                obs.rotation,
                obs.twist,
                obs.wrench,
                cell.gripper_closed,
                cell.gripper_width_m(),
                _NO_HAND if command.hand_force_N is None else command.hand_force_N,
                obs.q_rad,
            )
            if any(monitor.stop_requested for monitor in monitors):
                break
            q_cmd = _robot.solve_ik_from_state(
                command.position_m,
                command.rotation,
                q_cmd,
                obs.q_rad,
                obs.position_m,
                obs.rotation,
                obs.jacobian,
            )
            cell.step(q_cmd, command.hand_force_N, command.hand_point_m, command.hand_torque_Nm)
            tick += 1
            if bar is not None and cell.tick % int(CONTROL_HZ) == 0:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    meta = dict(metadata or {})
    meta["cell"] = cell.config.to_dict()
    draws = cell.sensor_draws()
    if draws is not None:
        meta["sensor_draws"] = draws
    # a controller may say what it did (a search: whether it found the hole or gave up)
    notes = getattr(controller, "episode_notes", None)
    notes = notes() if callable(notes) else None
    if notes is not None:
        meta["controller_notes"] = notes
    recording = None
    if len(recorder) >= 2:
        phase, intervals = (None, ()) if not labels else labels[0].labels(len(recorder))
        recording = recorder.demonstration(meta, phase=phase, insertion_intervals=intervals)
    (book,) = books
    return classify(
        cell,
        book.collided,
        book.peak_force_N,
        book.path_m,
        cell.time_s,
        recording,
        force_limit=book.force_limit,
    )
