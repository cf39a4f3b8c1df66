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

Everything is a pure function of ``(seed, demonstrator index)``: the same command gives the same
bytes, whatever ``jobs`` is, and an interrupted run resumes (finished files whose content is
verified are kept).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import multiprocessing
import signal
import time
from pathlib import Path
from typing import Any

import numpy as np

from segdmp.data import Demonstration, DemonstrationError
from segdmp.datasets._manifest import (
    MANIFEST_FORMAT,
    MANIFEST_NAME,
    DatasetError,
    file_sha256,
    files_digest,
    write_manifest,
)

__all__ = [
    "PICK_PLACE_V1",
    "DROPPED_FIELDS",
    "PickPlaceRecipe",
    "PickPlaceReport",
    "generate_pick_place_v1",
    "pick_place_v1_demonstration",
    "pose_log_of",
    "write_pick_place_pose_log",
    "demo_name",
    "gripper_logging_gaps",
    "read_pick_place_manifest",
    "verify_pick_place_v1",
    "load_pick_place_v1",
]

_SEED_SALT = 0x50504C31  # "PPL1": keeps these streams apart from other datasets' seeds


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

    def to_dict(self) -> dict[str, Any]:
        return json.loads(json.dumps(dataclasses.asdict(self)))

    def digest(self) -> str:
        """sha256 of the recipe's canonical JSON."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


DROPPED_FIELDS = ("angular_velocity_radps", "human_force_N", "joint_positions_rad")
"""Fields of :func:`segdmp.sim.teach`'s record that the shipped ``.npz`` files leave out."""

PICK_PLACE_V1 = PickPlaceRecipe()
"""The published recipe of ``pick-place-v1``."""


def demo_name(index: int) -> str:
    """``demo01`` ... ``demo11`` (1-based, as the report's demonstrations)."""
    return f"demo{index + 1:02d}"


def _check_index(index: int, recipe: PickPlaceRecipe) -> None:
    if not 0 <= int(index) < recipe.n_demonstrations:
        raise ValueError(
            f"demonstrator index must be in [0, {recipe.n_demonstrations}), got {index}"
        )


def _spec(index: int, seed: int, attempt: int, recipe: PickPlaceRecipe) -> dict[str, Any]:
    """The arguments of :func:`segdmp.sim.teach` for one demonstrator and attempt."""
    from segdmp.sim import DemonstratorStyle

    style_rng = np.random.default_rng(np.random.SeedSequence([_SEED_SALT, seed, index]))
    style = DemonstratorStyle.random(style_rng)
    teach_seed = int(
        np.random.SeedSequence([_SEED_SALT, seed, index, attempt]).generate_state(1)[0] >> 1
    )
    return {
        "dataset": recipe.name,
        "index": int(index),
        "name": demo_name(index),
        "seed": int(seed),
        "attempt": int(attempt),
        "task": recipe.task,
        "teach_seed": teach_seed,
        "style": dataclasses.asdict(style),
    }


def pick_place_v1_demonstration(
    index: int, seed: int = 0, recipe: PickPlaceRecipe = PICK_PLACE_V1
) -> Demonstration:
    """Demonstration ``index`` (0-based) of ``pick-place-v1``, made by the simulated cell.

    The demonstrator's style comes from ``(seed, index)``; :func:`segdmp.sim.teach` runs with a
    seed from ``(seed, index, attempt)``, and an attempt that fails or lasts longer than
    ``recipe.max_duration_s`` is discarded for the next one. The spec actually used is stored
    in ``metadata["dataset_spec"]``.

    Raises
    ------
    DatasetError
        When no attempt of ``recipe.max_attempts`` succeeds.
    """
    from segdmp.sim import DemonstratorStyle, teach

    _check_index(index, recipe)
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    rejected = []
    for attempt in range(recipe.max_attempts):
        spec = _spec(index, seed, attempt, recipe)
        demo = teach(recipe.task, seed=spec["teach_seed"], style=DemonstratorStyle(**spec["style"]))
        outcome = demo.metadata.get("outcome", {})
        if outcome.get("success") and demo.duration_s <= recipe.max_duration_s:
            spec["rejected_attempts"] = rejected
            metadata = dict(
                demo.metadata,
                dataset_spec=spec,
                generator="segdmp.sim",
                dropped_fields=list(DROPPED_FIELDS),
            )
            # the simulator's internals stay out of the shipped files (size); teach() with
            # the spec's teach_seed and style gives them back
            dropped = dict.fromkeys(DROPPED_FIELDS)
            return demo.replace(metadata=metadata, source=f"{demo_name(index)}.npz", **dropped)
        rejected.append(
            {
                "attempt": attempt,
                "duration_s": round(demo.duration_s, 3),
                "failure": outcome.get("failure"),
            }
        )
    raise DatasetError(
        f"{recipe.name} {demo_name(index)}: no successful demonstration in "
        f"{recipe.max_attempts} attempts ({rejected})"
    )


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
    recipe: PickPlaceRecipe = PICK_PLACE_V1,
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


