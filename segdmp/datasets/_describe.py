"""The measured facts of a dataset split, as its datasheet (``datasets/README.md``) quotes them.

:func:`describe_split` reads one split folder (``manifest.json`` and its ``.npz`` files) and
returns a JSON-friendly dict: sizes, durations, tasks, insertions, teaching outcomes and the
eq. 15 window labels the CNN trains on. ``segdmp dataset describe`` prints it, so the datasheet
can cite a command instead of hand-typed numbers.

Keys of the returned dict (times in seconds, rounded to 3 decimals; rates to 4):

=========================== ==================================================================
key                         meaning
=========================== ==================================================================
``dataset``, ``split``      from the manifest (``None`` for a list of demonstrations)
``folder``                  the split folder (``None`` for a list of demonstrations)
``generator``               ``"segdmp.sim"`` or ``"synthetic"``, from the manifest
``digest``                  the manifest's checksum of the whole split
``on_disk``                 every listed file is present (otherwise only the manifest's facts)
``n_demonstrations``        demonstrations listed
``n_files``, ``n_missing``  files listed, and how many of them are not on disk
``bytes_on_disk``           total size of the listed files that are on disk
``bytes_listed``            total size the manifest records for its files
``by_task``                 ``{task: count}``
``with_insertion``          demonstrations with at least one insertion
``n_insertions``            insertions over all demonstrations
``duration_s``              ``min`` / ``median`` / ``max`` of the demonstration durations
``insertion_duration_s``    ``min`` / ``median`` / ``p90`` / ``max`` over every insertion
                            (``None`` without insertions)
``teaching_success_rate``   share of demonstrations with ``metadata["outcome"]["success"]``
                            true (``None`` when no demonstration records an outcome)
``wiggles``                 mean of ``metadata["wiggles"]`` (``None`` when none records it)
``windows``                 ``positive`` / ``negative`` / ``undefined`` counts of the eq. 15
                            labels (:mod:`segdmp.cnn._windows`: 1000-sample windows, stride 10)
=========================== ==================================================================

A one-folder dataset such as ``pick-place-v1`` (``npz/``, ``csv/`` and one manifest) is
described as the single split its manifest names (``"all"``): the demonstrations are the
``.npz`` recordings, while ``n_files``, ``n_missing`` and the byte counts cover every listed file.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from segdmp.data import SAMPLE_RATE_HZ, Demonstration
from segdmp.datasets._load import SplitFiles
from segdmp.datasets._manifest import read_manifest

__all__ = ["describe_split", "format_split_description"]

_SECONDS_DECIMALS = 3
_RATE_DECIMALS = 4


def _seconds(value: float) -> float:
    return round(float(value), _SECONDS_DECIMALS)


def _spread_s(values: Sequence[float], p90: bool = False) -> dict[str, float] | None:
    """``min`` / ``median`` (/ ``p90``) / ``max`` of ``values`` in seconds, or None if empty."""
    if len(values) == 0:
        return None
    array = np.asarray(values, dtype=float)
    spread = {"min": _seconds(array.min()), "median": _seconds(np.median(array))}
    if p90:
        spread["p90"] = _seconds(np.percentile(array, 90))
    spread["max"] = _seconds(array.max())
    return spread


def _intervals(demo: Demonstration) -> np.ndarray:
    """The demonstration's insertions as a (K, 2) int array (K = 0 when it has none)."""
    if demo.insertion_intervals is None:
        return np.zeros((0, 2), dtype=np.int64)
    return np.asarray(demo.insertion_intervals, dtype=np.int64).reshape(-1, 2)


