"""Running a pose trajectory in the cell (a DMP rollout or a recorded path), with gripper events
and the paper's optional force P-controller (eqs. 13-14); replaying a demonstration."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

from segdmp.data import Demonstration
from segdmp.dmp import ForceCoupling
from segdmp.segment import GripperEvent, gripper_events
from segdmp.sim._cell import Cell
from segdmp.sim._config import EXECUTION_GAINS, CellConfig
from segdmp.sim._controllers import (
    SETTLE_S,
    ControllerFactory,
    ForceControlled,
    ReferenceTrajectory,
    TrajectoryTracker,
    controller_factory,
)
from segdmp.sim._episode import run_episode
from segdmp.sim._grasp import GraspModel
from segdmp.sim._monitors import OutcomeMonitor
from segdmp.sim._outcome import ExecutionOutcome
from segdmp.sim._sensor import SensorModel

__all__ = ["execute", "replay", "gripper_events_of"]

_EXTRA_TIME_S = 60.0
"""A controller may take this much longer than its reference trajectory before it is stopped."""


def execute(
    trajectory,
    gripper_events: Sequence[GripperEvent | tuple[float, str]] = (),
    task: str | None = None,
    goal_offset_m=(0.0, 0.0, 0.0),
    goal_yaw_rad: float = 0.0,
    force_control: ForceCoupling | None = None,
    physics_hz: int = 500,
    sensor: SensorModel | None = None,
    grasp: GraspModel | None = None,
    seed: int = 0,
    settle_s: float = SETTLE_S,
    config: CellConfig | None = None,
    controller: str | ControllerFactory = "track",
) -> ExecutionOutcome:
    """Run a TCP pose trajectory in a fresh cell and judge the result.

    Parameters
    ----------
    trajectory : (t_s, positions_m, quaternions_wxyz), Demonstration or rollout object
        TCP poses in the base frame; resampled to 125 Hz when needed. The robot starts at rest
        at the first pose.
    gripper_events : sequence of GripperEvent or (time_s, "close" | "open") pairs
        On the trajectory's clock.
    task : str
        One of :data:`segdmp.sim.TASKS`; places the part and the goal fixture.
    goal_offset_m, goal_yaw_rad
        Where the goal fixture is (the trajectory is not changed: a shifted goal tests a
        primitive's generalization).
    force_control : segdmp.dmp.ForceCoupling, optional
        The paper's force P-controller (eqs. 13-14, :class:`~segdmp.sim.ForceControlled`), on
        the 20 Hz low-passed wrench, while ``force_control.active(t)`` on the trajectory's
        clock; None runs pure position control.
    physics_hz, sensor, grasp, seed
        See :class:`CellConfig`; the arm runs with :data:`EXECUTION_GAINS`.
    settle_s : float
        Time the last pose is held after the trajectory ends, before judging.
    config : CellConfig, optional
        The whole cell instead of ``task``, ``goal_offset_m``, ``goal_yaw_rad``,
        ``physics_hz``, ``sensor``, ``grasp`` and ``seed``, used as given (its gains too).
    controller : str or callable
        A name of :data:`segdmp.sim.CONTROLLERS` (default ``"track"``, stiff tracking) or a
        factory ``f(ReferenceTrajectory) -> Controller``. It may take up to 60 s longer than the
        trajectory.

    Returns
    -------
    ExecutionOutcome
        Success or the failure, peak contact force, the insertion path, and the recording.
    """
    reference = ReferenceTrajectory.of(trajectory, gripper_events, settle_s)
    if config is None:
        if task is None:
            raise ValueError("execute needs a task (or a config)")
        config = CellConfig(
            task,
            goal_offset_m=goal_offset_m,
            goal_yaw_rad=goal_yaw_rad,
            physics_hz=physics_hz,
            sensor=sensor if sensor is not None else SensorModel(),
            grasp=grasp if grasp is not None else GraspModel(),
            gains=EXECUTION_GAINS,
            seed=seed,
        )
    elif not isinstance(config, CellConfig):
        raise TypeError(f"config must be a CellConfig, got {type(config).__name__}")
    elif task is not None and task != config.task:
        raise ValueError(f"task {task!r} differs from config.task {config.task!r}")
    factory = controller_factory(controller) if isinstance(controller, str) else controller
    if not callable(factory):
        raise TypeError(f"controller must be a registered name or a factory, got {controller!r}")
    if force_control is not None:
        if factory is not TrajectoryTracker:
            raise ValueError("force_control wraps the 'track' controller only")
        made = ForceControlled(TrajectoryTracker(reference), force_control)
    else:
        made = factory(reference)
    name = controller if isinstance(controller, str) else getattr(factory, "__name__", "custom")
    metadata = {
        "task": config.task,
        "source": "segdmp.sim.execute",
        "goal_offset_m": list(config.goal_offset_m),
        "goal_yaw_rad": config.goal_yaw_rad,
        "controller": name,
        "force_control": None
        if force_control is None
        else (
            dataclasses.asdict(force_control)
            if dataclasses.is_dataclass(force_control)
            else repr(force_control)
        ),
    }
    cell = Cell(config)
    try:
        metadata["scene"] = cell.scene
        return run_episode(
            cell,
            made,
            [OutcomeMonitor(protective_stop=True)],
            metadata=metadata,
            max_duration_s=reference.duration_s + reference.settle_s + _EXTRA_TIME_S,
        )
    finally:
        cell.close()


def gripper_events_of(demo: Demonstration) -> list[GripperEvent]:
    """The button presses of a demonstration (:func:`segdmp.segment.gripper_events`), none
    when it has no ``gripper_command``."""
    return [] if demo.gripper_command is None else gripper_events(demo)


def replay(
    demo: Demonstration,
    goal_offset_m=None,
    goal_yaw_rad: float | None = None,
    force_control: ForceCoupling | None = None,
    *,
    physics_hz: int | None = None,
    sensor: SensorModel | None = None,
    grasp: GraspModel | None = None,
    seed: int = 0,
    settle_s: float = SETTLE_S,
    config: CellConfig | None = None,
    controller: str | ControllerFactory = "track",
) -> ExecutionOutcome:
    """Replay a demonstration's recorded TCP path and gripper events (built on :func:`execute`).

    The cell is the one the demonstration was made in (:meth:`CellConfig.from_metadata`: task,
    goal, physics rate, sensor and grasp models) with the stiff :data:`EXECUTION_GAINS` and
    sensor noise seeded by ``seed``; any argument given here replaces the recorded value
    (``goal_offset_m`` e.g. the recorded offset plus 1 mm sideways). ``config`` replaces the
    whole cell.
    """
    if config is None:
        try:
            config = CellConfig.from_metadata(demo.metadata)
        except ValueError as err:
            raise ValueError(f"{demo.source}: metadata: {err}") from err
        changes = {"gains": EXECUTION_GAINS, "seed": seed}
        for key, value in (
            ("goal_offset_m", goal_offset_m),
            ("goal_yaw_rad", goal_yaw_rad),
            ("physics_hz", physics_hz),
            ("sensor", sensor),
            ("grasp", grasp),
        ):
            if value is not None:
                changes[key] = value
        config = config.replace(**changes)
    return execute(
        demo,
        gripper_events_of(demo),
        force_control=force_control,
        settle_s=settle_s,
        config=config,
        controller=controller,
    )
