"""Reading a generated split back as :class:`~segdmp.data.Demonstration` records."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import overload

from segdmp.data import Demonstration
from segdmp.datasets._manifest import MANIFEST_NAME, DatasetError, file_sha256, read_manifest
from segdmp.datasets._recipe import get_recipe

__all__ = ["SplitFiles", "load", "load_folder", "resolve_split_folder", "default_split"]


def default_split(dataset: str) -> str:
    """The only split of a one-split dataset; an error naming the splits otherwise."""
    splits = sorted(get_recipe(dataset).split_sizes)
    if len(splits) != 1:
        raise ValueError(f"dataset {dataset!r} has the splits {splits}; say which one")
    return splits[0]


def resolve_split_folder(
    dataset: str | None = None, split: str | None = None, data: str | Path | None = None
) -> Path:
    """The folder of one split.

    ``data`` may be a split folder (it holds ``manifest.json``) or a dataset folder (the
    recipe's folder of ``split`` under it holds one); without it, the kit's
    ``datasets/<dataset>``. ``split`` defaults to the only split of a one-split dataset.
    """
    from segdmp._paths import datasets_dir

    if dataset is not None:
        try:
            get_recipe(dataset)
        except ValueError as err:
            raise DatasetError(str(err)) from err
    if data is not None:
        data = Path(data)
        if (data / MANIFEST_NAME).is_file():
            return data
        if dataset is not None:
            candidate = get_recipe(dataset).split_folder(data, split or default_split(dataset))
            if (candidate / MANIFEST_NAME).is_file():
                return candidate
        elif split is not None and (data / split / MANIFEST_NAME).is_file():
            return data / split
        raise DatasetError(
            f"{data}: neither it nor its {split or 'split'} folder holds a manifest.json; "
            "point at a folder made by `segdmp dataset generate`"
        )
    if dataset is None:
        raise ValueError("give a dataset name or a data folder")
    return get_recipe(dataset).split_folder(
        datasets_dir() / dataset, split or default_split(dataset)
    )


class SplitFiles(Sequence[Demonstration]):
    """The demonstrations of a split folder, each read from disk when accessed.

    For training on a thousand demonstrations without holding them all in memory; every file is
    checked once on construction (present; sha256 as in the manifest when ``verify``).

    Parameters
    ----------
    folder : path
        A split folder (holds ``manifest.json``).
    verify : bool
        Check each file's sha256 against the manifest.
    kind : {"npz", "csv"}
        Which files of each demonstration: the ``.npz`` recordings, or the CSV pose logs of a
        dataset that ships them (read with :func:`segdmp.io.read_pose_log`).

    Raises
    ------
    DatasetError
        A listed file is missing or its checksum differs (the file is named), or the split has
        no file of ``kind``.
    """

    def __init__(self, folder: str | Path, verify: bool = True, kind: str = "npz") -> None:
        self.folder = Path(folder)
        self.kind = kind
        self.manifest = read_manifest(self.folder)
        entries = [e for e in self.manifest["files"] if e.get("kind", "npz") == kind]
        if not entries:
            kinds = sorted({e.get("kind", "npz") for e in self.manifest["files"]})
            raise DatasetError(f"{self.folder}: no {kind!r} files; this split has {kinds}")
        self.paths = [self.folder / entry["file"] for entry in entries]
        for entry, path in zip(entries, self.paths, strict=True):
            if not path.is_file():
                raise DatasetError(
                    f"{path}: listed in the manifest but missing; regenerate with "
                    f"`segdmp dataset generate {self.manifest['dataset']} --split "
                    f"{self.manifest.get('split')} --seed {self.manifest['seed']} --out DIR`"
                )
            if verify and file_sha256(path) != entry["sha256"]:
                raise DatasetError(
                    f"{path}: sha256 differs from the manifest (the file was changed or "
                    "damaged); run `segdmp dataset verify` and regenerate it"
                )

    @property
    def names(self) -> list[str]:
        """The file stems (``00000``, ``demo01`` ...), in manifest order."""
        return [path.stem for path in self.paths]

    def __len__(self) -> int:
        return len(self.paths)

    def _read(self, path: Path) -> Demonstration:
        if self.kind == "csv":
            from segdmp.io import read_pose_log

            return read_pose_log(path)
        return Demonstration.load(path)

    @overload
    def __getitem__(self, index: int) -> Demonstration: ...

    @overload
    def __getitem__(self, index: slice) -> list[Demonstration]: ...

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self._read(path) for path in self.paths[index]]
        return self._read(self.paths[index])


def load_folder(folder: str | Path, verify: bool = True, kind: str = "npz") -> list[Demonstration]:
    """Every demonstration listed in ``folder/manifest.json``, in index order, in memory.

    Raises
    ------
    DatasetError
        A listed file is missing or its checksum differs (the file is named).
    segdmp.data.DemonstrationError
        A file is not a valid demonstration (the file and field are named).
    """
    return list(SplitFiles(folder, verify=verify, kind=kind))


def load(
    dataset: str = "insertion-v1",
    split: str | None = None,
    data: str | Path | None = None,
    verify: bool = True,
    kind: str = "npz",
) -> list[Demonstration]:
    """The demonstrations of one split of a dataset.

    Parameters
    ----------
    dataset : str
        Dataset name; its files are under ``datasets/<dataset>/`` of the kit.
    split : str, optional
        e.g. ``"train"``, ``"val"``, ``"test"``; may be left out for a one-split dataset
        (``pick-place-v1``).
    data : path, optional
        Another dataset or split folder (see :func:`resolve_split_folder`).
    verify : bool
        Check checksums against the manifest.
    kind : {"npz", "csv"}
        The recordings, or the pose logs of a dataset that ships them (``pick-place-v1``).

    Examples
    --------
    >>> demos = segdmp.datasets.load("insertion-v1", split="test")  # doctest: +SKIP
    >>> logs = segdmp.datasets.load("pick-place-v1", kind="csv")  # doctest: +SKIP
    """
    return load_folder(resolve_split_folder(dataset, split, data), verify=verify, kind=kind)
