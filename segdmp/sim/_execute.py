"""Running a pose trajectory in the cell (a DMP rollout or a recorded path), with gripper events
and the paper's force P-controller (eqs. 13-14) in the insertion; replaying a demonstration.

Execution is the paper's: the insertion is run under force control, every other phase by
position (``force_control=True``, the default of :func:`execute`, :func:`replay`, the pipeline
and the experiments); ``force_control=False`` gives the stiff replay to compare with. A replay
follows a recorded path with that controller, an insertion guard and a spiral search
(:data:`REPLAY_CONTROLLER`), because a recorded path carries the demonstrator's own plunges.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from segdmp.data import Demonstration
from segdmp.dmp import ForceCoupling
from segdmp.segment import GripperEvent, gripper_events
from segdmp.sim._cell import TOOL_DOWN, Cell
from segdmp.sim._config import EXECUTION_GAINS, CellConfig
from segdmp.sim._controllers import (
    SETTLE_S,
    ControllerFactory,
    ForceControlled,
    ReferenceTrajectory,
    TrajectoryTracker,
    controller_factory,
    force_controlled,
    guarded_force_control,
)
from segdmp.sim._episode import run_episode
from segdmp.sim._grasp import GraspModel
from segdmp.sim._monitors import OutcomeMonitor
from segdmp.sim._outcome import ExecutionOutcome
from segdmp.sim._search import _InsertionSearch
from segdmp.sim._sensor import SensorModel
from segdmp.sim._workpieces import workpiece

__all__ = [
    "REPLAY_CONTROLLER",
    "execute",
    "replay",
    "gripper_events_of",
    "insertion_window_of",
    "compliance_centre_in_tool",
]

REPLAY_CONTROLLER = "guarded-spiral-search"
"""The controller :func:`replay` and ``segdmp replay`` follow a recorded path with under force
control: eqs. 13-14 in the insertion, an :class:`~segdmp.sim.InsertionGuard` that stops the
path's clock while the part pushes back, and a spiral search when that wait makes no progress
(:func:`~segdmp.sim.guarded_spiral_search`).

Why not eqs. 13-14 alone (``controller="force-control"``): a demonstrator whose part stuck on the
rim pushed it in hard and then followed it down when it gave way, and the recording keeps that
plunge; a replay whose part has not given way yet follows it into the rim. Over the 100
demonstrations of ``bench/replay_success.py`` (seeds 0-19 of each insertion task, the kit's
cell) eqs. 13-14 alone seat 93 (the largest peak 124 N, every failure a force-limit stop of a
USB teaching pressed to 117 N), with the guard 98 (largest peak 29 N) and with the guard and
the spiral 100 (largest peak 28 N, median 9.5 N). The experiments run the paper's controller
and name the guarded ones as methods of their own."""

_EXTRA_TIME_S = 60.0
"""A controller may take this much longer than its reference trajectory before it is stopped."""


def execute(
    trajectory,
    gripper_events: Sequence[GripperEvent | tuple[float, str]] = (),
    task: str | None = None,
    goal_offset_m=(0.0, 0.0, 0.0),
    goal_yaw_rad: float = 0.0,
    force_control: bool | ForceCoupling | None = True,
    physics_hz: int = 500,
    sensor: SensorModel | None = None,
    grasp: GraspModel | None = None,
    seed: int = 0,
    settle_s: float = SETTLE_S,
    config: CellConfig | None = None,
    controller: str | ControllerFactory = "track",
    insertion_window_s: tuple[float, float] | None = None,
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
    force_control : bool or segdmp.dmp.ForceCoupling
        True (default): the tracker runs the paper's force P-controller (eqs. 13-14,
        :class:`~segdmp.sim.ForceControlled`, default gains, compliance centre at the part's
        leading point, :func:`compliance_centre_in_tool`) during ``insertion_window_s`` (from
        0.25 s before it) and by position elsewhere (everywhere when there is no window). A
        :class:`~segdmp.dmp.ForceCoupling` is used as given (its own ``start_s``/``end_s``
        window). False or None: stiff position control throughout. Force control wraps the
        built-in tracker: with another ``controller``, True runs that controller as it is and
        a ForceCoupling is refused.
    physics_hz, sensor, grasp, seed
        See :class:`CellConfig`; the arm runs with :data:`EXECUTION_GAINS`.
    settle_s : float
        Time the last pose is held after the trajectory ends, before judging.
    config : CellConfig, optional
        The whole cell instead of ``task``, ``goal_offset_m``, ``goal_yaw_rad``,
        ``physics_hz``, ``sensor``, ``grasp`` and ``seed``, used as given (its gains too).
    controller : str or callable
        A name of :data:`segdmp.sim.CONTROLLERS` (default ``"track"``, the tracker) or a
        factory ``f(ReferenceTrajectory) -> Controller``. It may take up to 60 s longer than the
        trajectory.
    insertion_window_s : (start_s, end_s), optional
        The insertion on the trajectory's clock (a demonstration's labelled insertion, a
        primitive's insertion phase): where ``force_control=True`` acts.

    Returns
    -------
    ExecutionOutcome
        Success or the failure, peak contact force, the insertion path, and the recording.
    """
    reference = ReferenceTrajectory.of(trajectory, gripper_events, settle_s, insertion_window_s)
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
    name = controller if isinstance(controller, str) else getattr(factory, "__name__", "custom")
    centre = compliance_centre_in_tool(config.task)
    if isinstance(force_control, ForceCoupling):
        if factory is not TrajectoryTracker:
            raise ValueError("force_control wraps the 'track' controller only")
        made = ForceControlled(TrajectoryTracker(reference), force_control, centre)
        name = "force-control"
    elif force_control is None or isinstance(force_control, (bool, np.bool_)):
        if force_control and factory in (TrajectoryTracker, force_controlled):
            made = force_controlled(reference, centre_in_tool_m=centre)
            name = "force-control" if isinstance(made, ForceControlled) else name
        elif factory is guarded_force_control:
            made = guarded_force_control(reference, centre_in_tool_m=centre)
        else:
            made = factory(reference)
        if not force_control and _is_force_controlled(made):
            raise ValueError(
                f"the {name!r} controller is force control in the insertion; it cannot "
                "run with force_control=False (use controller='track')"
            )
    else:
        raise TypeError(
            f"force_control must be True, False or a ForceCoupling, got {force_control!r}"
        )
    coupling = made.coupling if isinstance(made, ForceControlled) else None
    metadata = {
        "task": config.task,
        "source": "segdmp.sim.execute",
        "goal_offset_m": list(config.goal_offset_m),
        "goal_yaw_rad": config.goal_yaw_rad,
        "controller": name,
        "force_control": None if coupling is None else dataclasses.asdict(coupling),
        "grasp": config.grasp.to_dict(),
    }
    if isinstance(made, ForceControlled) and made.guard is not None:
        metadata["guard"] = dataclasses.asdict(made.guard)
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