def _data_facts(
    demos: Iterable[Demonstration], n_demos: int, progress: bool, desc: str
) -> dict[str, Any]:
    """The facts that need the demonstrations themselves (one pass, one file in memory)."""
    from segdmp.cnn import _windows as windows  # the eq. 15 labels (imports torch)

    if progress:
        from tqdm.auto import tqdm

        demos = tqdm(demos, total=n_demos, desc=desc, unit="demo")
    durations_s, insertion_durations_s, tasks = [], [], Counter()
    with_insertion = 0
    successes, n_with_outcome = 0, 0
    wiggles = []
    label_counts = {"positive": 0, "negative": 0, "undefined": 0}
    for demo in demos:
        durations_s.append(demo.duration_s)
        tasks[str(demo.metadata.get("task", "unknown"))] += 1
        intervals = _intervals(demo)
        with_insertion += int(len(intervals) > 0)
        insertion_durations_s.extend((intervals[:, 1] - intervals[:, 0]) / SAMPLE_RATE_HZ)
        outcome = demo.metadata.get("outcome")
        if isinstance(outcome, dict) and "success" in outcome:
            n_with_outcome += 1
            successes += bool(outcome["success"])
        if demo.metadata.get("wiggles") is not None:
            wiggles.append(float(demo.metadata["wiggles"]))
        starts = windows.window_starts(demo.n_samples)
        labels, _ = windows.window_labels(starts, intervals)
        label_counts["positive"] += int(np.count_nonzero(labels == 1))
        label_counts["negative"] += int(np.count_nonzero(labels == 0))
        label_counts["undefined"] += int(np.count_nonzero(labels == -1))
    n_described = len(durations_s)
    return {
        "n_demonstrations": n_described,
        "duration_s": _spread_s(durations_s),
        "by_task": dict(sorted(tasks.items())),
        "with_insertion": with_insertion,
        "n_insertions": len(insertion_durations_s),
        "insertion_duration_s": _spread_s(insertion_durations_s, p90=True),
        "teaching_success_rate": (
            round(successes / n_described, _RATE_DECIMALS) if n_with_outcome else None
        ),
        "wiggles": round(float(np.mean(wiggles)), 3) if wiggles else None,
        "windows": label_counts,
    }


def _describe_folder(folder: Path, verify: bool, progress: bool) -> dict[str, Any]:
    manifest = read_manifest(folder)
    entries = manifest["files"]
    n_demos = len([e for e in entries if e.get("kind", "npz") == "npz"])
    paths = [folder / e["file"] for e in entries]
    present = [path.is_file() for path in paths]
    sizes_on_disk = [path.stat().st_size for path, ok in zip(paths, present, strict=True) if ok]
    description: dict[str, Any] = {
        "dataset": manifest["dataset"],
        "split": manifest.get("split"),
        "folder": str(folder),
        "generator": manifest.get("generator"),
        "digest": manifest["digest"],
        "on_disk": all(present),
        "n_demonstrations": n_demos,
        "n_files": len(entries),
        "n_missing": present.count(False),
        "bytes_on_disk": sum(sizes_on_disk),
    }
    if all(e.get("bytes") is not None for e in entries):
        description["bytes_listed"] = sum(int(e["bytes"]) for e in entries)
    if not description["on_disk"]:
        # Published checksums only (or a partly deleted split): what the manifest records.
        summaries = [d.get("summary") or {} for d in manifest["demonstrations"]]
        if summaries and all(s.get("task") is not None for s in summaries):
            tasks = Counter(str(s["task"]) for s in summaries)
            description["by_task"] = dict(sorted(tasks.items()))
        if summaries and all(s.get("n_insertions") is not None for s in summaries):
            description["with_insertion"] = sum(int(s["n_insertions"]) > 0 for s in summaries)
            description["n_insertions"] = sum(int(s["n_insertions"]) for s in summaries)
        return description
    demos = SplitFiles(folder, verify=verify)
    desc = f"describe {manifest['dataset']}/{description['split']}"
    description.update(_data_facts(demos, len(demos), progress, desc))
    return description


