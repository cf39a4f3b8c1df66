"""The protocol every dataset recipe implements, and the registry of the kit's recipes.

A recipe is data plus a few pure functions. The generator, the manifest reader, the verifier,
the loader and the describer know nothing about a particular dataset: they ask its recipe.

- ``name``, ``split_sizes`` (split name -> published size; a new version adds splits such as
  ``test-ood`` here, not in the generator) and ``max_demonstrations`` (the largest index + 1
  a split may have);
- :meth:`~DatasetRecipe.spec`: the :class:`DemonstrationSpec` of demonstration ``index`` of a
  split for a master seed and an attempt number. It carries the record stored in the file's
  ``metadata["dataset_spec"]`` and in the manifest, the keyword arguments of the teach function
  (``task``, ``seed``, ``goal_offset_m``, ``goal_yaw_rad``, ``style``: data, not code), and the
  relative path of every file the demonstration is written to;
- :meth:`~DatasetRecipe.rejection`: why a taught demonstration is not kept (then the next
  attempt is taught, up to ``max_attempts``), or None;
- :meth:`~DatasetRecipe.label`: the file's demonstration (metadata added, fields dropped);
- :meth:`~DatasetRecipe.extra_files`: further files made from it (``pick-place-v1``'s pose
  logs), keyed by the file kinds of the spec;
- :meth:`~DatasetRecipe.split_folder`, :meth:`~DatasetRecipe.to_dict`,
  :meth:`~DatasetRecipe.digest`.

Every method depends only on its arguments, so a demonstration depends only on
``(recipe, split, index, seed)``, whichever process or machine makes it.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

from segdmp.data import Demonstration

__all__ = [
    "DatasetRecipe",
    "DemonstrationSpec",
    "RECIPES",
    "get_recipe",
    "register_recipe",
    "DEMONSTRATION_KIND",
]

DEMONSTRATION_KIND = "npz"
"""The file kind of the :class:`~segdmp.data.Demonstration` file every spec names."""


@dataclasses.dataclass(frozen=True)
class DemonstrationSpec:
    """Everything that decides one demonstration of a dataset.

    Attributes
    ----------
    dataset, split : str
    index : int
        0-based position in the split.
    seed : int
        The master seed of the split.
    record : mapping
        JSON-ready description, stored as ``metadata["dataset_spec"]`` and in the manifest.
    teach : mapping
        Keyword arguments of the teach function (``segdmp.sim.teach`` or a stand-in with its
        interface); ``style`` is a mapping of :class:`segdmp.sim.DemonstratorStyle` fields or
        None.
    files : mapping of str to str
        File kind -> path relative to the split folder; ``files["npz"]`` is the demonstration.
    """

    dataset: str
    split: str
    index: int
    seed: int
    record: Mapping[str, Any]
    teach: Mapping[str, Any]
    files: Mapping[str, str]

    @property
    def task(self) -> str:
        return str(self.teach["task"])

    @property
    def file_name(self) -> str:
        """The demonstration file, relative to the split folder."""
        return self.files[DEMONSTRATION_KIND]

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready record (tuples become lists), as stored in files and manifests."""
        return json.loads(json.dumps(dict(self.record)))


@runtime_checkable
class DatasetRecipe(Protocol):
    """What the generator, manifest, verifier, loader and describer need of a dataset."""

    name: str
    max_attempts: int
    max_demonstrations: int

    @property
    def split_sizes(self) -> Mapping[str, int]: ...

    def spec(self, split: str, index: int, seed: int, attempt: int = 0) -> DemonstrationSpec: ...

    def rejection(self, demo: Demonstration) -> str | None: ...

    def label(
        self,
        demo: Demonstration,
        spec: DemonstrationSpec,
        generator: str,
        rejected: list[dict[str, Any]],
    ) -> Demonstration: ...

    def extra_files(self, demo: Demonstration, spec: DemonstrationSpec) -> dict[str, bytes]: ...

    def split_folder(self, root: Path, split: str) -> Path: ...

    def to_dict(self) -> dict[str, Any]: ...

    def digest(self) -> str: ...


RECIPES: dict[str, DatasetRecipe] = {}
"""The kit's datasets by name (filled by :func:`register_recipe`)."""


def register_recipe(recipe: DatasetRecipe) -> DatasetRecipe:
    """Add ``recipe`` to :data:`RECIPES` (a name may be registered once)."""
    if not isinstance(recipe, DatasetRecipe):
        raise TypeError(f"{recipe!r} does not implement the DatasetRecipe protocol")
    if recipe.name in RECIPES and RECIPES[recipe.name] is not recipe:
        raise ValueError(f"a dataset called {recipe.name!r} is already registered")
    RECIPES[recipe.name] = recipe
    return recipe


def get_recipe(name: str) -> DatasetRecipe:
    """The recipe called ``name``; a clear error for an unknown name."""
    if name not in RECIPES:
        raise ValueError(f"unknown dataset {name!r}; known datasets: {sorted(RECIPES)}")
    return RECIPES[name]


def check_split(recipe: DatasetRecipe, split: str) -> int:
    """The published size of ``split``; a clear error for a split the recipe does not have."""
    sizes = recipe.split_sizes
    if split not in sizes:
        raise ValueError(
            f"dataset {recipe.name!r} has no split {split!r}; choose one of {sorted(sizes)}"
        )
    return int(sizes[split])