def write_pick_place_pose_log(
    path: str | Path, demo: Demonstration, recipe: PickPlaceRecipe = PICK_PLACE_V1
) -> Path:
    """Write the ROS-logger CSV of a ``pick-place-v1`` demonstration (atomically).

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
    return write_pose_log(path, log, start_time=_start_time(index, seed))


@dataclasses.dataclass(frozen=True)
class PickPlaceReport:
    """What :func:`generate_pick_place_v1` did.

    Attributes
    ----------
    folder : Path
    generated, skipped : int
        Demonstrations simulated in this run, and ones already on disk and verified.
    elapsed_s : float
    digest : str
        The manifest's digest over every file.
    """

    folder: Path
    generated: int
    skipped: int
    elapsed_s: float
    digest: str


def _header(seed: int, recipe: PickPlaceRecipe) -> dict[str, Any]:
    return {
        "dataset": recipe.name,
        "split": "all",
        "seed": int(seed),
        "generator": "segdmp.sim",
        "recipe": recipe.to_dict(),
        "recipe_digest": recipe.digest(),
    }


def _reusable_npz(path: Path, index: int, seed: int) -> Demonstration | None:
    """The demonstration on disk if it is complete and was made for ``(seed, index)``."""
    if not path.is_file():
        return None
    try:
        demo = Demonstration.load(path)
    except DemonstrationError:
        return None
    spec = demo.metadata.get("dataset_spec", {})
    if spec.get("index") != index or spec.get("seed") != seed:
        return None
    if spec.get("dataset") != PICK_PLACE_V1.name:
        return None
    return demo


def _make_one(item: tuple[int, int, Path, PickPlaceRecipe]) -> int:
    """Simulate demonstrator ``index`` and write its ``.npz`` and ``.csv``; return ``index``."""
    index, seed, folder, recipe = item
    demo = pick_place_v1_demonstration(index, seed, recipe)
    demo.save(folder / "npz" / f"{demo_name(index)}.npz")
    write_pick_place_pose_log(folder / "csv" / f"{demo_name(index)}.csv", demo, recipe)
    return index


def _ignore_sigint() -> None:
    # Workers leave Ctrl-C to the parent, which terminates the pool cleanly.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def generate_pick_place_v1(
    out_dir: str | Path,
    seed: int = 0,
    jobs: int = 1,
    progress: bool = True,
    recipe: PickPlaceRecipe = PICK_PLACE_V1,
) -> PickPlaceReport:
    """Make ``pick-place-v1`` in ``out_dir`` (``npz/``, ``csv/``, ``manifest.json``).

    Parameters
    ----------
    out_dir : path
        The dataset folder (the shipped one is ``datasets/pick-place-v1``).
    seed : int
        Master seed (the shipped set uses 0).
    jobs : int
        Worker processes; the files are byte-identical whatever it is.
    progress : bool
        Show a tqdm bar (one step per demonstrator).

    Notes
    -----
    Resumable: an ``.npz`` already on disk that loads and was made for this ``(seed, index)``
    is kept (its ``.csv`` is rewritten from it, which is cheap and deterministic); every file
    is written atomically and the manifest last, so an interrupted run leaves only complete
    files.

    Raises
    ------
    DatasetError
        When ``out_dir`` holds a manifest of another seed or recipe.
    """
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    folder = Path(out_dir)
    header = _header(seed, recipe)
    manifest_path = folder / MANIFEST_NAME
    if manifest_path.is_file():
        previous = read_pick_place_manifest(folder)
        for key in ("dataset", "seed", "recipe_digest"):
            if previous.get(key) != header[key]:
                raise DatasetError(
                    f"{manifest_path}: this folder holds {previous.get('dataset')} made with "
                    f"{key}={previous.get(key)!r}, not {header[key]!r}; use another folder"
                )
    for sub in ("npz", "csv"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
        for stale in (folder / sub).glob(".*.tmp"):  # left by a killed worker
            stale.unlink(missing_ok=True)

    todo = []
    for index in range(recipe.n_demonstrations):
        npz = folder / "npz" / f"{demo_name(index)}.npz"
        demo = _reusable_npz(npz, index, seed)
        if demo is None:
            todo.append(index)
        else:
            write_pick_place_pose_log(folder / "csv" / f"{demo_name(index)}.csv", demo, recipe)

    start = time.perf_counter()
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(
            total=recipe.n_demonstrations,
            initial=recipe.n_demonstrations - len(todo),
            desc=recipe.name,
            unit="demo",
        )
    work = [(index, seed, folder, recipe) for index in todo]
    try:
        if jobs == 1 or len(work) <= 1:
            for item in work:
                _make_one(item)
                if bar is not None:
                    bar.update(1)
        else:
            pool = multiprocessing.get_context("spawn").Pool(
                min(jobs, len(work)), initializer=_ignore_sigint
            )
            try:
                for _ in pool.imap_unordered(_make_one, work, chunksize=1):
                    if bar is not None:
                        bar.update(1)
                pool.close()
            except BaseException:
                pool.terminate()
                raise
            finally:
                pool.join()
    finally:
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - start

    files = []
    for index in range(recipe.n_demonstrations):
        for kind in ("npz", "csv"):
            relative = f"{kind}/{demo_name(index)}.{kind}"
            path = folder / relative
            files.append(
                {
                    "file": relative,
                    "sha256": file_sha256(path),
                    "bytes": path.stat().st_size,
                    "kind": kind,
                    "index": index,
                }
            )
    demos = [
        Demonstration.load(folder / "npz" / f"{demo_name(i)}.npz")
        for i in range(recipe.n_demonstrations)
    ]
    summary = [
        {
            "name": demo_name(i),
            "duration_s": round(d.duration_s, 3),
            "n_samples_125hz": d.n_samples,
            "style": d.metadata["dataset_spec"]["style"],
            "teach_seed": d.metadata["dataset_spec"]["teach_seed"],
            "attempt": d.metadata["dataset_spec"]["attempt"],
        }
        for i, d in enumerate(demos)
    ]
    write_manifest(folder, dict(header, demonstrations=summary, files=files))
    digest = read_pick_place_manifest(folder)["digest"]
    return PickPlaceReport(folder, len(todo), recipe.n_demonstrations - len(todo), elapsed, digest)


def read_pick_place_manifest(folder: str | Path) -> dict[str, Any]:
    """Read and check ``folder/manifest.json`` of ``pick-place-v1``.

    Raises
    ------
    DatasetError
        When it is missing, not JSON, of another format, or its digest does not match its file
        list.
    """
    path = Path(folder) / MANIFEST_NAME
    if not path.is_file():
        raise DatasetError(f"{path}: no manifest; run generate_pick_place_v1 first")
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except ValueError as err:
        raise DatasetError(f"{path}: not valid JSON ({err})") from err
    if not isinstance(manifest, dict) or manifest.get("format") != MANIFEST_FORMAT:
        raise DatasetError(f"{path}: not a {MANIFEST_FORMAT} manifest")
    for key in ("dataset", "seed", "recipe_digest", "files", "digest"):
        if key not in manifest:
            raise DatasetError(f"{path}: missing key {key!r}")
    for k, entry in enumerate(manifest["files"]):
        name = entry.get("file", "") if isinstance(entry, dict) else ""
        parts = Path(name).parts
        if len(parts) != 2 or parts[0] not in ("npz", "csv") or ".." in parts:
            raise DatasetError(f"{path}: files[{k}] names {name!r}, not npz/<f> or csv/<f>")
    if manifest["digest"] != files_digest(manifest["files"]):
        raise DatasetError(f"{path}: 'digest' does not match the listed file checksums")
    return manifest


def verify_pick_place_v1(folder: str | Path) -> list[str]:
    """Recompute every listed file's sha256; return the problems (empty when all match)."""
    folder = Path(folder)
    problems = []
    for entry in read_pick_place_manifest(folder)["files"]:
        path = folder / entry["file"]
        if not path.is_file():
            problems.append(f"{entry['file']}: missing")
        elif file_sha256(path) != entry["sha256"]:
            problems.append(f"{entry['file']}: sha256 differs from the manifest")
    return problems