def describe_split(
    demos_or_folder: str | Path | Sequence[Demonstration],
    *,
    verify: bool = True,
    progress: bool = False,
) -> dict[str, Any]:
    """The measured facts of one dataset split, for its datasheet.

    Parameters
    ----------
    demos_or_folder : path or sequence of Demonstration
        A split folder (holds ``manifest.json`` and the ``.npz`` files it lists, as made by
        ``segdmp dataset generate``), a one-folder dataset, or demonstrations already
        in memory (then the manifest's keys are ``None`` or left out).
    verify : bool
        Check every file's sha256 against the manifest before describing it.
    progress : bool
        Show a tqdm bar over the demonstrations.

    Returns
    -------
    dict
        JSON-friendly; the keys are listed in :mod:`segdmp.datasets._describe`. When a listed
        file is not on disk (e.g. a split published as checksums only), ``on_disk`` is False
        and only the manifest's facts are given (``n_demonstrations``, ``n_missing``, sizes,
        and ``by_task`` / ``with_insertion`` when the manifest records them).

    Raises
    ------
    DatasetError
        The folder has no valid manifest, or a file's checksum differs from it (``verify``).
    segdmp.data.DemonstrationError
        A file is not a valid demonstration.

    Examples
    --------
    >>> facts = segdmp.datasets.describe_split("datasets/insertion-v1/test")  # doctest: +SKIP
    >>> facts["windows"]  # doctest: +SKIP
    {'positive': ..., 'negative': ..., 'undefined': ...}
    """
    if isinstance(demos_or_folder, (str, Path)):
        return _describe_folder(Path(demos_or_folder), verify=verify, progress=progress)
    demos = list(demos_or_folder)
    if not all(isinstance(d, Demonstration) for d in demos):
        raise TypeError("describe_split needs a folder or a sequence of Demonstration")
    description: dict[str, Any] = {
        "dataset": None,
        "split": None,
        "folder": None,
        "on_disk": True,
    }
    description.update(_data_facts(demos, len(demos), progress, "describe"))
    return description


def _megabytes(n_bytes: int) -> str:
    return f"{n_bytes / 1e6:.1f} MB"


def _spread_text(spread: dict[str, float] | None) -> str:
    if spread is None:
        return "-"
    return ", ".join(f"{name} {value:.3f}" for name, value in spread.items()) + " s"


def format_split_description(description: dict[str, Any]) -> str:
    """A compact, readable table of a :func:`describe_split` result (several lines)."""
    title = f"{description.get('dataset')}/{description.get('split')}"
    if description.get("folder"):
        title += f"  ({description['folder']})"
    rows: list[tuple[str, str]] = []
    n_demos = description["n_demonstrations"]
    if "n_files" in description:
        if description["on_disk"]:
            files = f"{description['n_files']} files, {_megabytes(description['bytes_on_disk'])}"
        else:
            sizes = []
            if description["bytes_on_disk"]:
                sizes.append(f"{_megabytes(description['bytes_on_disk'])} present")
            if "bytes_listed" in description:
                sizes.append(f"{_megabytes(description['bytes_listed'])} listed")
            files = (
                f"NOT ON DISK: {description['n_missing']} of {description['n_files']} files "
                f"missing{' (' + ', '.join(sizes) + ')' if sizes else ''}; "
                "facts from the manifest only"
            )
        rows.append(("files", files))
    rows.append(("demonstrations", str(n_demos)))
    if "by_task" in description:
        rows.append(("tasks", ", ".join(f"{t} {c}" for t, c in description["by_task"].items())))
    if "with_insertion" in description:
        rows.append(
            (
                "with insertion",
                f"{description['with_insertion']} ({description['n_insertions']} insertions)",
            )
        )
    if "duration_s" in description:
        rows.append(("duration", _spread_text(description["duration_s"])))
        rows.append(("insertion duration", _spread_text(description["insertion_duration_s"])))
        rate = description["teaching_success_rate"]
        rows.append(("teaching success", "-" if rate is None else f"{rate:.4f}"))
        wiggles = description["wiggles"]
        rows.append(("wiggles (mean)", "-" if wiggles is None else f"{wiggles:.3f}"))
        counts = description["windows"]
        from segdmp.cnn import _windows as windows

        rows.append(
            (
                "windows (eq. 15)",
                f"{counts['positive']} positive, {counts['negative']} negative, "
                f"{counts['undefined']} undefined ({windows.WINDOW_SAMPLES} samples, "
                f"stride {windows.WINDOW_STRIDE})",
            )
        )
    if description.get("digest"):
        rows.append(("digest", f"{description['digest'][:16]}..."))
    width = max(len(name) for name, _ in rows)
    return "\n".join([title] + [f"  {name:<{width}}  {value}" for name, value in rows])
