"""Resumable, parallel, deterministic generation of a dataset split.

Each demonstration depends only on ``(recipe, split, index, seed)`` (see
:func:`segdmp.datasets.demonstration_spec`), each is written by the worker that made it with an
atomic rename, and the manifest is written last from the files' checksums, in index order. Hence:

- the files and the manifest are byte-identical whatever ``jobs`` is;
- an interrupted run (Ctrl-C, a killed job) leaves only complete files, and the next run skips
  every file that is already on disk and verified (its checksum matches the previous manifest,
  or it loads as a valid demonstration whose recorded spec is the one wanted);
- left-over temporary files of a killed worker are removed at the start of the next run;
- a manifest already in the folder is the published record: regenerated files must match its
  checksums (else a :class:`DatasetError` and the manifest is left as it is), and its entries
  beyond the ``n`` generated stay listed. So regenerating a split that ships as checksums only
  (``insertion-v1/train``) and then ``segdmp dataset verify`` proves the files are the
  published ones.
"""

from __future__ import annotations

import dataclasses
import hashlib
import multiprocessing
import pickle
import signal
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from segdmp._paths import datasets_dir
from segdmp.data import Demonstration, DemonstrationError
from segdmp.datasets._manifest import (
    DatasetError,
    file_sha256,
    read_manifest,
    write_manifest,
)
from segdmp.datasets._recipe import DemonstrationSpec, demonstration_spec, get_recipe

__all__ = ["generate", "GenerationReport", "split_folder", "SIM_GENERATOR", "SYNTHETIC_GENERATOR"]

SIM_GENERATOR = "segdmp.sim"
SYNTHETIC_GENERATOR = "synthetic"

Teach = Callable[..., Demonstration]


@dataclasses.dataclass(frozen=True)
class GenerationReport:
    """What one call of :func:`generate` did.

    Attributes
    ----------
    folder : Path
        The split folder (holds the ``.npz`` files and ``manifest.json``).
    generated, skipped : int
        Demonstrations made in this run, and ones already on disk and verified.
    elapsed_s : float
        Wall time of this run.
    digest : str
        The split's digest from the written manifest.
    """

    folder: Path
    generated: int
    skipped: int
    elapsed_s: float
    digest: str

    @property
    def seconds_per_demo(self) -> float:
        """Wall seconds per generated demonstration (nan when none was generated)."""
        return self.elapsed_s / self.generated if self.generated else float("nan")


def split_folder(dataset: str, split: str, root: str | Path | None = None) -> Path:
    """``root/split``, where ``root`` defaults to ``datasets/<dataset>`` of the kit."""
    base = Path(root) if root is not None else datasets_dir() / dataset
    return base / split


