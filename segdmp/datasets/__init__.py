"""Demonstration datasets: one recipe protocol, one generator, manifest, verifier and loader.

A dataset (``insertion-v1``, ``pick-place-v1``) is a :class:`DatasetRecipe`: its splits, and
pure functions that give the :class:`DemonstrationSpec` of every demonstration (the arguments of
:func:`segdmp.sim.teach` and the files it is written to). :func:`generate` makes a split on Dask
workers (:mod:`segdmp._parallel`), one ``.npz`` per demonstration (plus the recipe's extra
files, such as ``pick-place-v1``'s CSV pose logs) and a ``manifest.json`` with the sha256 and
the stable facts of every demonstration. :func:`verify` tells "same bytes", "same
demonstrations within tolerance (other environment)" and "different" apart; :func:`load` reads
a split back; :func:`describe_split` gives its measured facts for the datasheet. ``segdmp
dataset generate|verify|describe`` are their command-line faces.

:func:`synthetic_teach` is a physics-free stand-in with the interface of ``segdmp.sim.teach``,
for tests and quick experiments; its data are labelled ``"generator": "synthetic"``.
"""

from segdmp.datasets._describe import describe_split
from segdmp.datasets._generate import (
    GenerationReport,
    MadeDemonstration,
    generate,
    make_demonstration,
    split_folder,
)
from segdmp.datasets._insertion import (
    INSERTION_V1,
    InsertionRecipe,
    SplitRecipe,
    demonstration_spec,
    goal_cell_split,
)
from segdmp.datasets._load import SplitFiles, default_split, load, load_folder, resolve_split_folder
from segdmp.datasets._manifest import (
    DIFFERENT,
    FINAL_DEPTH_TOLERANCE_MM,
    INTERVAL_TOLERANCE_S,
    MISSING,
    N_SAMPLES_RELATIVE_TOLERANCE,
    PEAK_FORCE_RELATIVE_TOLERANCE,
    PEAK_FORCE_TOLERANCE_N,
    SAME_BYTES,
    WITHIN_TOLERANCE,
    DatasetError,
    FileCheck,
    VerifyReport,
    compare_summaries,
    demonstration_summary,
    file_sha256,
    read_manifest,
    verify,
)
from segdmp.datasets._pick_place import PICK_PLACE_V1, PickPlaceRecipe
from segdmp.datasets._recipe import (
    RECIPES,
    DatasetRecipe,
    DemonstrationSpec,
    get_recipe,
    register_recipe,
)
from segdmp.datasets._synthetic import SYNTHETIC_TASKS, synthetic_teach

__all__ = [
    "DIFFERENT",
    "FINAL_DEPTH_TOLERANCE_MM",
    "INSERTION_V1",
    "INTERVAL_TOLERANCE_S",
    "MISSING",
    "N_SAMPLES_RELATIVE_TOLERANCE",
    "PEAK_FORCE_RELATIVE_TOLERANCE",
    "PEAK_FORCE_TOLERANCE_N",
    "PICK_PLACE_V1",
    "RECIPES",
    "SAME_BYTES",
    "SYNTHETIC_TASKS",
    "WITHIN_TOLERANCE",
    "DatasetError",
    "DatasetRecipe",
    "DemonstrationSpec",
    "FileCheck",
    "GenerationReport",
    "InsertionRecipe",
    "MadeDemonstration",
    "PickPlaceRecipe",
    "SplitFiles",
    "SplitRecipe",
    "VerifyReport",
    "compare_summaries",
    "default_split",
    "demonstration_spec",
    "demonstration_summary",
    "describe_split",
    "file_sha256",
    "generate",
    "get_recipe",
    "goal_cell_split",
    "load",
    "load_folder",
    "make_demonstration",
    "read_manifest",
    "register_recipe",
    "resolve_split_folder",
    "split_folder",
    "synthetic_teach",
    "verify",
]
