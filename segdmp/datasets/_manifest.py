"""The manifest of one generated split, the summary of a demonstration, and verification.

``manifest.json`` in a split folder (UTF-8 JSON, keys sorted, no times and no host names, so
regenerating a split in the same environment reproduces the manifest byte for byte):

==================== ==================================================================
key                  meaning
==================== ==================================================================
``format``           ``"segdmp-dataset-manifest/2"``
``dataset``          dataset name (a key of :data:`segdmp.datasets.RECIPES`)
``split``            e.g. ``"train"``, ``"val"``, ``"test"``; ``"all"`` for one-folder sets
``seed``             the master seed given to ``segdmp dataset generate``
``generator``        ``"segdmp.sim"`` (the simulated cell) or ``"synthetic"``
``recipe``           the full recipe; ``recipe_digest`` is the sha256 of its canonical JSON
``environment``      :func:`segdmp._environment.provenance` of the generating process
                     (Python, platform, versions of the packages that change numbers)
``n_demonstrations`` demonstrations listed
``demonstrations``   per demonstration: ``index``, ``spec`` (the generator's arguments),
                     ``summary`` (:func:`demonstration_summary`) and its ``files``
``files``            per file: ``file`` (relative path), ``sha256``, ``bytes``, ``index`` of
                     its demonstration, ``kind`` (``npz``, or ``csv`` for pose logs)
``digest``           sha256 over the lines ``"<sha256>  <file>\\n"`` of all files, in order: one
                     checksum for the whole split (the CNN's training-data checksum)
==================== ==================================================================

Manifests of the first format (``segdmp-dataset-manifest/1``, no ``environment`` and no
``demonstrations``; per file ``task``, ``n_samples``, ``n_insertions`` and ``spec``) are read
too: :func:`read_manifest` returns every manifest in the shape above.

Why a summary: contact simulation amplifies the last bit of a floating-point sum, so the same
demonstration made on another machine, or with other versions of numpy or pybullet, has other
bytes. Its stable facts (task, length, insertion intervals, outcome, final depth, peak force)
agree within the tolerances below; :func:`verify` tells the three cases apart.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from segdmp._atomic import atomic_write_text
from segdmp.data import SAMPLE_RATE_HZ, Demonstration, DemonstrationError

__all__ = [
    "MANIFEST_NAME",
    "MANIFEST_FORMAT",
    "DatasetError",
    "FileCheck",
    "VerifyReport",
    "SAME_BYTES",
    "WITHIN_TOLERANCE",
    "DIFFERENT",
    "MISSING",
    "N_SAMPLES_RELATIVE_TOLERANCE",
    "INTERVAL_TOLERANCE_S",
    "FINAL_DEPTH_TOLERANCE_MM",
    "PEAK_FORCE_RELATIVE_TOLERANCE",
    "PEAK_FORCE_TOLERANCE_N",
    "compare_summaries",
    "demonstration_summary",
    "file_sha256",
    "files_digest",
    "read_manifest",
    "write_manifest",
    "verify",
]

MANIFEST_NAME = "manifest.json"
MANIFEST_FORMAT = "segdmp-dataset-manifest/2"
_FIRST_FORMAT = "segdmp-dataset-manifest/1"
_REQUIRED_KEYS = ("format", "dataset", "seed", "recipe_digest", "files")

# What a regenerated demonstration may differ by and still be "the same demonstration".
N_SAMPLES_RELATIVE_TOLERANCE = 0.10
"""Length: the simulated human acts when thresholds are crossed (a part at rest for 0.3 s,
fingers that stopped), so a last-bit difference moves each later event by a few control steps,
and the moves add up over a demonstration."""
INTERVAL_TOLERANCE_S = 1.0
"""Each bound of an insertion interval (first part-fixture contact, release), for the same
reason; a second insertion or a missing one is a difference, not a tolerance."""
FINAL_DEPTH_TOLERANCE_MM = 1.0
"""A seated part rests on its seat, so its depth is stable to well under a millimetre; a part
left half-way differs by several millimetres (the seats are 12-25 mm deep)."""
PEAK_FORCE_RELATIVE_TOLERANCE = 0.30
PEAK_FORCE_TOLERANCE_N = 2.0
"""Peak contact force: the most chaotic figure (an impact's peak depends on the step it falls
in); it agrees within 30 % or 2 N, whichever is larger."""

SAME_BYTES = "same bytes"
WITHIN_TOLERANCE = "within tolerance"
DIFFERENT = "different"
MISSING = "missing"


class DatasetError(ValueError):
    """A dataset folder, manifest or file is missing or wrong; the message names the file."""


def file_sha256(path: str | Path) -> str:
    """sha256 (hex) of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def files_digest(entries: Iterable[Mapping[str, Any]]) -> str:
    """One sha256 for a list of manifest file entries (order matters)."""
    text = "".join(f"{e['sha256']}  {e['file']}\n" for e in entries)
    return hashlib.sha256(text.encode()).hexdigest()