def generate(
    dataset: str,
    split: str,
    n: int | None = None,
    seed: int = 0,
    out: str | Path | None = None,
    jobs: int = 1,
    teach: Teach | None = None,
    generator: str | None = None,
    progress: bool = True,
) -> GenerationReport:
    """Generate demonstrations ``0 .. n-1`` of ``split`` into ``out/split``.

    Parameters
    ----------
    dataset : str
        A recipe name, e.g. ``"insertion-v1"``.
    split : {"train", "val", "test"}
    n : int, optional
        Number of demonstrations; the recipe's size of the split by default.
    seed : int
        Master seed; demonstration ``i`` depends only on ``(split, i, seed)``.
    out : path, optional
        The dataset folder (default ``datasets/<dataset>``); files go to ``out/<split>/``.
    jobs : int
        Worker processes (1 = in this process).
    teach : callable, optional
        ``teach(task, seed=, goal_offset_m=, goal_yaw_rad=, style=) -> Demonstration``; default
        :func:`segdmp.sim.teach` (imported only when needed). With ``jobs > 1`` it must be a
        module-level function (it is pickled by reference into the workers).
    generator : str, optional
        Name recorded in the manifest; ``"segdmp.sim"`` for the default ``teach``, else the
        function's qualified name unless given.
    progress : bool
        Show a tqdm progress bar.

    Raises
    ------
    DatasetError
        When the folder already holds a different split (other seed, recipe or generator).
    """
    recipe = get_recipe(dataset)
    split_recipe = recipe.split(split)
    n = split_recipe.n_demonstrations if n is None else int(n)
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    if generator is None:
        generator = SIM_GENERATOR if teach is None else f"{teach.__module__}.{teach.__qualname__}"
    if jobs > 1 and teach is not None:
        try:
            pickle.dumps(teach)
        except Exception as err:
            raise ValueError(
                f"teach={teach!r} cannot be sent to worker processes ({err}); "
                "use a module-level function or jobs=1"
            ) from err

    if teach is None:
        _check_sim_tasks(recipe.tasks)

    folder = split_folder(dataset, split, out)
    folder.mkdir(parents=True, exist_ok=True)
    for stale in folder.glob(".*.npz.*.tmp"):  # left by a killed worker
        stale.unlink(missing_ok=True)

    header = {
        "dataset": recipe.name,
        "split": split,
        "seed": int(seed),
        "generator": generator,
        "recipe": recipe.to_dict(),
        "recipe_digest": recipe.digest(),
    }
    known = _previous_entries(folder, header)
    specs = [demonstration_spec(recipe, split, i, seed) for i in range(n)]
    entries: dict[int, dict[str, Any]] = {}
    todo: list[DemonstrationSpec] = []
    for spec in specs:
        entry = _verified_entry(folder, spec, known.get(spec.file_name), generator)
        if entry is None:
            todo.append(spec)
        else:
            entries[spec.index] = entry

    start = time.perf_counter()
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n, initial=n - len(todo), desc=f"{dataset}/{split}", unit="demo")
    work = [(spec, folder, teach, generator, recipe.dropped_fields) for spec in todo]
    try:
        if jobs == 1 or len(work) <= 1:
            for item in work:
                entry = _make_one(item)
                entries[entry["spec"]["index"]] = entry
                if bar is not None:
                    bar.update(1)
        else:
            # spawn, not fork: the workers start clean (no copied pybullet/torch/tqdm threads).
            # A worker that dies (e.g. a crash in the physics engine) raises BrokenProcessPool
            # here instead of hanging the run.
            executor = ProcessPoolExecutor(
                max_workers=min(jobs, len(work)),
                mp_context=multiprocessing.get_context("spawn"),
                initializer=_ignore_sigint,
            )
            try:
                futures = [executor.submit(_make_one, item) for item in work]
                for future in as_completed(futures):
                    entry = future.result()
                    entries[entry["spec"]["index"]] = entry
                    if bar is not None:
                        bar.update(1)
            except BaseException:
                # Ctrl-C or a failure: stop now rather than wait for the demonstrations in
                # flight (one can take a minute). Files are renamed into place only when
                # complete, and the temporary files of killed workers are removed below.
                for process in list(getattr(executor, "_processes", {}).values()):
                    process.terminate()
                raise
            finally:
                executor.shutdown(wait=True, cancel_futures=True)
    except BaseException:
        for stale in folder.glob(".*.npz.*.tmp"):
            stale.unlink(missing_ok=True)
        raise
    finally:
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - start

    # A manifest already here is the published record: regenerated files must match it, and
    # its entries beyond ``n`` stay (regenerating the first 140 files keeps all 1008 listed).
    differ = [
        entries[i]["file"]
        for i in range(n)
        if entries[i]["file"] in known
        and known[entries[i]["file"]]["sha256"] != entries[i]["sha256"]
    ]
    if differ:
        raise DatasetError(
            f"{folder}: {len(differ)} regenerated file(s) differ from the published manifest "
            f"({', '.join(differ[:3])}{', ...' if len(differ) > 3 else ''}): the simulator or a "
            "dependency changed since it was published. The manifest is kept; to publish a new "
            f"version, remove {folder / 'manifest.json'} and generate again"
        )
    listed = {entry["spec"]["index"]: entry for entry in known.values()}
    listed.update(entries)
    files = [listed[i] for i in sorted(listed)]
    manifest = dict(header, n_demonstrations=len(files), files=files)
    write_manifest(folder, manifest)
    digest = read_manifest(folder)["digest"]
    return GenerationReport(folder, len(todo), n - len(todo), elapsed, digest)


