"""``pick-place-v1``: eleven simulated pick-and-place demonstrations, as the course report's.

The course report studies eleven human pick-and-place demonstrations recorded by a ROS pose
logger. This set gives the course the same material from the simulated cell: eleven
demonstrators, each a distinct seeded :class:`segdmp.sim.DemonstratorStyle` (speed,
smoothness, aim accuracy, hesitation), each teaching ``pick-place`` once, shipped twice:

- ``npz/demoNN.npz``: the 125 Hz :class:`segdmp.data.Demonstration` from
  :func:`segdmp.sim.teach` (pose, linear velocity, wrench, gripper, ground-truth phase; the
  simulator internals in :data:`DROPPED_FIELDS` are left out to keep the files small), with
  the dataset spec in ``metadata["dataset_spec"]``;
- ``csv/demoNN.csv``: the pose log a ROS logger would have written during the same
  demonstration (:func:`pose_log_of`), in the format :func:`segdmp.io.read_pose_log` reads:
  wall-clock timestamps with millisecond resolution, ``x y z qx qy qz qw roll pitch yaw
  logging_active``, no gripper channel, about 40 Hz with irregular spacing, and **no rows
  while the gripper actuates** (the logging gaps of the report's logs);
- ``manifest.json``: sha256 and size of every file, and the recipe (:data:`PICK_PLACE_V1`).

The dataset is one folder, described as its single split ``"all"``. It is made, verified and
loaded by the same generator, verifier and loader as every dataset
(:func:`segdmp.datasets.generate`, :func:`~segdmp.datasets.verify`,
:func:`~segdmp.datasets.load` with ``kind="csv"`` for the pose logs).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from segdmp.data import Demonstration, DemonstrationError
from segdmp.datasets._manifest import DatasetError
from segdmp.datasets._recipe import DemonstrationSpec, check_split, register_recipe

__all__ = [
    "PICK_PLACE_V1",
    "DROPPED_FIELDS",
    "PickPlaceRecipe",
    "pose_log_of",
    "pose_log_csv",
    "demo_name",
    "gripper_logging_gaps",
]

_SEED_SALT = 0x50504C31  # "PPL1": keeps these streams apart from other datasets' seeds
_SPLIT = "all"


@dataclasses.dataclass(frozen=True)
class PickPlaceRecipe:
    """Everything that decides the content of ``pick-place-v1``.

    Attributes
    ----------
    name : str
    n_demonstrations : int
        Eleven, as the course report.
    task : str
        The simulated cell's task (:data:`segdmp.sim.TASKS`).
    sim_rate_hz : float
        Rate of the ``.npz`` recordings (the cell's 125 Hz recorder).
    log_stride : int
        The pose log keeps every ``log_stride``-th sample of the 125 Hz record (125/3 =
        41.7 Hz nominal) ...
    log_drop_probability : float
        ... of which this share is lost at random (a logger that misses messages) ...
    log_latency_ms : (float, float)
        ... and each kept sample is stamped at its sample time plus a receive latency drawn
        uniformly from this range, rounded to whole milliseconds (irregular spacing).
    gap_extra_s : (float, float)
        The logger writes nothing from the press of the gripper button until the fingers
        have stopped, plus this much more (drawn uniformly per event): the blocking gripper
        call of a ROS node.
    max_duration_s : float
        A teaching attempt longer than this (a stalled placement) is discarded and the
        demonstrator tries again with the next attempt seed.
    max_attempts : int
    """

    name: str = "pick-place-v1"
    n_demonstrations: int = 11
    task: str = "pick-place"
    sim_rate_hz: float = 125.0
    log_stride: int = 3
    log_drop_probability: float = 0.05
    log_latency_ms: tuple[float, float] = (0.0, 4.0)
    gap_extra_s: tuple[float, float] = (0.1, 0.4)
    max_duration_s: float = 60.0
    max_attempts: int = 4

    @property
    def max_demonstrations(self) -> int:
        return self.n_demonstrations

    @property
    def split_sizes(self) -> dict[str, int]:
        return {_SPLIT: self.n_demonstrations}

    def split_folder(self, root: Path, split: str) -> Path:
        """The dataset folder itself: ``npz/``, ``csv/`` and one manifest."""
        check_split(self, split)
        return Path(root)

    def spec(self, split: str, index: int, seed: int, attempt: int = 0) -> DemonstrationSpec:
        """Demonstrator ``index`` (0-based), attempt ``attempt``, for the master ``seed``.

        The demonstrator's style comes from ``(seed, index)``; :func:`segdmp.sim.teach` runs with
        a seed from ``(seed, index, attempt)``.
        """
        from segdmp.sim import DemonstratorStyle

        check_split(self, split)
        if not 0 <= int(index) < self.n_demonstrations:
            raise ValueError(
                f"demonstrator index must be in [0, {self.n_demonstrations}), got {index}"
            )
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
        style_rng = np.random.default_rng(np.random.SeedSequence([_SEED_SALT, seed, index]))
        style = DemonstratorStyle.random(style_rng).to_dict()
        teach_seed = int(
            np.random.SeedSequence([_SEED_SALT, seed, index, attempt]).generate_state(1)[0] >> 1
        )
        name = demo_name(index)
        record = {
            "dataset": self.name,
            "index": int(index),
            "name": name,
            "seed": int(seed),
            "attempt": int(attempt),
            "task": self.task,
            "teach_seed": teach_seed,
            "style": style,
        }
        teach = {"task": self.task, "seed": teach_seed, "style": style}
        files = {"npz": f"npz/{name}.npz", "csv": f"csv/{name}.csv"}
        return DemonstrationSpec(self.name, split, int(index), int(seed), record, teach, files)

    def rejection(self, demo: Demonstration) -> dict[str, Any] | None:
        """A failed attempt, or one longer than ``max_duration_s`` (a stalled placement)."""
        outcome = demo.metadata.get("outcome", {})
        if outcome.get("success") and demo.duration_s <= self.max_duration_s:
            return None
        return {"duration_s": round(demo.duration_s, 3), "failure": outcome.get("failure")}

    def label(
        self,
        demo: Demonstration,
        spec: DemonstrationSpec,
        generator: str,
        rejected: list[dict[str, Any]],
    ) -> Demonstration:
        """The file's demonstration: spec (with the rejected attempts) in the metadata."""
        record = dict(spec.to_dict(), rejected_attempts=list(rejected))
        metadata = dict(
            demo.metadata,
            dataset_spec=record,
            generator=generator,
            dropped_fields=list(DROPPED_FIELDS),
        )
        # the simulator's internals stay out of the shipped files (size); teach() with the
        # spec's teach_seed and style gives them back
        dropped = dict.fromkeys(DROPPED_FIELDS)
        return demo.replace(metadata=metadata, source=spec.file_name, **dropped)

    def extra_files(self, demo: Demonstration, spec: DemonstrationSpec) -> dict[str, bytes]:
        """``{"csv": ...}``: the ROS logger's pose log of the demonstration."""
        return {"csv": pose_log_csv(demo, self)}

    def to_dict(self) -> dict[str, Any]:
        return json.loads(json.dumps(dataclasses.asdict(self)))

    def digest(self) -> str:
        """sha256 of the recipe's canonical JSON."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


DROPPED_FIELDS = ("angular_velocity_radps", "human_force_N", "joint_positions_rad")
"""Fields of :func:`segdmp.sim.teach`'s record that the shipped ``.npz`` files leave out."""


def demo_name(index: int) -> str:
    """``demo01`` ... ``demo11`` (1-based, as the report's demonstrations)."""
    return f"demo{index + 1:02d}"


def gripper_logging_gaps(
    demo: Demonstration, rng: np.random.Generator, extra_s: tuple[float, float] = (0.1, 0.4)
) -> np.ndarray:
    """Sample mask of the times a ROS logger writes nothing because the gripper actuates.

    A gap starts at each change of ``gripper_command`` (the button press) and lasts until the
    measured finger opening has stopped changing, plus a delay drawn from ``extra_s``.

    Returns
    -------
    (N,) bool array
        True where the logger is blocked.
    """
    if demo.gripper_command is None or demo.gripper_width_m is None:
        raise DemonstrationError(
            f"{demo.source}: gripper logging gaps need 'gripper_command' and 'gripper_width_m'"
        )
    t = demo.t_s
    moving = np.abs(np.diff(demo.gripper_width_m)) > 1e-6  # 1 um per sample: fingers moving
    blocked = np.zeros(demo.n_samples, dtype=bool)
    for press in np.flatnonzero(np.diff(demo.gripper_command.astype(np.int64))) + 1:
        # the fingers move in one run after the press: from its first moving step to its end
        after = moving[press - 1 :]
        run_end = press
        if after.any():
            first = int(np.argmax(after))
            still = np.flatnonzero(~after[first:])
            run_end = press - 1 + first + (int(still[0]) if still.size else after.size - first)
        stop_s = t[min(run_end, demo.n_samples - 1)] + rng.uniform(*extra_s)
        blocked[press:] |= t[press:] <= stop_s
    return blocked


def pose_log_of(
    demo: Demonstration,
    rng: np.random.Generator,
    recipe: PickPlaceRecipe | None = None,
) -> tuple[Demonstration, np.ndarray]:
    """What a ROS pose logger records of ``demo``: sparser, jittered, with gripper gaps.

    Keeps every ``recipe.log_stride``-th sample, drops ``recipe.log_drop_probability`` of them
    at random and every sample inside :func:`gripper_logging_gaps`, and stamps each kept sample
    at its time plus a receive latency (``recipe.log_latency_ms``) rounded to milliseconds.

    Returns
    -------
    log : Demonstration
        Time (s, from the first logged sample's sample time) and pose only.
    kept : (M,) int array
        Indices of the logged samples in ``demo``.
    """
    recipe = PICK_PLACE_V1 if recipe is None else recipe
    blocked = gripper_logging_gaps(demo, rng, recipe.gap_extra_s)
    candidates = np.arange(0, demo.n_samples, recipe.log_stride)
    lost = rng.random(candidates.size) < recipe.log_drop_probability
    lost[[0, -1]] = False  # the log spans the whole demonstration
    kept = candidates[~lost & ~blocked[candidates]]
    latency_s = rng.uniform(*recipe.log_latency_ms, kept.size) / 1000.0
    t_ms = np.round((demo.t_s[kept] - demo.t_s[0] + latency_s) * 1000.0)
    if np.any(np.diff(t_ms) <= 0):  # cannot happen with stride 3 at 125 Hz and < 8 ms latency
        raise DatasetError(f"{demo.source}: logged timestamps are not strictly increasing")
    log = Demonstration(
        t_s=t_ms / 1000.0,
        position_m=demo.position_m[kept],
        quaternion_wxyz=demo.quaternion_wxyz[kept],
        metadata={"derived_from": demo.source},
        source=demo.source,
    )
    return log, kept


def _start_time(index: int, seed: int) -> str:
    """A deterministic wall-clock start: demonstrations a few minutes apart, one afternoon."""
    rng = np.random.default_rng(np.random.SeedSequence([_SEED_SALT, seed, index, 99]))
    offset_ms = int(index * 240_000 + rng.integers(0, 60_000))
    base = np.datetime64("2026-01-14T14:00:00.000")
    stamp = base + np.timedelta64(offset_ms, "ms")
    return str(stamp).replace("T", " ")


def _log_rng(index: int, seed: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([_SEED_SALT, seed, index, 7]))


def pose_log_csv(demo: Demonstration, recipe: PickPlaceRecipe) -> bytes:
    """The ROS-logger CSV of a ``pick-place-v1`` demonstration, as bytes.

    The logger's randomness (lost messages, latency, gap lengths) and the wall-clock start come
    from the ``seed`` and ``index`` in ``demo.metadata["dataset_spec"]``, so the same
    demonstration always gives the same bytes.
    """
    from segdmp.io import write_pose_log

    spec = demo.metadata.get("dataset_spec")
    if not isinstance(spec, dict) or spec.get("dataset") != recipe.name:
        raise DatasetError(f"{demo.source}: not a {recipe.name} demonstration (no dataset_spec)")
    index, seed = int(spec["index"]), int(spec["seed"])
    log, _ = pose_log_of(demo, _log_rng(index, seed), recipe)
    with tempfile.TemporaryDirectory(prefix="segdmp-pose-log-") as folder:
        path = write_pose_log(Path(folder) / "log.csv", log, start_time=_start_time(index, seed))
        return path.read_bytes()


PICK_PLACE_V1 = register_recipe(PickPlaceRecipe())
"""The published recipe of ``pick-place-v1``."""