# -- the summary of a demonstration -----------------------------------------------------------


def demonstration_summary(demo: Demonstration) -> dict[str, Any]:
    """The stable facts of a demonstration, as a manifest records them.

    Keys: ``task``, ``n_samples``, ``n_insertions``, ``insertion_intervals`` (``[start, end)``
    sample indices), and from ``metadata["outcome"]`` when the generator records one:
    ``success``, ``failure``, ``final_depth_mm``, ``peak_force_N`` (None otherwise).
    """
    if demo.insertion_intervals is None:
        intervals = np.zeros((0, 2), dtype=np.int64)
    else:
        intervals = np.asarray(demo.insertion_intervals, dtype=np.int64).reshape(-1, 2)
    outcome = demo.metadata.get("outcome")
    outcome = outcome if isinstance(outcome, Mapping) else {}
    return {
        "task": demo.metadata.get("task"),
        "n_samples": demo.n_samples,
        "n_insertions": int(len(intervals)),
        "insertion_intervals": intervals.tolist(),
        "success": outcome.get("success"),
        "failure": outcome.get("failure"),
        "final_depth_mm": outcome.get("final_depth_mm"),
        "peak_force_N": outcome.get("peak_force_N"),
    }


def compare_summaries(
    made: Mapping[str, Any], published: Mapping[str, Any]
) -> tuple[str, list[str]]:
    """Whether two summaries describe the same demonstration, and how they differ.

    Only facts present (not None) in both are compared: the first manifest format records
    ``task``, ``n_samples`` and ``n_insertions`` only.

    Returns
    -------
    verdict : {"within tolerance", "different"}
    reasons : list of str
        One phrase per fact that differs, e.g. ``"3539 samples, published 3538: within
        tolerance"`` or ``"n_insertions 1 vs 0: different"``.
    """
    reasons: list[str] = []
    different = False

    def both(key: str) -> bool:
        return made.get(key) is not None and published.get(key) is not None

    for key in ("task", "n_insertions", "success", "failure"):
        if key in made and key in published and made.get(key) != published.get(key):
            reasons.append(f"{key} {made.get(key)!r} vs {published.get(key)!r}: different")
            different = True
    if both("n_samples") and made["n_samples"] != published["n_samples"]:
        a, b = int(made["n_samples"]), int(published["n_samples"])
        ok = abs(a - b) <= N_SAMPLES_RELATIVE_TOLERANCE * b
        reasons.append(f"{a} samples, published {b}: {_word(ok)}")
        different |= not ok
    if (
        both("insertion_intervals")
        and made["insertion_intervals"] != published["insertion_intervals"]
    ):
        a, b = np.asarray(made["insertion_intervals"]), np.asarray(published["insertion_intervals"])
        ok = a.shape == b.shape and bool(
            np.all(np.abs(a - b) <= INTERVAL_TOLERANCE_S * SAMPLE_RATE_HZ)
        )
        reasons.append(f"insertion {a.tolist()}, published {b.tolist()}: {_word(ok)}")
        different |= not ok
    if both("final_depth_mm") and made["final_depth_mm"] != published["final_depth_mm"]:
        a, b = float(made["final_depth_mm"]), float(published["final_depth_mm"])
        ok = abs(a - b) <= FINAL_DEPTH_TOLERANCE_MM
        reasons.append(f"final depth {a:.2f} mm, published {b:.2f} mm: {_word(ok)}")
        different |= not ok
    if both("peak_force_N") and made["peak_force_N"] != published["peak_force_N"]:
        a, b = float(made["peak_force_N"]), float(published["peak_force_N"])
        ok = abs(a - b) <= max(PEAK_FORCE_TOLERANCE_N, PEAK_FORCE_RELATIVE_TOLERANCE * abs(b))
        reasons.append(f"peak force {a:.2f} N, published {b:.2f} N: {_word(ok)}")
        different |= not ok
    return (DIFFERENT if different else WITHIN_TOLERANCE), reasons


