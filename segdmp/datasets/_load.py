"""Reading a generated split back as :class:`~segdmp.data.Demonstration` records."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import overload

from segdmp.data import Demonstration
from segdmp.datasets._generate import split_folder
from segdmp.datasets._manifest import DatasetError, file_sha256, read_manifest

__all__ = ["SplitFiles", "load", "load_folder", "resolve_split_folder"]


def resolve_split_folder(
    dataset: str | None = None, split: str = "test", data: str | Path | None = None
) -> Path:
    """The folder of one split.

    ``data`` may be a split folder (it holds ``manifest.json``) or a dataset folder (its
    ``split`` sub-folder holds one); without it, the kit's ``datasets/<dataset>/<split>``.
    """
    if data is not None:
        data = Path(data)
        if (data / "manifest.json").is_file():
            return data
        if (data / split / "manifest.json").is_file():
            return data / split
        raise DatasetError(
            f"{data}: neither it nor {data / split} holds a manifest.json; "
            "point at a folder made by `segdmp dataset generate`"
        )
    if dataset is None:
        raise ValueError("give a dataset name or a data folder")
    return split_folder(dataset, split)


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

    Raises
    ------
    DatasetError
        A listed file is missing or its checksum differs (the file is named).
    """

    def __init__(self, folder: str | Path, verify: bool = True) -> None:
        self.folder = Path(folder)
        self.manifest = read_manifest(self.folder)
        self.paths = [self.folder / entry["file"] for entry in self.manifest["files"]]
        for entry, path in zip(self.manifest["files"], self.paths, strict=True):
            if not path.is_file():
                raise DatasetError(
                    f"{path}: listed in the manifest but missing; regenerate with "
                    f"`segdmp dataset generate {self.manifest['dataset']} --split "
                    f"{self.manifest['split']} --seed {self.manifest['seed']}`"
                )
            if verify and file_sha256(path) != entry["sha256"]:
                raise DatasetError(
                    f"{path}: sha256 differs from the manifest (the file was changed or "
                    "damaged); run `segdmp dataset verify` and regenerate it"
                )

    def __len__(self) -> int:
        return len(self.paths)

    @overload
    def __getitem__(self, index: int) -> Demonstration: ...

    @overload
    def __getitem__(self, index: slice) -> list[Demonstration]: ...

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [Demonstration.load(path) for path in self.paths[index]]
        return Demonstration.load(self.paths[index])


def load_folder(folder: str | Path, verify: bool = True) -> list[Demonstration]:
    """Every demonstration listed in ``folder/manifest.json``, in index order, in memory.

    Raises
    ------
    DatasetError
        A listed file is missing or its checksum differs (the file is named).
    segdmp.data.DemonstrationError
        A file is not a valid demonstration (the file and field are named).
    """
    return list(SplitFiles(folder, verify=verify))


def load(
    dataset: str = "insertion-v1",
    split: str = "test",
    data: str | Path | None = None,
    verify: bool = True,
) -> list[Demonstration]:
    """The demonstrations of one split of a dataset.

    Parameters
    ----------
    dataset : str
        Dataset name; its files are under ``datasets/<dataset>/<split>/`` of the kit.
    split : {"train", "val", "test"}
    data : path, optional
        Another dataset or split folder (see :func:`resolve_split_folder`).
    verify : bool
        Check checksums against the manifest.

    Examples
    --------
    >>> demos = segdmp.datasets.load("insertion-v1", split="test")  # doctest: +SKIP
    """
    return load_folder(resolve_split_folder(dataset, split, data), verify=verify)
