"""``teach``: a simulated human demonstrates a task in the cell, recorded at 125 Hz."""

from __future__ import annotations

import numpy as np

from segdmp.data import Demonstration
from segdmp.sim._cell import Cell
from segdmp.sim._config import CellConfig
from segdmp.sim._episode import run_episode
from segdmp.sim._grasp import GraspModel
from segdmp.sim._human import DemonstratorStyle, HumanTeacher
from segdmp.sim._monitors import GroundTruthLabels, OutcomeMonitor
from segdmp.sim._sensor import SensorModel

__all__ = ["teach"]

_CELL_DEFAULTS = {
    "goal_offset_m": (0.0, 0.0, 0.0),
    "goal_yaw_rad": 0.0,
    "physics_hz": 500,
    "sensor": None,
    "grasp": None,
    "contact_breaking_threshold_m": None,
}


def teach(
    task: str | None = None,
    seed: int | None = None,
    goal_offset_m=(0.0, 0.0, 0.0),
    goal_yaw_rad: float = 0.0,
    style: DemonstratorStyle | None = None,
    physics_hz: int = 500,
    sensor: SensorModel | None = None,
    grasp: GraspModel | None = None,
    progress: bool = False,
    config: CellConfig | None = None,
    contact_breaking_threshold_m: float | None = None,
    insertion_end: str = "release",
) -> Demonstration:
    """A simulated human demonstrates ``task`` in the cell by kinesthetic teaching.

    Parameters
    ----------
    task : str
        One of :data:`segdmp.sim.TASKS` (or ``config.task``).
    seed : int
        Seeds the demonstrator (style when not given, path scatter, tremor) and the sensor;
        default 0, or ``config.seed`` with a config (which then seeds the sensor).
    goal_offset_m : (3,)
        Shift of the goal fixture from its nominal place, base frame, metres.
    goal_yaw_rad : float
        Rotation of the goal fixture about the vertical.
    style : DemonstratorStyle, optional
        Drawn from the seed when None.
    physics_hz, sensor, grasp
        See :class:`CellConfig`.
    progress : bool
        Show a tqdm bar of simulated seconds.
    config : CellConfig, optional
        The whole cell instead of ``task``, ``goal_offset_m``, ``goal_yaw_rad``,
        ``physics_hz``, ``sensor``, ``grasp`` and ``contact_breaking_threshold_m`` (give one
        or the other).
    contact_breaking_threshold_m : float, optional
        See :class:`CellConfig` (default its default, 1 mm).
    insertion_end : {"release", "seated"}
        Where the labelled insertion ends (:class:`~segdmp.sim.GroundTruthLabels`): at the
        gripper's release (default) or where the part came to rest on its seat; recorded as
        ``metadata["insertion_end"]`` when it is ``"seated"``.

    Returns
    -------
    Demonstration
        125 Hz record with ground truth: the phase per sample, the insertion interval (first
        part-fixture contact to ``insertion_end``), the human's force; ``metadata`` holds the task,
        seed, style, goal, fit, the cell (``metadata["cell"]``, see
        :meth:`CellConfig.from_metadata`) and the outcome (``metadata["outcome"]["success"]``).
    """
    if seed is not None and (
        isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0
    ):
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if config is None:
        if task is None:
            raise ValueError("teach needs a task (or a config)")
        seed = 0 if seed is None else int(seed)
        config = CellConfig(
            task,
            goal_offset_m=goal_offset_m,
            goal_yaw_rad=goal_yaw_rad,
            physics_hz=physics_hz,
            sensor=sensor if sensor is not None else SensorModel(),
            grasp=grasp if grasp is not None else GraspModel(),
            seed=seed,
        )
        if contact_breaking_threshold_m is not None:
            config = config.replace(contact_breaking_threshold_m=contact_breaking_threshold_m)
    else:
        if not isinstance(config, CellConfig):
            raise TypeError(f"config must be a CellConfig, got {type(config).__name__}")
        if task is not None and task != config.task:
            raise ValueError(f"task {task!r} differs from config.task {config.task!r}")
        given = {
            "goal_offset_m": tuple(np.asarray(goal_offset_m, dtype=float).tolist()),
            "goal_yaw_rad": goal_yaw_rad,
            "physics_hz": physics_hz,
            "sensor": sensor,
            "grasp": grasp,
            "contact_breaking_threshold_m": contact_breaking_threshold_m,
        }
        clashing = [k for k, v in given.items() if v != _CELL_DEFAULTS[k]]
        if clashing:
            raise ValueError(f"give either config= or {', '.join(clashing)}, not both")
        seed = config.seed if seed is None else int(seed)
    labels = GroundTruthLabels(insertion_end)  # refuses an unknown rule before any work
    rng = np.random.default_rng(np.random.SeedSequence([seed, 1729]))
    if style is None:
        style = DemonstratorStyle.random(rng)
    cell = Cell(config)
    try:
        teacher = HumanTeacher(style, rng)
        outcome = run_episode(
            cell,
            teacher,
            [OutcomeMonitor(protective_stop=False), labels],
            progress=f"teach {config.task}" if progress else None,
        )
        metadata = {
            "task": config.task,
            "seed": seed,
            "source": "segdmp.sim.teach",
            "style": style.to_dict(),
            "goal_offset_m": list(config.goal_offset_m),
            "goal_yaw_rad": config.goal_yaw_rad,
            "physics_hz": config.physics_hz,
            "sensor": config.sensor.to_dict(),
            "grasp_force_limit_N": config.grasp.force_limit_N,
            "workpiece": cell.piece.parameters(),
            "wiggles": teacher.wiggle_count,
            "outcome": outcome.to_dict(),
            "scene": cell.scene,
        }
        if insertion_end != "release":
            metadata["insertion_end"] = insertion_end
        recording = outcome.recording
        kept = {k: v for k, v in recording.metadata.items() if k in ("cell", "sensor_draws")}
        return recording.replace(metadata={**metadata, **kept})
    finally:
        cell.close()