def load_pick_place_v1(
    kind: str = "csv", folder: str | Path | None = None, verify: bool = True
) -> tuple[list[Demonstration], list[str]]:
    """The eleven demonstrations of ``pick-place-v1`` and their names (``demo01`` ...).

    Parameters
    ----------
    kind : {"csv", "npz"}
        ``"csv"``: the pose logs, read with :func:`segdmp.io.read_pose_log` (time and pose
        only, ~41.7 Hz, gripper gaps); ``"npz"``: the 125 Hz simulator recordings.
    folder : path, optional
        The dataset folder; default ``datasets/pick-place-v1`` of the kit.
    verify : bool
        Check each file's sha256 against the manifest first.

    Raises
    ------
    DatasetError
        When the manifest is missing or a file is missing or differs from it.
    """
    from segdmp._paths import datasets_dir
    from segdmp.io import read_pose_log

    if kind not in ("csv", "npz"):
        raise ValueError(f"kind must be 'csv' or 'npz', got {kind!r}")
    folder = Path(folder) if folder is not None else datasets_dir() / PICK_PLACE_V1.name
    entries = [e for e in read_pick_place_manifest(folder)["files"] if e.get("kind") == kind]
    demos, names = [], []
    for entry in entries:
        path = folder / entry["file"]
        if not path.is_file():
            raise DatasetError(f"{path}: listed in the manifest but missing")
        if verify and file_sha256(path) != entry["sha256"]:
            raise DatasetError(f"{path}: sha256 differs from the manifest (file changed?)")
        demos.append(read_pose_log(path) if kind == "csv" else Demonstration.load(path))
        names.append(path.stem)
    return demos, names
