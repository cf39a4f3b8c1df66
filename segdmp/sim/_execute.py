"""Running a pose trajectory in the cell (a DMP rollout or a recorded path), with gripper events
and the paper's optional force P-controller (eqs. 13-14)."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from segdmp.data import Demonstration, Phase
from segdmp.dmp import ForceCoupling
from segdmp.sim import _quat, _robot
from segdmp.sim._cell import CONTROL_HZ, Cell, GraspModel
from segdmp.sim._outcome import (
    PART_FORCE_LIMIT_N,
    ROBOT_CONTACT_LIMIT_N,
    ExecutionOutcome,
    classify,
)
from segdmp.sim._recorder import Recorder
from segdmp.sim._sensor import SensorModel

SETTLE_S = 0.5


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
    if np.max(np.abs(pos)) > 2.0:
        raise ValueError(
            f"trajectory positions_m reach {np.max(np.abs(pos)):.1f}: metres expected (mm given?)"
        )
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


def _validate_events(events) -> list[tuple[float, bool]]:
    parsed = []
    for item in events:
        try:
            time_s, action = item
        except (TypeError, ValueError) as err:
            raise ValueError(f"gripper event {item!r} must be (time_s, 'close'|'open')") from err
        if action not in ("close", "open"):
            raise ValueError(f"gripper event action must be 'close' or 'open', got {action!r}")
        if not np.isfinite(time_s):
            raise ValueError(f"gripper event time {time_s!r} is not finite")
        parsed.append((float(time_s), action == "close"))
    times = [e[0] for e in parsed]
    if times != sorted(times):
        raise ValueError(f"gripper events must be sorted by time, got {times}")
    return parsed


def execute(
    trajectory,
    gripper_events: Sequence[tuple[float, str]],
    task: str,
    goal_offset_m=(0.0, 0.0, 0.0),
    goal_yaw_rad: float = 0.0,
    force_control: ForceCoupling | None = None,
    physics_hz: int = 500,
    sensor: SensorModel | None = None,
    grasp: GraspModel | None = None,
    seed: int = 0,
    settle_s: float = SETTLE_S,
) -> ExecutionOutcome:
    """Run a TCP pose trajectory in a fresh cell and judge the result.

    Parameters
    ----------
    trajectory : (t_s, positions_m, quaternions_wxyz), Demonstration or rollout object
        TCP poses in the base frame; resampled to 125 Hz when needed. The robot starts at rest
        at the first pose.
    gripper_events : sequence of (time_s, "close" | "open")
        On the trajectory's clock.
    task : str
        One of :data:`segdmp.sim.TASKS`; places the part and the goal fixture.
    goal_offset_m, goal_yaw_rad
        Where the goal fixture is (the trajectory is not changed: a shifted goal tests a
        primitive's generalization).
    force_control : segdmp.dmp.ForceCoupling, optional
        The paper's force P-controller (eqs. 13-14), on the 20 Hz low-passed wrench, while
        ``force_control.active(t)`` on the trajectory's clock; None runs pure position control.
        Its gains must keep ``K_F`` x 4.5 kN/m and ``K_M`` x 2000 N m/rad below ~0.5 or the
        set-point loop oscillates in contact.
    settle_s : float
        Time the last pose is held after the trajectory ends, before judging.

    Returns
    -------
    ExecutionOutcome
        Success or the failure, peak contact force, the insertion path, and the recording.
    """
    t, pos, quat = _resample(*_as_pose_trajectory(trajectory))
    events = _validate_events(gripper_events)
    cell = Cell(
        task,
        goal_offset_m,
        goal_yaw_rad,
        physics_hz,
        sensor,
        grasp,
        seed=int(seed),
        execution_gains=True,
    )
    try:
        return _run(cell, t, pos, quat, events, force_control, settle_s)
    finally:
        cell.close()


def _run(cell: Cell, t, pos, quat, events, force_control, settle_s) -> ExecutionOutcome:
    rotations = [_quat.to_matrix(q) for q in quat]
    q_cmd = _robot.solve_ik(pos[0], rotations[0], cell.q_home, iterations=100)
    cell.reset_arm(q_cmd)
    for _ in range(int(0.2 * CONTROL_HZ)):  # settle at the start pose
        cell.step(q_cmd)
    cell.tick = 0
    cell.time_s = 0.0
    recorder = Recorder()
    n_settle = int(round(settle_s * CONTROL_HZ))
    n = len(t) + n_settle
    event_index = 0
    peak_force, path, collided = 0.0, [], False
    filtered = np.zeros(6)
    alpha = 1.0 - np.exp(-2.0 * np.pi * 20.0 / CONTROL_HZ)
    entrance_seen = False
    for k in range(n):
        i = min(k, len(t) - 1)
        t_k = t[0] + k / CONTROL_HZ
        while event_index < len(events) and events[event_index][0] <= t_k + 1e-9:
            cell.command_gripper(events[event_index][1])
            event_index += 1
        q, qd = cell.joint_state()
        p, r, jac = _robot.forward_kinematics(q)
        twist = jac @ qd
        wrench = cell.read_wrench(r)
        target_p, target_r = pos[i], rotations[i]
        if force_control is not None and force_control.active(t_k):
            # eqs. 13-14 with the measured orientation r, applied to the target pose
            filtered += alpha * (wrench - filtered)
            shift, turn = force_control.offset(_quat.from_matrix(r), filtered[:3], filtered[3:])
            target_p = target_p + shift
            target_r = _quat.to_matrix(turn) @ target_r
        contact = cell.contact_force_N(cell.part, cell.fixture)
        peak_force = max(peak_force, contact)
        rel, _ = cell.part_in_fixture()
        if contact > 0 or (
            cell.piece.insertion and abs(rel[0]) < 0.01 and abs(rel[1]) < 0.01 and rel[2] < 0.005
        ):
            entrance_seen = True
        if entrance_seen:
            path.append(rel)
        collided = collided or cell.robot_contact_force_N() > ROBOT_CONTACT_LIMIT_N
        # a protective stop on excessive part force: judged by where the part is (rim, jam)
        stopped = collided or contact > PART_FORCE_LIMIT_N
        recorder.add(
            cell.time_s,
            p,
            r,
            twist,
            wrench,
            cell.gripper_closed,
            cell.gripper_width_m(),
            Phase.OTHER,
            np.zeros(3),
            q,
        )
        if stopped:
            break  # protective stop
        q_cmd = _robot.solve_ik_from_state(target_p, target_r, q_cmd, q, p, r, jac)
        cell.step(q_cmd)
    metadata = {
        "task": cell.piece.name,
        "source": "segdmp.sim.execute",
        "goal_offset_m": [float(v) for v in cell.goal_offset_m],
        "goal_yaw_rad": float(cell.goal_yaw_rad),
        "scene": cell.scene,
        "force_control": None
        if force_control is None
        else (
            dataclasses.asdict(force_control)
            if dataclasses.is_dataclass(force_control)
            else repr(force_control)
        ),
    }
    recording = recorder.demonstration([], metadata) if len(recorder) >= 2 else None
    return classify(cell, collided, peak_force, path, cell.time_s, recording)


def gripper_events_of(demo: Demonstration) -> list[tuple[float, str]]:
    """The button presses of a demonstration: (time_s, "close"|"open") at each change of
    ``gripper_command``."""
    if demo.gripper_command is None:
        return []
    command = demo.gripper_command.astype(np.int64)
    changes = np.flatnonzero(np.diff(command)) + 1
    return [(float(demo.t_s[k]), "close" if command[k] else "open") for k in changes]


def replay(
    demo: Demonstration,
    goal_offset_m=None,
    goal_yaw_rad: float | None = None,
    force_control: ForceCoupling | None = None,
    **kwargs,
) -> ExecutionOutcome:
    """Replay a demonstration's recorded TCP path and gripper events (built on :func:`execute`).

    The task and goal come from ``demo.metadata`` unless overridden; ``goal_offset_m`` given
    here replaces the recorded one (e.g. the recorded offset plus 1 mm sideways).
    """
    meta = demo.metadata
    if "task" not in meta:
        raise ValueError(f"{demo.source}: metadata has no 'task'; cannot set up the cell")
    offset = meta.get("goal_offset_m", [0.0, 0.0, 0.0]) if goal_offset_m is None else goal_offset_m
    yaw = meta.get("goal_yaw_rad", 0.0) if goal_yaw_rad is None else goal_yaw_rad
    kwargs.setdefault("physics_hz", int(meta.get("physics_hz", 500)))
    return execute(
        demo,
        gripper_events_of(demo),
        task=meta["task"],
        goal_offset_m=offset,
        goal_yaw_rad=yaw,
        force_control=force_control,
        **kwargs,
    )