def _word(ok: bool) -> str:
    return WITHIN_TOLERANCE if ok else DIFFERENT


# -- reading and writing ----------------------------------------------------------------------


def read_manifest(folder: str | Path) -> dict[str, Any]:
    """Read and check ``folder/manifest.json`` (either format), in the current format's shape.

    Raises
    ------
    DatasetError
        When the manifest is missing, is not JSON, lacks a key, names a file outside its
        folder, or its digest does not match its own file list.
    """
    path = Path(folder) / MANIFEST_NAME
    if not path.is_file():
        raise DatasetError(
            f"{path}: no manifest; generate the split with `segdmp dataset generate` first"
        )
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as err:
        raise DatasetError(f"{path}: not valid JSON ({err})") from err
    if not isinstance(raw, dict):
        raise DatasetError(f"{path}: must hold a JSON object")
    missing = [key for key in _REQUIRED_KEYS if key not in raw]
    if missing:
        raise DatasetError(f"{path}: missing keys {missing}")
    if raw["format"] == _FIRST_FORMAT:
        manifest = _from_first_format(raw, path)
    elif raw["format"] == MANIFEST_FORMAT:
        manifest = raw
        if not isinstance(manifest.get("demonstrations"), list):
            raise DatasetError(f"{path}: 'demonstrations' must be a list")
    else:
        raise DatasetError(
            f"{path}: format {raw['format']!r} is not supported "
            f"(this kit reads {MANIFEST_FORMAT!r} and {_FIRST_FORMAT!r})"
        )
    if not isinstance(manifest["files"], list):
        raise DatasetError(f"{path}: 'files' must be a list")
    for k, entry in enumerate(manifest["files"]):
        if not isinstance(entry, dict) or not {"file", "sha256"} <= set(entry):
            raise DatasetError(f"{path}: files[{k}] needs 'file' and 'sha256'")
        _check_relative(entry["file"], f"{path}: files[{k}]")
    if raw.get("digest") != files_digest(manifest["files"]):
        raise DatasetError(f"{path}: 'digest' does not match the listed file checksums")
    return manifest


def _check_relative(name: Any, where: str) -> None:
    parts = Path(name).parts if isinstance(name, str) else ()
    if (
        not parts
        or Path(name).is_absolute()
        or ".." in parts
        or len(parts) > 2
        or Path(name).suffix not in (".npz", ".csv")
    ):
        raise DatasetError(f"{where} names {name!r}, not a .npz or .csv file inside the folder")