def _is_force_controlled(controller) -> bool:
    return isinstance(controller, (ForceControlled, _InsertionSearch))


def compliance_centre_in_tool(task: str) -> np.ndarray:
    """Where the force controller takes the wrench and turns: the leading point of the task's
    part as the gripper holds it (tool frame, m), or the TCP for a task without an insertion.

    The part hangs below the TCP with its grasp point (``Workpiece.grasp_in_part_m``) between
    the pads and the tool pointing down (tool z = -base z), so its leading point is
    ``grasp_in_part_m[2]`` along tool z.
    """
    piece = workpiece(task)
    if not piece.insertion:
        return np.zeros(3)
    grasp = np.asarray(piece.grasp_in_part_m, dtype=np.float64)
    return TOOL_DOWN.T @ -grasp


def gripper_events_of(demo: Demonstration) -> list[GripperEvent]:
    """The button presses of a demonstration (:func:`segdmp.segment.gripper_events`), none
    when it has no ``gripper_command``."""
    return [] if demo.gripper_command is None else gripper_events(demo)


def insertion_window_of(demo: Demonstration) -> tuple[float, float] | None:
    """The demonstration's labelled insertion on its clock, ``(start_s, end_s)``: from the
    first labelled insertion sample to the end of the last one (the release), or None when it
    has no insertion label."""
    if demo.insertion_intervals is None:
        return None
    intervals = np.asarray(demo.insertion_intervals, dtype=np.int64).reshape(-1, 2)
    if len(intervals) == 0:
        return None
    last = demo.n_samples - 1
    start, end = int(intervals[:, 0].min()), int(intervals[:, 1].max())
    return float(demo.t_s[min(start, last)]), float(demo.t_s[min(end, last)])


def replay(
    demo: Demonstration,
    goal_offset_m=None,
    goal_yaw_rad: float | None = None,
    force_control: bool | ForceCoupling | None = True,
    *,
    physics_hz: int | None = None,
    sensor: SensorModel | None = None,
    grasp: GraspModel | None = None,
    seed: int = 0,
    settle_s: float = SETTLE_S,
    config: CellConfig | None = None,
    controller: str | ControllerFactory | None = None,
) -> ExecutionOutcome:
    """Replay a demonstration's recorded TCP path and gripper events (built on :func:`execute`).

    The cell is the one the demonstration was made in (:meth:`CellConfig.from_metadata`: task,
    goal, physics rate, sensor and grasp models) with the stiff :data:`EXECUTION_GAINS` and
    sensor noise seeded by ``seed``; any argument given here replaces the recorded value
    (``goal_offset_m`` e.g. the recorded offset plus 1 mm sideways). ``config`` replaces the
    whole cell.

    ``force_control=True`` (default) runs force control during the demonstration's labelled
    insertion (:func:`insertion_window_of`) and position control elsewhere; a demonstration
    without an insertion label is replayed by position. The controller is
    :data:`REPLAY_CONTROLLER` (eqs. 13-14 with the insertion guard and a spiral search) unless
    ``controller`` names another (``"force-control"``: eqs. 13-14 alone, the paper's). False
    gives the stiff replay (``controller`` then defaults to ``"track"``); a
    :class:`~segdmp.dmp.ForceCoupling` is used as given with the tracker (see :func:`execute`).
    """
    if controller is None:
        plain = force_control is None or isinstance(force_control, (bool, np.bool_))
        controller = REPLAY_CONTROLLER if plain and force_control else "track"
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
        insertion_window_s=insertion_window_of(demo),
    )
