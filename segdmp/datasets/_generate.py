"""Resumable, deterministic generation of a dataset split, spread over Dask workers.

Each demonstration is a task, :func:`make_demonstration`: a pure function of the recipe, the
split, its index and the master seed, which teaches it (trying the recipe's next attempt when
one is rejected), labels it and returns the *bytes* of its files with their summary. The
client (the process that called :func:`generate`) writes every file with an atomic rename,
records it in a journal, and writes the manifest last, in index order. Hence:

- the files and the manifest are byte-identical whatever the number of workers, and whether
  they run in this process, on a local cluster or on remote machines (a remote worker needs no
  shared file system: its results come back to the client);
- an interrupted run (Ctrl-C, SIGTERM, a killed job) leaves only complete files, and the next
  run skips every demonstration whose files are on disk and verified: listed in the manifest
  with the same sha256, or recorded in the journal of the unfinished run with the same spec
  and sha256. A file in neither (edited, copied in, or written by something else) is made
  again, never trusted; left-over temporary files are removed;
- a worker that dies is replaced and its task run again (see :mod:`segdmp._parallel`), and a
  result is written once, when it reaches the client;
- a manifest already in the folder is the published record and is never changed, only
  extended by demonstrations it does not list. When regenerated files have other bytes than
  it lists (another environment), it stays as it is, the journal keeps what was made, and
  :func:`segdmp.datasets.verify` tells whether the demonstrations are the same within
  tolerance. So regenerating a split published as checksums only (``insertion-v1/train``)
  and then verifying it proves the files are, or are not, the published ones.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from segdmp._atomic import atomic_write_bytes, check_writable_folder
from segdmp.data import Demonstration
from segdmp.datasets._manifest import (
    MANIFEST_NAME,
    DatasetError,
    Journal,
    demonstration_summary,
    file_sha256,
    read_journal,
    read_manifest,
    write_manifest,
)
from segdmp.datasets._recipe import DatasetRecipe, DemonstrationSpec, check_split, get_recipe

__all__ = [
    "generate",
    "GenerationReport",
    "MadeDemonstration",
    "make_demonstration",
    "split_folder",
    "SIM_GENERATOR",
    "SYNTHETIC_GENERATOR",
]

SIM_GENERATOR = "segdmp.sim"
SYNTHETIC_GENERATOR = "synthetic"

Teach = Callable[..., Demonstration]


@dataclasses.dataclass(frozen=True)
class GenerationReport:
    """What one call of :func:`generate` did.

    Attributes
    ----------
    folder : Path
        The split folder (holds the files and ``manifest.json``).
    generated, skipped : int
        Demonstrations made in this run, and ones already on disk and verified.
    elapsed_s : float
        Wall time of this run.
    digest : str
        The split's digest from the manifest.
    where : str
        Where the tasks ran (this process, a local cluster, a scheduler's address).
    differ_from_published : list of str
        Demonstration files whose bytes differ from the manifest that was already in the
        folder (kept as published); :func:`segdmp.datasets.verify` classifies them.
    """

    folder: Path
    generated: int
    skipped: int
    elapsed_s: float
    digest: str
    where: str = "this process"
    differ_from_published: tuple[str, ...] = ()

    @property
    def seconds_per_demo(self) -> float:
        """Wall seconds per generated demonstration (nan when none was generated)."""
        return self.elapsed_s / self.generated if self.generated else float("nan")


@dataclasses.dataclass(frozen=True)
class MadeDemonstration:
    """What a task returns to the client: the bytes of its files and its manifest facts."""

    index: int
    files: dict[str, bytes]  # relative path -> bytes, in the spec's kind order
    kinds: dict[str, str]  # relative path -> kind
    record: dict[str, Any]
    summary: dict[str, Any]


def split_folder(dataset: str, split: str, root: str | Path) -> Path:
    """The folder of ``split`` of ``dataset`` under the dataset folder ``root``."""
    return get_recipe(dataset).split_folder(Path(root), split)


def _sim_teach(task: str, style=None, **kwargs) -> Demonstration:
    """:func:`segdmp.sim.teach` with the style given as data (imported only in the worker).

    In Bullet's own contact breaking threshold unless the spec names one: the cell that
    ``insertion-v1`` and ``pick-place-v1`` were made in, which their checksums pin.
    """
    from segdmp.sim import BULLET_CONTACT_BREAKING_THRESHOLD_M, DemonstratorStyle, teach

    kwargs.setdefault("contact_breaking_threshold_m", BULLET_CONTACT_BREAKING_THRESHOLD_M)
    return teach(task, style=None if style is None else DemonstratorStyle(**style), **kwargs)


def make_demonstration(
    recipe: DatasetRecipe,
    split: str,
    index: int,
    seed: int,
    teach: Teach | None,
    generator: str,
) -> MadeDemonstration:
    """Teach, label and serialise demonstration ``index``: one task of :func:`generate`.

    Pure: depends only on its arguments. Writes nothing (the caller writes the files).

    Raises
    ------
    DatasetError
        When the recipe rejects every attempt.
    """
    teach_function = _sim_teach if teach is None else teach
    rejected: list[dict[str, Any]] = []
    for attempt in range(recipe.max_attempts):
        spec = recipe.spec(split, index, seed, attempt)
        demo = teach_function(**spec.teach)
        if not isinstance(demo, Demonstration):
            raise TypeError(
                f"teach({spec.task!r}) returned {type(demo).__name__}, not Demonstration"
            )
        reason = recipe.rejection(demo)
        if reason is None:
            return _serialise(recipe, spec, recipe.label(demo, spec, generator, rejected))
        rejected.append(dict(reason, attempt=attempt))
    raise DatasetError(
        f"{recipe.name} {split} {index}: no acceptable demonstration in "
        f"{recipe.max_attempts} attempts ({rejected})"
    )


def _serialise(recipe: DatasetRecipe, spec: DemonstrationSpec, demo: Demonstration):
    extra = recipe.extra_files(demo, spec)
    files, kinds = {}, {}
    for kind, relative in spec.files.items():
        files[relative] = demo.to_bytes() if kind == "npz" else extra[kind]
        kinds[relative] = kind
    record = dict(demo.metadata["dataset_spec"])
    return MadeDemonstration(spec.index, files, kinds, record, demonstration_summary(demo))


def generate(
    dataset: str,
    split: str,
    *,
    out: str | Path,
    n: int | None = None,
    seed: int = 0,
    jobs: int = 1,
    scheduler: str | None = None,
    teach: Teach | None = None,
    generator: str | None = None,
    progress: bool = False,
) -> GenerationReport:
    """Generate demonstrations ``0 .. n-1`` of ``split`` into the split folder under ``out``.

    Parameters
    ----------
    dataset : str
        A recipe name, e.g. ``"insertion-v1"`` or ``"pick-place-v1"``.
    split : str
        One of the recipe's splits (``"all"`` for ``pick-place-v1``).
    out : path
        The dataset folder; the split goes to ``recipe.split_folder(out, split)``. Required:
        the kit's own ``datasets/`` is written only when it is named here.
    n : int, optional
        Number of demonstrations; the recipe's size of the split by default, at most
        ``recipe.max_demonstrations``.
    seed : int
        Master seed; demonstration ``i`` depends only on ``(split, i, seed)``.
    jobs : int
        Worker processes of an embedded local Dask cluster (1 = in this process).
    scheduler : str, optional
        Address of an existing Dask scheduler (default ``DASK_SCHEDULER_ADDRESS`` when set).
    teach : callable, optional
        ``teach(task, seed=, goal_offset_m=, goal_yaw_rad=, style=) -> Demonstration``;
        default :func:`segdmp.sim.teach` (imported only in the workers). Workers must be able
        to import it (a module-level function).
    generator : str, optional
        Name recorded in the manifest; ``"segdmp.sim"`` for the default ``teach``, else the
        function's qualified name unless given.
    progress : bool
        Show a tqdm progress bar.

    Raises
    ------
    DatasetError
        When ``out`` cannot be written, or the folder already holds another split (other seed,
        recipe or generator).
    segdmp._parallel.ClusterError
        When no scheduler answers at ``scheduler``.
    """
    from segdmp._parallel import WorkPool

    recipe = get_recipe(dataset)
    size = check_split(recipe, split)
    n = size if n is None else n
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= recipe.max_demonstrations:
        raise ValueError(
            f"n must be an integer in [1, {recipe.max_demonstrations}] for {recipe.name}, got {n!r}"
        )
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if generator is None:
        generator = SIM_GENERATOR if teach is None else _qualified_name(teach)

    folder = recipe.split_folder(Path(out), split)
    _check_writable(folder)
    header = {
        "dataset": recipe.name,
        "split": split,
        "seed": int(seed),
        "generator": generator,
        "recipe_digest": recipe.digest(),
    }
    published = _published_manifest(folder, header)
    journal_entries = read_journal(folder, header)
    _remove_temporary_files(folder)

    listed = _listed_entries(published)
    published_sha = {e["file"]: e["sha256"] for e in published["files"]} if published else {}
    entries: dict[int, dict[str, Any]] = {}
    todo: list[int] = []
    for index in range(n):
        spec = recipe.spec(split, index, seed)
        entry = _verified_entry(folder, spec, journal_entries.get(index), listed.get(index))
        if entry is None:
            todo.append(index)
        else:
            entries[index] = entry

    pool = WorkPool(jobs=jobs, scheduler=scheduler)
    start = time.perf_counter()
    journal = Journal(folder, header)
    try:
        with pool if todo else contextlib.nullcontext(pool):
            arguments = [(recipe, split, index, seed, teach, generator) for index in todo]
            results = pool.map_unordered(
                make_demonstration,
                arguments,
                progress=progress,
                desc=f"{recipe.name}/{split}",
                unit="demo",
            )
            for _, made in results:
                entry = _write(folder, made)
                journal.append(entry)
                entries[made.index] = entry
    except BaseException:
        journal.close()
        _remove_temporary_files(folder)
        raise
    elapsed = time.perf_counter() - start

    differ = tuple(
        sorted(
            file["file"]
            for entry in entries.values()
            for file in entry["files_detail"]
            if file["file"] in published_sha and published_sha[file["file"]] != file["sha256"]
        )
    )
    if differ:
        journal.close()  # the journal keeps what was made here; the published record stays
        digest = published["digest"]
    elif published is not None and set(entries) <= set(listed):
        journal.remove()
        digest = published["digest"]
    else:
        manifest = _manifest(recipe, header, published, entries)
        write_manifest(folder, manifest)
        journal.remove()
        digest = read_manifest(folder)["digest"]
    where = pool.describe() if todo else "no worker (nothing to make)"
    return GenerationReport(folder, len(todo), n - len(todo), elapsed, digest, where, differ)


def _qualified_name(function: Callable) -> str:
    inner = getattr(function, "func", function)  # a functools.partial names its function
    module = getattr(inner, "__module__", None) or "unknown"
    return f"{module}.{getattr(inner, '__qualname__', type(inner).__name__)}"


def _check_writable(folder: Path) -> None:
    """Refuse, before any work, a folder that cannot be created or written."""
    try:
        check_writable_folder(folder)
        folder.mkdir(parents=True, exist_ok=True)
    except (ValueError, OSError) as err:
        message = str(err) if isinstance(err, ValueError) else f"{folder}: {err.strerror}"
        raise DatasetError(message.replace("cannot write", "cannot write the dataset")) from None


def _remove_temporary_files(folder: Path) -> None:
    for stale in [*folder.glob(".*.tmp"), *folder.glob("*/.*.tmp")]:  # a killed writer's
        with contextlib.suppress(OSError):
            stale.unlink()


def _published_manifest(folder: Path, header: dict[str, Any]) -> dict[str, Any] | None:
    """The manifest already in the folder, if any; an error if it is another split."""
    if not (folder / MANIFEST_NAME).exists():
        return None
    manifest = read_manifest(folder)
    for key, value in header.items():
        if manifest.get(key) != value:
            raise DatasetError(
                f"{folder / MANIFEST_NAME}: this folder holds a split made with "
                f"{key}={manifest.get(key)!r}, not {value!r}; use another --out or "
                "remove the folder"
            )
    return manifest


def _listed_entries(published: dict[str, Any] | None) -> dict[int, dict[str, Any]]:
    """The published demonstrations by index, each with its file entries."""
    if published is None:
        return {}
    by_index: dict[int, list[dict[str, Any]]] = {}
    for file in published["files"]:
        by_index.setdefault(int(file["index"]), []).append(file)
    return {
        int(entry["index"]): dict(entry, files_detail=by_index.get(int(entry["index"]), []))
        for entry in published["demonstrations"]
    }


def _verified_entry(
    folder: Path, spec: DemonstrationSpec, *candidates: dict[str, Any] | None
) -> dict[str, Any] | None:
    """The first candidate entry (journal, manifest) whose files are on disk, made for this
    spec and with the recorded sha256; None when there is none (the demonstration is made)."""
    names = list(spec.files.values())
    if not all((folder / name).is_file() for name in names):
        return None
    for entry in candidates:
        if entry is None or [f["file"] for f in entry["files_detail"]] != names:
            continue
        record = entry.get("spec")
        if record is None:  # a first-format pick-place manifest: the file names its spec
            record = _file_record(folder / spec.file_name)
        if not _same_demonstration(record, spec):
            continue
        if all(file_sha256(folder / f["file"]) == f["sha256"] for f in entry["files_detail"]):
            return entry
    return None


def _same_demonstration(record: dict[str, Any] | None, spec: DemonstrationSpec) -> bool:
    # The identity of a demonstration; the rest of its record (attempt, rejected attempts)
    # follows from it and the recipe, which the manifest header pins.
    if not isinstance(record, dict):
        return False
    keys = [k for k in ("dataset", "split", "index", "seed") if k in spec.record]
    return all(record.get(k) == spec.record[k] for k in keys)


def _file_record(path: Path) -> dict[str, Any] | None:
    from segdmp.data import DemonstrationError

    try:
        return Demonstration.load(path).metadata.get("dataset_spec")
    except DemonstrationError:
        return None


def _write(folder: Path, made: MadeDemonstration) -> dict[str, Any]:
    files = []
    for relative, data in made.files.items():
        atomic_write_bytes(folder / relative, data)
        files.append(
            {
                "file": relative,
                "sha256": hashlib.sha256(data).hexdigest(),
                "bytes": len(data),
                "index": made.index,
                "kind": made.kinds[relative],
            }
        )
    return {
        "index": made.index,
        "spec": made.record,
        "summary": made.summary,
        "files": [f["file"] for f in files],
        "files_detail": files,
    }


def _manifest(
    recipe: DatasetRecipe,
    header: dict[str, Any],
    published: dict[str, Any] | None,
    entries: dict[int, dict[str, Any]],
) -> dict[str, Any]:
    """The manifest of the published entries plus the ones made or verified here."""
    from segdmp._environment import provenance

    # listed entries stay as published; entries made or verified here are added
    chosen = {**entries, **_listed_entries(published)}
    demonstrations = {
        index: {k: entry[k] for k in ("index", "spec", "summary", "files")}
        for index, entry in chosen.items()
    }
    files = {index: entry["files_detail"] for index, entry in chosen.items()}
    order = sorted(demonstrations)
    return dict(
        header,
        recipe=recipe.to_dict(),
        environment=provenance() if published is None else published.get("environment"),
        n_demonstrations=len(order),
        demonstrations=[demonstrations[i] for i in order],
        files=[file for i in order for file in files[i]],
    )