def _from_first_format(raw: dict[str, Any], path: Path) -> dict[str, Any]:
    """A first-format manifest in the current shape (same files, same digest)."""
    files, demonstrations = [], []
    if "demonstrations" in raw:  # the one-folder layout: npz/ and csv/ entries with an index
        for entry in raw["files"]:
            files.append(dict(entry))
        by_index: dict[int, list[str]] = {}
        for entry in files:
            by_index.setdefault(int(entry.get("index", 0)), []).append(entry["file"])
        for k, old in enumerate(raw["demonstrations"]):
            summary = {"n_samples": old.get("n_samples_125hz")}
            demonstrations.append(
                {"index": k, "spec": None, "summary": summary, "files": by_index.get(k, [])}
            )
    else:
        for k, entry in enumerate(raw["files"]):
            if not isinstance(entry, dict):
                raise DatasetError(f"{path}: files[{k}] must be an object")
            spec = entry.get("spec")
            index = int(spec["index"]) if isinstance(spec, dict) and "index" in spec else k
            files.append(
                {
                    "file": entry.get("file"),
                    "sha256": entry.get("sha256"),
                    "bytes": entry.get("bytes"),
                    "index": index,
                    "kind": "npz",
                }
            )
            summary = {key: entry.get(key) for key in ("task", "n_samples", "n_insertions")}
            demonstrations.append(
                {"index": index, "spec": spec, "summary": summary, "files": [entry.get("file")]}
            )
    manifest = {key: value for key, value in raw.items() if key not in ("files", "format")}
    manifest.update(
        format=MANIFEST_FORMAT,
        read_from_format=_FIRST_FORMAT,
        environment=None,
        demonstrations=demonstrations,
        files=files,
        n_demonstrations=len(demonstrations),
    )
    return manifest


def write_manifest(folder: str | Path, manifest: Mapping[str, Any]) -> Path:
    """Write ``manifest`` (format and ``digest`` filled in) to ``folder/manifest.json``."""
    manifest = {k: v for k, v in manifest.items() if k != "read_from_format"}
    manifest.update(format=MANIFEST_FORMAT, digest=files_digest(manifest["files"]))
    path = Path(folder) / MANIFEST_NAME
    atomic_write_text(path, json.dumps(manifest, sort_keys=True, indent=1) + "\n")
    return path


# -- the journal of a generation that has not written its manifest yet -------------------------

JOURNAL_NAME = ".generation-journal.jsonl"
_JOURNAL_FORMAT = "segdmp-dataset-journal/1"


def read_journal(folder: Path, header: Mapping[str, Any]) -> dict[int, dict[str, Any]]:
    """Demonstrations recorded by an earlier, unfinished generation of the same split.

    One JSON object a line: the header, then one entry per demonstration written, appended
    after its files were renamed into place. A last line cut by a kill is ignored.
    """
    path = folder / JOURNAL_NAME
    if not path.is_file():
        return {}
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    try:
        first = json.loads(lines[0]) if lines else {}
    except ValueError:
        first = {}
    if first.get("journal") != _JOURNAL_FORMAT:
        raise DatasetError(f"{path}: not a generation journal; remove it and generate again")
    for key, value in header.items():
        if first.get(key) != value:
            raise DatasetError(
                f"{path}: an unfinished generation of this folder used {key}="
                f"{first.get(key)!r}, not {value!r}; use another --out or remove the folder"
            )
    entries: dict[int, dict[str, Any]] = {}
    for line in lines[1:]:
        try:
            entry = json.loads(line)
        except ValueError:
            continue  # cut by a kill while it was appended
        if isinstance(entry, dict) and isinstance(entry.get("index"), int):
            entries[entry["index"]] = entry
    return entries


class Journal:
    """Appends one line per demonstration written (flushed and synced at once)."""

    def __init__(self, folder: Path, header: Mapping[str, Any]) -> None:
        self.path = folder / JOURNAL_NAME
        fresh = not self.path.is_file()
        self._handle = open(self.path, "a", encoding="utf-8")  # noqa: SIM115 (closed in close)
        if fresh:
            self.append(dict(header, journal=_JOURNAL_FORMAT))

    def append(self, entry: Mapping[str, Any]) -> None:
        self._handle.write(json.dumps(entry, sort_keys=True) + "\n")
        self._handle.flush()
        os.fsync(self._handle.fileno())

    def close(self) -> None:
        self._handle.close()

    def remove(self) -> None:
        self.close()
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()