def _check_sim_tasks(tasks: tuple[str, ...]) -> None:
    """Every recipe task must be a task of the simulated cell (imported only here)."""
    import segdmp.sim

    unknown = sorted(set(tasks) - set(segdmp.sim.TASKS))
    if unknown:
        raise DatasetError(
            f"the recipe uses tasks {unknown} that segdmp.sim does not know "
            f"(segdmp.sim.TASKS = {list(segdmp.sim.TASKS)})"
        )


def _ignore_sigint() -> None:
    # Workers leave Ctrl-C to the parent, which stops the pool cleanly.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _previous_entries(folder: Path, header: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Entries of an existing manifest of the same split; an error if it is another split."""
    if not (folder / "manifest.json").exists():
        return {}
    manifest = read_manifest(folder)
    for key in ("dataset", "split", "seed", "generator", "recipe_digest"):
        if manifest.get(key) != header[key]:
            raise DatasetError(
                f"{folder / 'manifest.json'}: this folder holds a split made with "
                f"{key}={manifest.get(key)!r}, not {header[key]!r}; use another --out or "
                "remove the folder"
            )
    return {entry["file"]: entry for entry in manifest["files"]}


def _verified_entry(
    folder: Path, spec: DemonstrationSpec, known: dict[str, Any] | None, generator: str
) -> dict[str, Any] | None:
    """The manifest entry of a file already on disk and verified, else None."""
    path = folder / spec.file_name
    if not path.is_file():
        return None
    if known is not None and known.get("spec") == spec.to_dict():
        if file_sha256(path) == known["sha256"]:
            return known
        return None
    try:
        demo = Demonstration.load(path)
    except DemonstrationError:
        return None
    if demo.metadata.get("dataset_spec") != spec.to_dict():
        return None
    if demo.metadata.get("generator") != generator:
        return None
    return _entry(path.name, path.read_bytes(), demo, spec)


def _entry(name: str, data: bytes, demo: Demonstration, spec: DemonstrationSpec) -> dict:
    iv = demo.insertion_intervals
    return {
        "file": name,
        "sha256": hashlib.sha256(data).hexdigest(),
        "bytes": len(data),
        "task": spec.task,
        "n_samples": demo.n_samples,
        "n_insertions": 0 if iv is None else int(len(iv)),
        "spec": spec.to_dict(),
    }


def _make_one(
    item: tuple[DemonstrationSpec, Path, Teach | None, str, tuple[str, ...]],
) -> dict[str, Any]:
    """Make, label and write one demonstration; return its manifest entry."""
    from segdmp._atomic import atomic_write_bytes

    spec, folder, teach, generator, dropped_fields = item
    if teach is None:
        from segdmp.sim import teach  # the simulated cell: pybullet, imported only here
    demo = teach(
        spec.task,
        seed=spec.demonstrator_seed,
        goal_offset_m=spec.goal_offset_m,
        goal_yaw_rad=spec.goal_yaw_rad,
        style=None,
    )
    if not isinstance(demo, Demonstration):
        raise TypeError(f"teach({spec.task!r}) returned {type(demo).__name__}, not Demonstration")
    for field in ("force_N", "torque_Nm", "linear_velocity_mps", "insertion_intervals"):
        if getattr(demo, field) is None:
            raise DemonstrationError(
                f"teach({spec.task!r}, seed={spec.demonstrator_seed}) gave no '{field}'; "
                "a dataset demonstration needs F/T, velocity and insertion labels"
            )
    metadata = dict(demo.metadata, dataset_spec=spec.to_dict(), generator=generator)
    dropped = {name: None for name in dropped_fields}
    demo = demo.replace(metadata=metadata, source=str(folder / spec.file_name), **dropped)
    data = demo.to_bytes()
    atomic_write_bytes(folder / spec.file_name, data)
    return _entry(spec.file_name, data, demo, spec)
