"""The manifest of one generated split: a sha256 per file, and how the split was made.

``<dataset>/<split>/manifest.json`` (UTF-8 JSON, keys sorted, no timestamps, so regenerating a
split reproduces the manifest byte for byte):

================= =====================================================================
key               meaning
================= =====================================================================
``format``        ``"segdmp-dataset-manifest/1"``
``dataset``       dataset name (a key of :data:`segdmp.datasets.RECIPES`)
``split``         ``"train"``, ``"val"`` or ``"test"``
``seed``          the master seed given to ``segdmp dataset generate``
``generator``     ``"segdmp.sim"`` (the simulated cell) or ``"synthetic"``
``recipe``        the full recipe (tasks, proportions, seed ranges, goal-pose cells)
``recipe_digest`` sha256 of the recipe's canonical JSON
``files``         one entry per demonstration: ``file``, ``sha256``, ``bytes``, ``task``,
                  ``n_samples``, ``n_insertions``, ``spec`` (the generator's arguments)
``digest``        sha256 over the lines ``"<sha256>  <file>\\n"`` of all files, in order: one
                  checksum for the whole split (the CNN's training-data checksum)
================= =====================================================================
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

from segdmp._atomic import atomic_write_text

__all__ = [
    "MANIFEST_NAME",
    "MANIFEST_FORMAT",
    "DatasetError",
    "VerifyReport",
    "file_sha256",
    "read_manifest",
    "write_manifest",
    "files_digest",
    "verify",
]

MANIFEST_NAME = "manifest.json"
MANIFEST_FORMAT = "segdmp-dataset-manifest/1"
_REQUIRED_KEYS = ("format", "dataset", "split", "seed", "generator", "recipe_digest", "files")


class DatasetError(ValueError):
    """A dataset folder, manifest or file is missing or wrong; the message names the file."""


def file_sha256(path: str | Path) -> str:
    """sha256 (hex) of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def files_digest(entries: list[dict[str, Any]]) -> str:
    """One sha256 for a list of manifest file entries (order matters)."""
    text = "".join(f"{e['sha256']}  {e['file']}\n" for e in entries)
    return hashlib.sha256(text.encode()).hexdigest()


def read_manifest(folder: str | Path) -> dict[str, Any]:
    """Read and check ``folder/manifest.json``.

    Raises
    ------
    DatasetError
        When the manifest is missing, is not JSON, lacks a key, or its digest does not match
        its own file list.
    """
    path = Path(folder) / MANIFEST_NAME
    if not path.is_file():
        raise DatasetError(
            f"{path}: no manifest; generate the split with `segdmp dataset generate` first"
        )
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except ValueError as err:
        raise DatasetError(f"{path}: not valid JSON ({err})") from err
    if not isinstance(manifest, dict):
        raise DatasetError(f"{path}: must hold a JSON object")
    missing = [key for key in _REQUIRED_KEYS if key not in manifest]
    if missing:
        raise DatasetError(f"{path}: missing keys {missing}")
    if manifest["format"] != MANIFEST_FORMAT:
        raise DatasetError(
            f"{path}: format {manifest['format']!r} is not supported (expected {MANIFEST_FORMAT!r})"
        )
    for k, entry in enumerate(manifest["files"]):
        if not isinstance(entry, dict) or not {"file", "sha256"} <= set(entry):
            raise DatasetError(f"{path}: files[{k}] needs 'file' and 'sha256'")
        if Path(entry["file"]).name != entry["file"] or not entry["file"].endswith(".npz"):
            raise DatasetError(f"{path}: files[{k}] names {entry['file']!r}, not a .npz here")
    if manifest.get("digest") != files_digest(manifest["files"]):
        raise DatasetError(f"{path}: 'digest' does not match the listed file checksums")
    return manifest


def write_manifest(folder: str | Path, manifest: dict[str, Any]) -> Path:
    """Write ``manifest`` (with its ``digest`` filled in) to ``folder/manifest.json`` atomically."""
    manifest = dict(manifest, format=MANIFEST_FORMAT, digest=files_digest(manifest["files"]))
    path = Path(folder) / MANIFEST_NAME
    atomic_write_text(path, json.dumps(manifest, sort_keys=True, indent=1) + "\n")
    return path


@dataclasses.dataclass(frozen=True)
class VerifyReport:
    """What :func:`verify` found in one split folder.

    Attributes
    ----------
    folder : Path
    checked : int
        Files listed in the manifest.
    missing : list of str
        Listed files that are not on disk.
    mismatched : list of str
        Listed files whose sha256 differs from the manifest.
    unlisted : list of str
        ``.npz`` files on disk that the manifest does not list (ignored by the loader).
    digest : str
        The manifest's digest of the whole split.
    """

    folder: Path
    checked: int
    missing: list[str]
    mismatched: list[str]
    unlisted: list[str]
    digest: str

    @property
    def ok(self) -> bool:
        """True when every listed file is present and matches its checksum."""
        return not self.missing and not self.mismatched

    def summary(self) -> str:
        lines = [
            f"{self.folder}: {self.checked} files listed, {len(self.missing)} missing, "
            f"{len(self.mismatched)} mismatched, {len(self.unlisted)} unlisted"
        ]
        lines += [f"  missing:    {name}" for name in self.missing]
        lines += [f"  mismatched: {name}" for name in self.mismatched]
        lines += [f"  unlisted:   {name}" for name in self.unlisted]
        lines.append(f"  {'OK' if self.ok else 'FAILED'} (split digest {self.digest[:16]}...)")
        return "\n".join(lines)


def verify(folder: str | Path, progress: bool = False) -> VerifyReport:
    """Recompute the sha256 of every file listed in ``folder/manifest.json``."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    entries = manifest["files"]
    iterator = entries
    if progress:
        from tqdm.auto import tqdm

        iterator = tqdm(entries, desc=f"verify {folder.name}", unit="file")
    missing, mismatched = [], []
    for entry in iterator:
        path = folder / entry["file"]
        if not path.is_file():
            missing.append(entry["file"])
        elif file_sha256(path) != entry["sha256"]:
            mismatched.append(entry["file"])
    listed = {entry["file"] for entry in entries}
    unlisted = sorted(p.name for p in folder.glob("*.npz") if p.name not in listed)
    return VerifyReport(folder, len(entries), missing, mismatched, unlisted, manifest["digest"])