# -- verification -----------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class FileCheck:
    """One listed demonstration compared with its manifest entry.

    Attributes
    ----------
    name : str
        Its demonstration file (relative to the split folder).
    status : {"same bytes", "within tolerance", "different", "missing"}
    reasons : list of str
        Why it is not the same bytes (which file, which fact, by how much).
    """

    name: str
    status: str
    reasons: tuple[str, ...] = ()

    def line(self) -> str:
        return f"  {self.name}: " + ("; ".join(self.reasons) or self.status)


@dataclasses.dataclass(frozen=True)
class VerifyReport:
    """What :func:`verify` found in one split folder.

    Attributes
    ----------
    folder : Path
    reference : Path
        The manifest the files were compared with (the folder's own, or the published one).
    checks : list of FileCheck
        One per listed demonstration, in index order.
    unlisted : list of str
        Files on disk that the manifest does not list (ignored by the loader).
    digest : str
        The reference manifest's digest of the whole split.
    environment_differences : list of str
        How this environment differs from the one the reference was made in.
    not_compared : int
        Listed demonstrations left out of the comparison: the ones a partial regeneration
        (its own manifest lists fewer) did not make, or those not in ``indices``.
    """

    folder: Path
    reference: Path
    checks: list[FileCheck]
    unlisted: list[str]
    digest: str
    environment_differences: list[str]
    not_compared: int = 0

    def _with(self, status: str) -> list[FileCheck]:
        return [check for check in self.checks if check.status == status]

    @property
    def missing(self) -> list[str]:
        return [check.name for check in self._with(MISSING)]

    @property
    def not_on_disk(self) -> bool:
        """Every listed file is absent (a split published as checksums only)."""
        return bool(self.checks) and len(self.missing) == len(self.checks) and not self.unlisted

    @property
    def verdict(self) -> str:
        """``"same bytes"``, ``"same demonstrations within tolerance (other environment)"``,
        ``"different"``, ``"missing files"`` or ``"not on disk"``."""
        if self.not_on_disk:
            return "not on disk"
        if self._with(DIFFERENT):
            return DIFFERENT
        if self._with(MISSING):
            return "missing files"
        if self._with(WITHIN_TOLERANCE):
            return "same demonstrations within tolerance (other environment)"
        return SAME_BYTES

    @property
    def ok(self) -> bool:
        """True when every listed file is present with the listed bytes."""
        return self.verdict == SAME_BYTES

    def summary(self) -> str:
        counts = {status: len(self._with(status)) for status in (SAME_BYTES, WITHIN_TOLERANCE)}
        lines = [
            f"{self.folder}: {self.verdict} ({len(self.checks)} demonstrations: "
            f"{counts[SAME_BYTES]} same bytes, {counts[WITHIN_TOLERANCE]} within tolerance, "
            f"{len(self._with(DIFFERENT))} different, {len(self.missing)} missing; "
            f"digest {self.digest[:16]}...)"
        ]
        if self.reference != self.folder / MANIFEST_NAME:
            lines.append(f"  compared with {self.reference}")
        if self.not_compared:
            lines.append(
                f"  {self.not_compared} listed demonstrations not compared (not made here)"
            )
        lines += [check.line() for check in self.checks if check.status != SAME_BYTES]
        lines += [f"  unlisted: {name}" for name in self.unlisted]
        if self._with(WITHIN_TOLERANCE) or self._with(DIFFERENT):
            environment = "; ".join(self.environment_differences) or "the same versions"
            lines.append(f"  environment: {environment}")
        return "\n".join(lines)


