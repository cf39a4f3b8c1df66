"""Demonstration datasets: recipes, resumable parallel generation, manifests, loading.

A dataset (e.g. ``insertion-v1``) is made by the simulated cell (:func:`segdmp.sim.teach`) from
a :class:`DatasetRecipe` (tasks, proportions, demonstrator seeds and goal-pose cells per split),
one ``.npz`` file per demonstration (:meth:`segdmp.data.Demonstration.save`) and a
``manifest.json`` per split with a sha256 per file. ``segdmp dataset generate`` and
``segdmp dataset verify`` are the command-line faces of :func:`generate` and :func:`verify`;
``segdmp dataset describe`` prints :func:`describe_split`, the measured facts of the datasheet.

:func:`synthetic_teach` is a physics-free stand-in with the same interface, for tests and quick
experiments; its data are labelled ``"generator": "synthetic"``.
"""

from segdmp.datasets._describe import describe_split
from segdmp.datasets._generate import GenerationReport, generate, split_folder
from segdmp.datasets._load import SplitFiles, load, load_folder, resolve_split_folder
from segdmp.datasets._manifest import (
    DatasetError,
    VerifyReport,
    file_sha256,
    read_manifest,
    verify,
)
from segdmp.datasets._pick_place import (
    PICK_PLACE_V1,
    PickPlaceRecipe,
    PickPlaceReport,
    generate_pick_place_v1,
    load_pick_place_v1,
    verify_pick_place_v1,
)
from segdmp.datasets._recipe import (
    INSERTION_V1,
    RECIPES,
    DatasetRecipe,
    DemonstrationSpec,
    SplitRecipe,
    demonstration_spec,
    get_recipe,
    goal_cell_split,
)
from segdmp.datasets._synthetic import SYNTHETIC_TASKS, synthetic_teach

__all__ = [
    "PICK_PLACE_V1",
    "PickPlaceRecipe",
    "PickPlaceReport",
    "generate_pick_place_v1",
    "load_pick_place_v1",
    "verify_pick_place_v1",
    "DatasetError",
    "DatasetRecipe",
    "DemonstrationSpec",
    "GenerationReport",
    "INSERTION_V1",
    "RECIPES",
    "SYNTHETIC_TASKS",
    "SplitFiles",
    "SplitRecipe",
    "VerifyReport",
    "demonstration_spec",
    "describe_split",
    "file_sha256",
    "generate",
    "get_recipe",
    "goal_cell_split",
    "load",
    "load_folder",
    "read_manifest",
    "resolve_split_folder",
    "split_folder",
    "synthetic_teach",
    "verify",
]
