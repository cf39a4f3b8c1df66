"""``insertion-v1``: the recipe of the insertion-detection dataset (paper Sec. VI-A).

Everything that decides the content of the dataset lives here as data, so the datasheet
(``datasets/README.md``) can cite it and a test can check it. A demonstration depends only on
``(recipe, split, index, seed)`` through :meth:`InsertionRecipe.spec`.

Split design (after the paper, Sec. VI-A: 1008 training and 58 test demonstrations):

- Splits are by demonstration, never by window (stride-10 windows of one demonstration overlap
  99 %).
- Each split draws its demonstrator seeds from its own disjoint range, so no simulated
  demonstrator of the test split ever appears in training.
- Goal offsets are drawn from a grid of 10 mm x 10 mm cells on the bench; each cell belongs to
  exactly one split (a fixed pattern, see :func:`goal_cell_split`), so every split spans the
  whole workspace but the test goal poses lie in cells that training never visited. The goal
  yaw is drawn per demonstration from the same range for every split.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from segdmp.data import Demonstration, DemonstrationError
from segdmp.datasets._recipe import DemonstrationSpec, check_split, register_recipe

__all__ = [
    "InsertionRecipe",
    "SplitRecipe",
    "INSERTION_V1",
    "demonstration_spec",
    "goal_cell_split",
]

_SPLIT_CODES = ("train", "val", "test")  # the seed stream of each split (others: a name hash)

MAX_DEMONSTRATIONS_PER_SPLIT = 100_000
"""The largest split :func:`segdmp.datasets.generate` makes (about 38 GB at 0.38 MB a file):
a typo such as ``--n 100000000`` is refused at once instead of building specs for minutes."""


@dataclasses.dataclass(frozen=True)
class SplitRecipe:
    """How one split is made.

    Attributes
    ----------
    n_demonstrations : int
        The published size of the split.
    task_cycle : tuple of (task, count)
        Proportions as integer counts in one cycle: every consecutive block of
        ``sum(count)`` demonstrations holds exactly these tasks, in a seeded random order.
    demonstrator_seed_range : (int, int)
        Half-open range ``[low, high)`` of the simulator's demonstrator seeds for this split;
        the ranges of different splits are disjoint.
    goal_cell_codes : tuple of int, optional
        The goal cells the split owns, as codes ``(ix + 3 iy) mod 10`` (see
        :func:`goal_cell_split`); None for the pattern of ``train``, ``val`` and ``test``.
    teach_options : mapping, optional
        Further keyword arguments of the teach function for every demonstration of the split
        (a new generator option of a later version, e.g. another sensor model).
    """

    n_demonstrations: int
    task_cycle: tuple[tuple[str, int], ...]
    demonstrator_seed_range: tuple[int, int]
    goal_cell_codes: tuple[int, ...] | None = None
    teach_options: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def cycle_length(self) -> int:
        return sum(count for _, count in self.task_cycle)


@dataclasses.dataclass(frozen=True)
class InsertionRecipe:
    """A dataset of insertions and look-alike moves, split by demonstrator and goal cell.

    Attributes
    ----------
    name : str
        The dataset's name and folder under ``datasets/``.
    splits : mapping of split name to :class:`SplitRecipe`
    goal_offset_range_m : float
        Goal offsets ``(dx, dy)`` are drawn within ``[-r, r]`` metres of the task's nominal
        goal; ``dz = 0`` (the fixture sits on the bench).
    goal_cell_m : float
        Edge of the grid cells that are assigned to splits.
    goal_yaw_range_rad : float
        Goal yaw drawn uniformly in ``[-r, r]`` radians.
    insertion_tasks : tuple of str
        The tasks whose demonstrations contain an insertion (the rest contain none).
    dropped_fields : tuple of str
        Optional :class:`~segdmp.data.Demonstration` fields of the simulator's record that the
        files leave out, to keep the dataset small.
    """

    name: str
    splits: Mapping[str, SplitRecipe]
    goal_offset_range_m: float
    goal_cell_m: float
    goal_yaw_range_rad: float
    insertion_tasks: tuple[str, ...]
    dropped_fields: tuple[str, ...] = ()

    # Failed insertions are kept as the simulator labels them: one attempt per demonstration.
    max_attempts: ClassVar[int] = 1
    max_demonstrations: ClassVar[int] = MAX_DEMONSTRATIONS_PER_SPLIT
    required_fields: ClassVar[tuple[str, ...]] = (
        "force_N",
        "torque_Nm",
        "linear_velocity_mps",
        "insertion_intervals",
    )

    @property
    def split_sizes(self) -> dict[str, int]:
        return {name: split.n_demonstrations for name, split in self.splits.items()}

    @property
    def tasks(self) -> tuple[str, ...]:
        """Every task used by any split, sorted."""
        return tuple(sorted({t for s in self.splits.values() for t, _ in s.task_cycle}))

    def split(self, split: str) -> SplitRecipe:
        check_split(self, split)
        return self.splits[split]

    def split_folder(self, root: Path, split: str) -> Path:
        check_split(self, split)
        return Path(root) / split

    def spec(self, split: str, index: int, seed: int, attempt: int = 0) -> DemonstrationSpec:
        """The specification of demonstration ``index`` of ``split`` for the master ``seed``.

        Depends only on its arguments (``attempt`` is unused: one attempt each). The task
        comes from the split's task cycle (a seeded permutation of each cycle, so proportions
        are exact per cycle); the demonstrator seed from the split's own range; the goal offset
        from a cell the split owns; the yaw uniformly from ``goal_yaw_range_rad``.
        """
        split_recipe = self.split(split)
        if index < 0 or seed < 0:
            raise ValueError(f"index and seed must be >= 0, got index={index}, seed={seed}")
        split_code = (
            _SPLIT_CODES.index(split) if split in _SPLIT_CODES else zlib.crc32(split.encode())
        )
        cycle_tasks = [task for task, count in split_recipe.task_cycle for _ in range(count)]
        cycle, slot = divmod(index, len(cycle_tasks))
        order = np.random.default_rng([seed, split_code, cycle, 0]).permutation(len(cycle_tasks))
        task = cycle_tasks[int(order[slot])]

        rng = np.random.default_rng([seed, split_code, index, 1])
        low, high = split_recipe.demonstrator_seed_range
        demonstrator_seed = int(rng.integers(low, high))
        codes = split_recipe.goal_cell_codes or _DEFAULT_CELL_CODES.get(split)
        if codes is None:
            raise ValueError(
                f"dataset {self.name!r}: split {split!r} needs goal_cell_codes (the goal cells "
                "it owns); only train, val and test have a default"
            )
        cells = _split_cells(self.goal_offset_range_m, self.goal_cell_m, tuple(codes))
        ix, iy = cells[int(rng.integers(len(cells)))]
        dx, dy = (
            np.array([ix, iy], dtype=float) + rng.uniform(0.0, 1.0, size=2)
        ) * self.goal_cell_m
        yaw = float(rng.uniform(-self.goal_yaw_range_rad, self.goal_yaw_range_rad))
        goal_offset_m = (round(float(dx), 6), round(float(dy), 6), 0.0)
        goal_yaw_rad = round(yaw, 6)
        record = {
            "dataset": self.name,
            "split": split,
            "index": int(index),
            "seed": int(seed),
            "task": task,
            "demonstrator_seed": demonstrator_seed,
            "goal_offset_m": list(goal_offset_m),
            "goal_yaw_rad": goal_yaw_rad,
        }
        teach = {
            "task": task,
            "seed": demonstrator_seed,
            "goal_offset_m": goal_offset_m,
            "goal_yaw_rad": goal_yaw_rad,
            "style": None,
            **split_recipe.teach_options,
        }
        return DemonstrationSpec(
            self.name, split, int(index), int(seed), record, teach, {"npz": f"{index:05d}.npz"}
        )

    def rejection(self, demo: Demonstration) -> dict[str, Any] | None:
        return None

    def label(
        self,
        demo: Demonstration,
        spec: DemonstrationSpec,
        generator: str,
        rejected: list[dict[str, Any]],
    ) -> Demonstration:
        """The file's demonstration: the spec and generator in the metadata, fields dropped."""
        for field in self.required_fields:
            if getattr(demo, field) is None:
                raise DemonstrationError(
                    f"teach({spec.task!r}, seed={spec.teach['seed']}) gave no '{field}'; "
                    "a dataset demonstration needs F/T, velocity and insertion labels"
                )
        metadata = dict(demo.metadata, dataset_spec=spec.to_dict(), generator=generator)
        dropped = dict.fromkeys(self.dropped_fields)
        return demo.replace(metadata=metadata, source=spec.file_name, **dropped)

    def extra_files(self, demo: Demonstration, spec: DemonstrationSpec) -> dict[str, bytes]:
        return {}

    def to_dict(self) -> dict:
        """A JSON-ready description (written into every manifest).

        A split's ``goal_cell_codes`` and ``teach_options`` appear only when set, so a recipe
        that does not use them keeps the digest it was published with.
        """
        description = json.loads(json.dumps(dataclasses.asdict(self)))
        for split in description["splits"].values():
            for key in ("goal_cell_codes", "teach_options"):
                if split.get(key) in (None, {}):
                    split.pop(key, None)
        return description

    def digest(self) -> str:
        """sha256 of the canonical JSON of the recipe: changes whenever the recipe changes."""
        text = json.dumps(self.to_dict(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()


def goal_cell_split(ix: int, iy: int) -> str:
    """The split that owns goal cell ``(ix, iy)``.

    A fixed pattern of period 10 along the diagonal: ``(ix + 3 iy) mod 10`` is 0 for test, 1 for
    validation and 2..9 for training, so 10 % of the cells are test cells spread evenly over the
    workspace, and no cell is shared.
    """
    code = (ix + 3 * iy) % 10
    return next(split for split, codes in _DEFAULT_CELL_CODES.items() if code in codes)


_DEFAULT_CELL_CODES = {"test": (0,), "val": (1,), "train": tuple(range(2, 10))}


@functools.lru_cache(maxsize=64)
def _split_cells(
    range_m: float, cell_m: float, codes: tuple[int, ...]
) -> tuple[tuple[int, int], ...]:
    # Cells (ix, iy) cover [ix * cell, (ix + 1) * cell) inside [-range, range).
    n_half = int(round(range_m / cell_m))
    cells = tuple(
        (ix, iy)
        for ix in range(-n_half, n_half)
        for iy in range(-n_half, n_half)
        if (ix + 3 * iy) % 10 in codes
    )
    if not cells:
        raise ValueError(f"goal cell codes {list(codes)} select no goal cell")
    return cells


def demonstration_spec(
    recipe: InsertionRecipe, split: str, index: int, seed: int
) -> DemonstrationSpec:
    """``recipe.spec(split, index, seed)``: the specification of one demonstration."""
    return recipe.spec(split, index, seed)


_WORKPIECES = ("square-peg", "usb", "usb-b", "pipe", "ring")
# One cycle of 14: two insertions of each of the five workpieces of segdmp.sim (10/14), two
# pick-and-place onto a shelf without insertion and two put-downs on the bench (the paper's main
# source of false positives).
_CYCLE = (*((w, 2) for w in _WORKPIECES), ("pick-place", 2), ("put-down", 2))

INSERTION_V1 = register_recipe(
    InsertionRecipe(
        name="insertion-v1",
        splits={
            "train": SplitRecipe(1008, _CYCLE, (0, 1_000_000)),
            "val": SplitRecipe(96, _CYCLE, (1_000_000, 2_000_000)),
            "test": SplitRecipe(58, _CYCLE, (2_000_000, 3_000_000)),
        },
        goal_offset_range_m=0.05,
        goal_cell_m=0.01,
        goal_yaw_range_rad=float(np.deg2rad(15.0)),
        insertion_tasks=_WORKPIECES,
        # Simulator internals no detector uses (as pick-place-v1 leaves out): ~40 % smaller.
        dropped_fields=("angular_velocity_radps", "human_force_N", "joint_positions_rad"),
    )
)
"""The published recipe of ``insertion-v1``."""