def verify(
    folder: str | Path,
    reference: str | Path | None = None,
    progress: bool = False,
    indices: Iterable[int] | None = None,
) -> VerifyReport:
    """Compare the files of a split folder with a manifest, demonstration by demonstration.

    Parameters
    ----------
    folder : path
        The split folder (holds the files).
    reference : path, optional
        A folder whose ``manifest.json`` is the published record (default: ``folder``'s own).
    progress : bool
        Show a tqdm bar.
    indices : iterable of int, optional
        Compare only these demonstrations (e.g. the first ``n`` that were just regenerated);
        the others count as not compared.

    Each demonstration is "same bytes" when all its files have the listed sha256; otherwise
    its ``.npz`` is loaded and its :func:`demonstration_summary` compared with the listed one
    by :func:`compare_summaries`: "within tolerance" or "different" (a damaged or unreadable
    file is different); "missing" when a file is absent.
    """
    from segdmp._environment import provenance_differences

    folder = Path(folder)
    reference_folder = folder if reference is None else Path(reference)
    manifest = read_manifest(reference_folder)
    files = {entry["file"]: entry for entry in manifest["files"]}
    demonstrations = manifest["demonstrations"]
    not_compared = 0
    if reference is not None and (folder / MANIFEST_NAME).is_file():
        # a regeneration of part of a published split: compare what it made
        made = {entry["index"] for entry in read_manifest(folder)["demonstrations"]}
        not_compared = sum(entry["index"] not in made for entry in demonstrations)
        demonstrations = [entry for entry in demonstrations if entry["index"] in made]
    if indices is not None:
        wanted = set(indices)
        not_compared += sum(entry["index"] not in wanted for entry in demonstrations)
        demonstrations = [entry for entry in demonstrations if entry["index"] in wanted]
    iterator: Iterable = demonstrations
    if progress:
        from tqdm.auto import tqdm

        iterator = tqdm(demonstrations, desc=f"verify {folder.name}", unit="demo")
    checks = [_check_demonstration(folder, entry, files) for entry in iterator]
    return VerifyReport(
        folder=folder,
        reference=reference_folder / MANIFEST_NAME,
        checks=checks,
        unlisted=_unlisted(folder, list(files)),
        digest=manifest["digest"],
        environment_differences=provenance_differences(manifest.get("environment")),
        not_compared=not_compared,
    )


def _check_demonstration(
    folder: Path, demonstration: Mapping[str, Any], files: Mapping[str, Mapping[str, Any]]
) -> FileCheck:
    names = list(demonstration.get("files") or [])
    name = next((n for n in names if n.endswith(".npz")), names[0] if names else "?")
    absent = [n for n in names if not (folder / n).is_file()]
    if absent:
        return FileCheck(
            name, MISSING, tuple("missing" if n == name else f"{n} missing" for n in absent)
        )
    changed = [n for n in names if file_sha256(folder / n) != files[n]["sha256"]]
    if not changed:
        return FileCheck(name, SAME_BYTES)
    if name not in changed:
        return FileCheck(
            name,
            DIFFERENT,
            tuple(
                f"{n}: other bytes, though its demonstration has the same bytes" for n in changed
            ),
        )
    try:
        made = demonstration_summary(Demonstration.load(folder / name))
    except DemonstrationError as err:
        return FileCheck(name, DIFFERENT, (f"unreadable: {err}",))
    published = demonstration.get("summary") or {}
    status, reasons = compare_summaries(made, published)
    if not reasons:
        reasons = ["other bytes, the same summary: within tolerance"]
    return FileCheck(name, status, tuple(reasons))


def _unlisted(folder: Path, listed: list[str]) -> list[str]:
    """Files of the listed kinds, in the listed sub-folders, that the manifest does not list."""
    patterns = {(str(Path(name).parent), Path(name).suffix) for name in listed}
    found = set()
    for parent, suffix in patterns:
        base = folder if parent == "." else folder / parent
        for path in base.glob(f"*{suffix}"):
            relative = path.name if parent == "." else f"{parent}/{path.name}"
            found.add(relative)
    return sorted(found - set(listed))
