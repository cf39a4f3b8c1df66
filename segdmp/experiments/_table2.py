"""The paper's Table II (Sec. V-C.3, VI-C): success rates at the original goal and at new goals.

For every insertion task, ``N`` simulated demonstrators each teach the task once (the
demonstrator seeds come from the master seed through :class:`numpy.random.SeedSequence`, one
stream per task name, so adding a task does not change another's demonstrators; the style is
drawn from the seed as :func:`segdmp.sim.teach` does). Each demonstration is learned by every
method (:data:`METHODS`: the regular and the segmented DMP; the segmented DMP with its approach
point 50 mm above the insertion end, the paper's alternative rule; each segmented one also with
a search) and executed under the paper's three conditions and two more:

- ``original`` (I): at the demonstrated goal;
- ``position`` (II): the socket moved in the table plane by a random offset of up to
  :data:`MAX_OFFSET_MM` (uniform over the disc);
- ``position+rotation`` (III): the socket moved by another such offset *and* turned about its
  hole axis (the vertical) by a random yaw of up to :data:`MAX_YAW_DEG` either way. The cell
  turns the fixture itself (``goal_yaw_rad``); the segmented primitive turns its insertion
  segment rigidly about the moved hole axis, the regular one turns its goal orientation;
- ``compliant-grasp``: the (III) target, the part held by a compliant grasp
  (:data:`COMPLIANT_GRASP_FORCE_LIMIT_N`: pads that give way above 20 N, so the part shifts
  and tilts in them under contact) instead of the cell's stiff one. The paper traces its
  (III) failures to the compliance of its grasp; the kit's grasp is stiff unless told
  otherwise, and this column measures what compliance changes on the same targets;
- ``tilted-grasp``: the same target and compliant grasp, the part turned in the pads about the
  axis between them by a random tilt of up to :data:`MAX_GRASP_TILT_DEG` either way, as a
  compliant grasp leaves it after pickup: the paper's mechanism, an orientation error the part
  brings to the hole.

Both targets are drawn from the demonstrator's seed, so every method meets the same targets.
The paper re-taught each new goal (Fig. 6 D), here the new goal is given to the primitive
exactly, as in Experiment 2: what is measured is how each primitive generalizes, not how a
human teaches a goal.

A demonstration whose teaching fails (the simulated human did not seat the part, or the
recording cannot be segmented) is recorded as such, executes nothing, and is left out of the
rates; the summary counts it. The paper's Table II (:data:`PAPER_TABLE2`) reports the segmented
method only, for four of the kit's five pieces.

Each demonstration is one pure task (teach, learn, execute every condition and method) for
:class:`segdmp._parallel.WorkPool`; with ``out_dir`` its result is written atomically as one
JSON file per demonstration, and a rerun reuses and checks the files already there.
"""

from __future__ import annotations

import dataclasses
import json
import math
import zlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from segdmp._stats import wilson_interval
from segdmp.experiments._task_primitive import (
    learn_regular,
    learn_segmented,
    learn_segmented_height,
)

__all__ = [
    "COMPLIANT_GRASP_FORCE_LIMIT_N",
    "MAX_GRASP_TILT_DEG",
    "CONDITIONS",
    "DEMONSTRATION_FORMAT",
    "MAX_OFFSET_MM",
    "MAX_YAW_DEG",
    "METHODS",
    "Method",
    "PAPER_CONDITIONS",
    "PAPER_TABLE2",
    "TABLE2_FORMAT",
    "Table2FileError",
    "Table2Record",
    "demonstration_seeds",
    "draw_grasp_tilt_deg",
    "draw_targets",
    "execute_with_search",
    "format_table2",
    "run_demonstration",
    "run_table2",
    "summarize_table2",
    "table2_report",
    "wilson_interval",
]

CONDITIONS = ("original", "position", "position+rotation", "compliant-grasp", "tilted-grasp")
"""The paper's three columns, (I) original goal, (II) new position, (III) position and yaw, and
(III) again with a compliant grasp, and with the part tilted in it."""
PAPER_CONDITIONS = CONDITIONS[:3]
"""The conditions of the paper's Table II; a demonstration file without ``conditions`` holds
these."""
COMPLIANT_GRASP_FORCE_LIMIT_N = 20.0
"""The grasp constraint's force cap of the ``compliant-grasp`` condition, N: the softer of the
two caps ``bench/grasp_compliance.py`` compares with the stiff grasp (a push of tens of newtons,
which a jam or a rim contact gives, turns and shifts the part in the pads)."""
MAX_GRASP_TILT_DEG = 3.0
"""Largest tilt of the part in the pads of the ``tilted-grasp`` condition, either way."""
_GRASP_CONDITIONS = ("compliant-grasp", "tilted-grasp")
MAX_OFFSET_MM = 15.0
"""Largest distance of a new goal from the demonstrated one, in the table plane."""
MAX_YAW_DEG = 15.0
"""Largest turn of the new goal about the hole axis, either way."""
DEMONSTRATION_FORMAT = "segdmp-table2-demonstration/1"
TABLE2_FORMAT = "segdmp-table2-report/1"

# Paper Table II: success rates of the segmented DMP per workpiece and condition ("Original
# Goal", "Position Change", "Position & Rotation Change", "Total"), transcribed as printed.
# The paper has no USB-B column; "all" is its "All Pieces" column (the summary's "all" pools
# whichever tasks were run, USB-B included).
PAPER_TABLE2: Mapping[str, Mapping[str, float]] = {
    "square-peg": {
        "original": 1.0,
        "position": 0.8148,
        "position+rotation": 0.7037,
        "total": 0.7937,
    },
    "ring": {"original": 1.0, "position": 0.6296, "position+rotation": 0.2593, "total": 0.5238},
    "usb": {"original": 1.0, "position": 0.7778, "position+rotation": 0.5769, "total": 0.7258},
    "pipe": {"original": 1.0, "position": 0.963, "position+rotation": 0.6667, "total": 0.8413},
    "all": {"original": 1.0, "position": 0.7963, "position+rotation": 0.5514, "total": 0.7211},
}
PAPER_METHOD = "segmented"
"""The method the paper's Table II reports."""

_TASK_STREAM = 2
_TARGET_STREAM = 7


class Table2FileError(ValueError):
    """A demonstration file in the output folder is not one this run can reuse."""


@dataclasses.dataclass(frozen=True)
class Method:
    """How one method turns a demonstration into executions.

    ``learn(demo, segmentation, n_kernels)`` returns a :class:`TaskPrimitive`;
    ``execute(primitive, task, offset_m, yaw_rad, force_control=..., seed=..., grasp=...)``
    returns what :func:`segdmp.experiments.execute_primitive` does (its first item, the outcome,
    is used; ``grasp`` is a :class:`segdmp.sim.GraspModel` or None for the stiff one). Both must
    be module-level functions: they travel to the workers by name.
    """

    name: str
    learn: Callable
    execute: Callable | None = None

    def run(self, primitive, task, offset_m, yaw_rad, force_control, seed, grasp=None):
        from segdmp.experiments._generalization import execute_primitive

        execute = self.execute or execute_primitive
        return execute(
            primitive,
            task,
            offset_m,
            yaw_rad,
            force_control=force_control,
            seed=seed,
            grasp=grasp,
        )[0]


def _grasp_of(condition: str, demo_seed: int):
    """The grasp a condition's executions hold the part with (None: the cell's stiff one)."""
    from segdmp.sim import GraspModel

    if condition == "compliant-grasp":
        return GraspModel(COMPLIANT_GRASP_FORCE_LIMIT_N)
    if condition == "tilted-grasp":
        tilt_rad = math.radians(draw_grasp_tilt_deg(demo_seed))
        return GraspModel(COMPLIANT_GRASP_FORCE_LIMIT_N, tilt_rad=tilt_rad)
    return None


def execute_with_search(
    primitive, task, offset_m, yaw_rad=0.0, force_control=True, seed=0, grasp=None
):
    """Execute ``primitive`` with force control and a spiral search from the insertion approach on.

    The segmented primitive's moved insertion approach can meet the fixture before its insertion
    phase begins (its lateral motion still converging on the moved goal as it descends), where
    the paper's execution is stiff. Here the force controller of eqs. 13-14 acts from the start
    of the insertion approach to the end of the insertion, and a
    :class:`~segdmp.sim.SpiralSearch` takes over when the part stalls against the fixture. Past
    the paper, whose future work this is. Arguments and result as
    :func:`segdmp.experiments.execute_primitive`; ``force_control=False`` runs the stiff replay.
    """
    return _execute_searching(
        "spiral-search", primitive, task, offset_m, yaw_rad, force_control, seed, grasp
    )


def execute_with_guarded_search(
    primitive, task, offset_m, yaw_rad=0.0, force_control=True, seed=0, grasp=None
):
    """As :func:`execute_with_search`, with an :class:`~segdmp.sim.InsertionGuard`: the
    primitive's clock slows while the part pushes back (and its speed is capped at 20 mm/s
    from the insertion approach on), and the spiral starts when the guarded path waits
    without progress (``controller="guarded-spiral-search"``)."""
    return _execute_searching(
        "guarded-spiral-search", primitive, task, offset_m, yaw_rad, force_control, seed, grasp
    )


def _execute_searching(controller, primitive, task, offset_m, yaw_rad, force_control, seed, grasp):
    """``primitive`` under force control from the insertion approach on, with the registered
    search ``controller`` (stiff, ``"track"``, when ``force_control`` is False)."""
    from segdmp.experiments._generalization import execute_primitive

    return execute_primitive(
        primitive,
        task,
        offset_m,
        yaw_rad,
        force_control=force_control,
        seed=seed,
        controller=controller if force_control else "track",
        force_control_from="insertion_approach",
        grasp=grasp,
    )


METHODS: dict[str, Method] = {
    "regular": Method("regular", learn_regular),
    "segmented": Method("segmented", learn_segmented),
    "segmented+search": Method("segmented+search", learn_segmented, execute_with_search),
    "segmented-height": Method("segmented-height", learn_segmented_height),
    "segmented-height+search": Method(
        "segmented-height+search", learn_segmented_height, execute_with_search
    ),
    "segmented-height+guarded-search": Method(
        "segmented-height+guarded-search", learn_segmented_height, execute_with_guarded_search
    ),
}
"""The methods :func:`run_table2` knows by name; add a :class:`Method` to compare another."""


@dataclasses.dataclass(frozen=True)
class Table2Record:
    """One execution: a demonstration's primitive of one method under one condition.

    ``time_to_insert_s`` is the time from the part's arrival at the entrance (its first
    contact with the fixture, or the part within 10 mm of the axis and 5 mm above the
    entrance, whichever comes first) until it first reaches its seat depth, for a successful
    execution; None otherwise. ``grasp_tilt_deg``: the part's tilt in the pads (the
    ``tilted-grasp`` condition only, else None and not written).
    """

    task: str
    demo_seed: int
    condition: str
    method: str
    offset_mm: tuple[float, float]
    yaw_deg: float
    success: bool
    failure: str | None
    peak_force_N: float
    time_to_insert_s: float | None
    grasp_tilt_deg: float | None = None

    def to_dict(self) -> dict:
        out = {
            "task": self.task,
            "demo_seed": int(self.demo_seed),
            "condition": self.condition,
            "method": self.method,
            "offset_mm": [round(float(v), 3) for v in self.offset_mm],
            "yaw_deg": round(float(self.yaw_deg), 3),
            "success": bool(self.success),
            "failure": self.failure,
            "peak_force_N": round(float(self.peak_force_N), 3),
            "time_to_insert_s": None
            if self.time_to_insert_s is None
            else round(float(self.time_to_insert_s), 3),
        }
        if self.grasp_tilt_deg is not None:
            out["grasp_tilt_deg"] = round(float(self.grasp_tilt_deg), 3)
        return out


def demonstration_seeds(seed: int, task: str, n: int) -> list[int]:
    """The ``n`` demonstrator seeds of ``task``: one :class:`~numpy.random.SeedSequence`
    child per demonstration, keyed by the master seed and the task name."""
    key = zlib.crc32(task.encode("utf-8"))
    return [
        int(
            np.random.SeedSequence(int(seed), spawn_key=(_TASK_STREAM, key, k)).generate_state(1)[0]
        )
        & 0x7FFFFFFF
        for k in range(int(n))
    ]


def draw_targets(demo_seed: int) -> dict[str, tuple[tuple[float, float], float]]:
    """The goal of each condition for the demonstrator ``demo_seed``: ``(offset_mm, yaw_deg)``.

    The offsets are uniform over the disc of radius :data:`MAX_OFFSET_MM`, the yaw uniform in
    ``[-MAX_YAW_DEG, MAX_YAW_DEG]``; condition (III) draws its own offset, and
    ``compliant-grasp`` and ``tilted-grasp`` have (III)'s target.
    """
    return _draws(demo_seed)[0]


def draw_grasp_tilt_deg(demo_seed: int) -> float:
    """The part's tilt in the pads of the ``tilted-grasp`` condition for the demonstrator
    ``demo_seed``, uniform in ``[-MAX_GRASP_TILT_DEG, MAX_GRASP_TILT_DEG]``, degrees (drawn
    after the targets, which it leaves as they were)."""
    return _draws(demo_seed)[1]


def _draws(demo_seed: int) -> tuple[dict[str, tuple[tuple[float, float], float]], float]:
    rng = np.random.default_rng(np.random.SeedSequence(int(demo_seed), spawn_key=(_TARGET_STREAM,)))

    def offset() -> tuple[float, float]:
        radius = MAX_OFFSET_MM * math.sqrt(rng.uniform())
        angle = rng.uniform(0.0, 2 * math.pi)
        return radius * math.cos(angle), radius * math.sin(angle)

    position = offset()
    turned = offset()
    yaw = float(rng.uniform(-MAX_YAW_DEG, MAX_YAW_DEG))
    tilt = float(rng.uniform(-MAX_GRASP_TILT_DEG, MAX_GRASP_TILT_DEG))
    targets = {
        "original": ((0.0, 0.0), 0.0),
        "position": (position, 0.0),
        "position+rotation": (turned, yaw),
        "compliant-grasp": (turned, yaw),
        "tilted-grasp": (turned, yaw),
    }
    return targets, tilt


def _time_to_insert_s(outcome, task: str) -> float | None:
    """Ticks (125 Hz) from the entrance to the seat depth, from the outcome's insertion path."""
    from segdmp import sim
    from segdmp.sim._outcome import SEAT_TOLERANCE_M

    path = np.asarray(outcome.insertion_path_m)
    if not outcome.success or len(path) == 0:
        return None
    depth = -path[:, 2]
    seated = np.flatnonzero(depth >= sim.workpiece(task).seat_depth_m - SEAT_TOLERANCE_M)
    return None if len(seated) == 0 else float(seated[0]) / 125.0


def run_demonstration(
    task: str,
    demo_seed: int,
    methods: Sequence[Method],
    n_kernels: int = 50,
    force_control: bool = True,
    conditions: Sequence[str] = CONDITIONS,
) -> dict:
    """Teach ``task`` with demonstrator ``demo_seed``, then execute every method and condition.

    A pure task for :class:`segdmp._parallel.WorkPool`. ``conditions`` selects some of
    :data:`CONDITIONS` (their targets are the same whichever are run); the records come in
    method, then condition order.

    Returns
    -------
    dict
        ``teaching`` (``success``, ``failure``) and ``records`` (:meth:`Table2Record.to_dict`
        rows; empty when the teaching failed).
    """
    from segdmp import sim
    from segdmp.segment import segment_task

    unknown = [c for c in conditions if c not in CONDITIONS]
    if unknown:
        raise ValueError(f"conditions: unknown {unknown}; use some of {list(CONDITIONS)}")
    demo = sim.teach(task, seed=demo_seed)
    taught = demo.metadata["outcome"]
    if not taught["success"]:
        return {"teaching": {"success": False, "failure": taught["failure"]}, "records": []}
    try:
        segmentation = segment_task(demo)
    except ValueError as err:
        return {
            "teaching": {"success": False, "failure": f"unsegmentable: {err}"},
            "records": [],
        }
    records = []
    targets = draw_targets(demo_seed)
    for method in methods:
        primitive = method.learn(demo, segmentation, n_kernels)
        for condition in conditions:
            offset_mm, yaw_deg = targets[condition]
            outcome = method.run(
                primitive,
                task,
                np.array([offset_mm[0], offset_mm[1], 0.0]) / 1000.0,
                math.radians(yaw_deg),
                force_control,
                demo_seed,
                grasp=_grasp_of(condition, demo_seed),
            )
            records.append(
                Table2Record(
                    task=task,
                    demo_seed=demo_seed,
                    condition=condition,
                    method=method.name,
                    offset_mm=offset_mm,
                    yaw_deg=yaw_deg,
                    success=bool(outcome.success),
                    failure=outcome.failure,
                    peak_force_N=float(outcome.peak_force_N),
                    time_to_insert_s=_time_to_insert_s(outcome, task),
                    grasp_tilt_deg=draw_grasp_tilt_deg(demo_seed)
                    if condition == "tilted-grasp"
                    else None,
                ).to_dict()
            )
    return {"teaching": {"success": True, "failure": None}, "records": records}


def _settings(task, index, demo_seed, seed, methods, n_kernels, force_control) -> dict:
    from segdmp.sim import CONTACT_BREAKING_THRESHOLD_M

    return {
        "format": DEMONSTRATION_FORMAT,
        "task": task,
        "index": int(index),
        "demo_seed": int(demo_seed),
        "seed": int(seed),
        "methods": [m.name for m in methods],
        "conditions": list(CONDITIONS),
        "n_kernels": int(n_kernels),
        "force_control": bool(force_control),
        "contact_breaking_threshold_m": CONTACT_BREAKING_THRESHOLD_M,
        "compliant_grasp_force_limit_N": COMPLIANT_GRASP_FORCE_LIMIT_N,
        "max_grasp_tilt_deg": MAX_GRASP_TILT_DEG,
    }


def _stored_setting(stored: dict, key: str):
    """A demonstration file's setting, with what files made before a key existed mean by its
    absence: Bullet's contact breaking threshold
    (:func:`segdmp.sim.recorded_contact_threshold_m`), the paper's three conditions, and this
    run's value of a grasp setting for a file that holds no condition using it."""
    from segdmp.sim import recorded_contact_threshold_m

    if key == "contact_breaking_threshold_m":
        return recorded_contact_threshold_m(stored)
    if key == "conditions":
        return stored.get(key, list(PAPER_CONDITIONS))
    if key in _LATER_SETTINGS and key not in stored:
        value, conditions = _LATER_SETTINGS[key]
        held = _stored_setting(stored, "conditions")
        return value if not set(conditions) & set(held) else None
    return stored.get(key)


_LATER_SETTINGS = {
    "compliant_grasp_force_limit_N": (COMPLIANT_GRASP_FORCE_LIMIT_N, _GRASP_CONDITIONS),
    "max_grasp_tilt_deg": (MAX_GRASP_TILT_DEG, ("tilted-grasp",)),
}
"""Settings a file made before them lacks: what their absence means while the file holds none
of the conditions that depend on them."""


def _demonstration_path(out_dir: Path, task: str, index: int) -> Path:
    return out_dir / "demonstrations" / f"{task}-{index:03d}.json"


def _read_existing(path: Path, expected: dict) -> tuple[dict, list[str], list[str]]:
    """A demonstration file written for these settings, and the methods and conditions it
    still lacks.

    Every setting must be the same except ``methods`` and ``conditions``: a file may hold fewer
    of either than this run asks for (added later; only those are computed), never others.
    """
    try:
        stored = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise Table2FileError(f"{path}: not a demonstration file ({err})") from err
    if not isinstance(stored, dict):
        raise Table2FileError(f"{path}: not a demonstration file")
    for key, value in expected.items():
        if key not in ("methods", "conditions") and _stored_setting(stored, key) != value:
            raise Table2FileError(
                f"{path}: {key} is {_stored_setting(stored, key)!r}, this run needs {value!r}; "
                "use another output folder (or --force to recompute)"
            )
    methods = stored.get("methods")
    if not isinstance(methods, list) or not set(methods) <= set(expected["methods"]):
        raise Table2FileError(
            f"{path}: methods is {methods!r}, this run needs {expected['methods']!r} (a file "
            "may lack methods this run adds, not hold others); use another output folder "
            "(or --force to recompute)"
        )
    conditions = _stored_setting(stored, "conditions")
    if not isinstance(conditions, list) or not set(conditions) <= set(expected["conditions"]):
        raise Table2FileError(
            f"{path}: conditions is {conditions!r}, this run needs {expected['conditions']!r}; "
            "use another output folder (or --force to recompute)"
        )
    teaching = stored.get("teaching")
    records = stored.get("records")
    if not isinstance(teaching, dict) or not isinstance(records, list):
        raise Table2FileError(f"{path}: no 'teaching' or 'records'")
    wanted = {(m, c) for m in methods for c in conditions} if teaching.get("success") else set()
    found = {(r.get("method"), r.get("condition")) for r in records if isinstance(r, dict)}
    if found != wanted or len(records) != len(wanted):
        raise Table2FileError(f"{path}: records do not cover every method and condition once")
    missing = [m for m in expected["methods"] if m not in methods]
    lacking = [c for c in expected["conditions"] if c not in conditions]
    if not teaching.get("success"):
        missing, lacking = [], []  # nothing to execute: the teaching is the same whichever
    return stored, missing, lacking


def _merged(settings: dict, stored: dict | None, result: dict, path: Path | None) -> dict:
    """The entry of a demonstration: ``result`` (of the methods just run) joined to ``stored``
    (of the methods a file already held), records in method then condition order, as one run
    of every method would have written them."""
    if stored is None:
        return {**settings, **result}
    if result["teaching"] != stored["teaching"]:
        raise Table2FileError(
            f"{path}: the teaching gave {result['teaching']} now and {stored['teaching']} when "
            "the file was written (another environment?); recompute it with --force"
        )
    order = {
        (m, c): k
        for k, (m, c) in enumerate(
            (m, c) for m in settings["methods"] for c in settings["conditions"]
        )
    }
    records = sorted(
        [*stored["records"], *result["records"]], key=lambda r: order[r["method"], r["condition"]]
    )
    return {**settings, "teaching": stored["teaching"], "records": records}


def run_table2(
    tasks: Sequence[str] | None = None,
    n_demonstrations: int = 2,
    seed: int = 0,
    methods: Sequence[str | Method] = ("regular", "segmented"),
    n_kernels: int = 50,
    force_control: bool = True,
    out_dir: str | Path | None = None,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: bool = False,
    resume: bool = True,
    executor: Callable = run_demonstration,
) -> list[dict]:
    """Teach ``n_demonstrations`` per task and execute every method under every condition.

    Parameters
    ----------
    tasks : sequence of str, optional
        Insertion tasks; default every insertion workpiece of :data:`segdmp.sim.TASKS`.
    n_demonstrations : int
        Demonstrators per task (the paper's rates rest on 27 executions per piece and goal).
    seed : int
        The master seed; the demonstrators' seeds derive from it (:func:`demonstration_seeds`).
    methods : sequence of str or Method
        Names in :data:`METHODS`, or :class:`Method` objects.
    out_dir : path, optional
        Write each demonstration's result atomically to ``out_dir/demonstrations/`` as it
        arrives; results already there (for the same settings) are checked and reused, not
        recomputed (:class:`Table2FileError` when one was made with other settings). A file
        that lacks some of ``methods`` gets only those run and added (its demonstration is
        taught again for them), so a method can join a finished table without rerunning the
        others; one that lacks some of :data:`CONDITIONS` gets its methods run under those
        only. A file that lacks both is recomputed whole. An interruption leaves only
        complete files.
    jobs, scheduler
        Where the demonstrations run (:class:`segdmp._parallel.WorkPool`).
    progress : bool
        A tqdm bar over the demonstrations still to run.
    resume : bool
        Reuse the files in ``out_dir`` (True) or recompute every demonstration and replace
        its file (False).
    executor : callable
        ``executor(task, demo_seed, methods, n_kernels, force_control, conditions)`` returning
        the dict of :func:`run_demonstration` (which it is by default).

    Returns
    -------
    list of dict
        One per demonstration, in task then demonstrator order: the settings, ``teaching`` and
        ``records``.
    """
    from segdmp import sim
    from segdmp._atomic import atomic_write_text
    from segdmp._parallel import WorkPool

    insertion_tasks = [t for t in sim.TASKS if sim.workpiece(t).insertion]
    tasks = list(insertion_tasks if tasks is None else tasks)
    for task in tasks:
        if task not in insertion_tasks:
            raise ValueError(f"tasks: {task!r} is not one of {', '.join(insertion_tasks)}")
    if len(set(tasks)) != len(tasks):
        raise ValueError(f"tasks: {tasks} names a task twice")
    if isinstance(n_demonstrations, bool) or not isinstance(n_demonstrations, (int, np.integer)):
        raise ValueError(f"n_demonstrations must be an integer, got {n_demonstrations!r}")
    if n_demonstrations < 1:
        raise ValueError(f"n_demonstrations must be >= 1, got {n_demonstrations}")
    resolved = []
    for method in methods:
        if isinstance(method, Method):
            resolved.append(method)
        elif method in METHODS:
            resolved.append(METHODS[method])
        else:
            raise ValueError(f"methods: unknown {method!r}; use one of {sorted(METHODS)}")
    out = None if out_dir is None else Path(out_dir)

    by_name = {m.name: m for m in resolved}
    results: dict[tuple[str, int], dict] = {}
    pending = []  # (settings, path, the file's entry or None, the methods and conditions to run)
    for task in tasks:
        for index, demo_seed in enumerate(demonstration_seeds(seed, task, n_demonstrations)):
            settings = _settings(task, index, demo_seed, seed, resolved, n_kernels, force_control)
            path = None if out is None else _demonstration_path(out, task, index)
            if resume and path is not None and path.exists():
                stored, missing, lacking = _read_existing(path, settings)
                if not missing and not lacking:
                    nothing_run = {"teaching": stored["teaching"], "records": []}
                    entry = _merged(settings, stored, nothing_run, path)
                    if entry != stored:  # a failed teaching's file, now for more methods
                        atomic_write_text(path, json.dumps(entry, indent=2) + "\n")
                    results[task, index] = entry
                    continue
                if missing and lacking:
                    pending.append((settings, path, None, resolved, CONDITIONS))
                elif missing:
                    to_run = [by_name[m] for m in missing]
                    pending.append((settings, path, stored, to_run, CONDITIONS))
                else:
                    held = [by_name[m] for m in stored["methods"]]
                    pending.append((settings, path, stored, held, tuple(lacking)))
            else:
                pending.append((settings, path, None, resolved, CONDITIONS))
    if pending:
        arguments = [
            (s["task"], s["demo_seed"], to_run, int(n_kernels), bool(force_control), conditions)
            for s, _, _, to_run, conditions in pending
        ]
        with WorkPool(jobs=jobs, scheduler=scheduler) as pool:
            for position, result in pool.map_unordered(
                executor, arguments, progress=progress, desc="demonstrations", unit="demo"
            ):
                settings, path, stored, _, _ = pending[position]
                entry = _merged(settings, stored, result, path)
                if path is not None:
                    atomic_write_text(path, json.dumps(entry, indent=2) + "\n")
                results[settings["task"], settings["index"]] = entry
    return [results[key] for key in sorted(results, key=lambda k: (tasks.index(k[0]), k[1]))]


def summarize_table2(demonstrations: Iterable[Mapping]) -> dict:
    """Success counts, 95 % Wilson intervals and failure kinds per task, condition and method.

    ``demonstrations`` are the dicts of :func:`run_table2`. Demonstrations whose teaching
    failed are counted per task (``teaching_failures``) and contribute no executions. The row
    of task ``"all"`` pools every task.

    Returns
    -------
    dict
        ``rows``: a list of ``{task, condition, method, successes, n, rate, wilson_95,
        failures, paper_rate}`` (``rate`` None when ``n`` is 0; ``failures`` counts each kind of
        :data:`segdmp.sim.FAILURES`; ``paper_rate`` the paper's Table II figure for the
        segmented method, else None); ``demonstrations`` and ``teaching_failures`` per task.
    """
    from segdmp.sim import FAILURES

    demonstrations = list(demonstrations)
    tasks: list[str] = []
    methods: list[str] = []
    taught: dict[str, int] = {}
    failed_teaching: dict[str, int] = {}
    counts: dict[tuple[str, str, str], list] = {}
    for demo in demonstrations:
        task = demo["task"]
        if task not in tasks:
            tasks.append(task)
        taught[task] = taught.get(task, 0) + 1
        if not demo["teaching"]["success"]:
            failed_teaching[task] = failed_teaching.get(task, 0) + 1
            continue
        for record in demo["records"]:
            if record["method"] not in methods:
                methods.append(record["method"])
            for who in (task, "all"):
                counts.setdefault((who, record["condition"], record["method"]), []).append(record)
    rows = []
    for task in [*tasks, "all"] if tasks else []:
        for condition in CONDITIONS:
            for method in methods:
                records = counts.get((task, condition, method), [])
                n = len(records)
                successes = sum(bool(r["success"]) for r in records)
                failures = {kind: 0 for kind in FAILURES}
                for r in records:
                    if not r["success"]:
                        failures[r["failure"]] = failures.get(r["failure"], 0) + 1
                paper = (
                    PAPER_TABLE2.get(task, {}).get(condition) if method == PAPER_METHOD else None
                )
                rows.append(
                    {
                        "task": task,
                        "condition": condition,
                        "method": method,
                        "successes": successes,
                        "n": n,
                        "rate": successes / n if n else None,
                        "wilson_95": list(wilson_interval(successes, n)),
                        "failures": failures,
                        "paper_rate": paper,
                    }
                )
    return {
        "rows": rows,
        "demonstrations": {t: taught[t] for t in tasks},
        "teaching_failures": {t: failed_teaching.get(t, 0) for t in tasks},
    }


def format_table2(summary: Mapping) -> str:
    """The summary as a fixed-width table, the paper's rate beside each segmented row."""
    width = max([len("method"), *(len(row["method"]) for row in summary["rows"])]) + 2
    lines = [
        f"{'task':<11}{'condition':<19}{'method':<{width}}{'success':>8}  {'95 % Wilson':<13}"
        f"{'paper':>6}  failures"
    ]
    for row in summary["rows"]:
        low, high = row["wilson_95"]
        paper = "-" if row["paper_rate"] is None else f"{row['paper_rate']:.2f}"
        kinds = ", ".join(f"{k} {v}" for k, v in row["failures"].items() if v) or "-"
        lines.append(
            f"{row['task']:<11}{row['condition']:<19}{row['method']:<{width}}"
            f"{row['successes']:>4}/{row['n']:<3}  [{low:.2f}, {high:.2f}]  {paper:>6}  {kinds}"
        )
    failed = {t: k for t, k in summary["teaching_failures"].items() if k}
    taught = summary["demonstrations"]
    lines.append(
        "demonstrations: "
        + ", ".join(f"{t} {k}" for t, k in taught.items())
        + (
            "; teaching failed (left out): " + ", ".join(f"{t} {k}" for t, k in failed.items())
            if failed
            else "; every teaching succeeded"
        )
    )
    return "\n".join(lines)


def table2_report(
    demonstrations: Sequence[Mapping],
    *,
    tasks: Sequence[str],
    n_demonstrations: int,
    seed: int,
    methods: Sequence[str],
    force_control: bool = True,
    n_kernels: int = 50,
    command: str | None = None,
) -> dict:
    """The JSON-ready report: settings, :func:`~segdmp._environment.provenance`, the summary,
    the paper's Table II, and every demonstration's teaching and records (the settings include
    the cell's ``contact_breaking_threshold_m``; a report without it ran with Bullet's own).
    ``command``: the command line that makes this report (``segdmp experiment table2`` passes
    its own, without the options that do not change the results), or None."""
    from segdmp._environment import provenance
    from segdmp.sim import CONTACT_BREAKING_THRESHOLD_M

    return {
        "format": TABLE2_FORMAT,
        "command": command,
        "tasks": list(tasks),
        "n_demonstrations": int(n_demonstrations),
        "seed": int(seed),
        "methods": list(methods),
        "force_control": bool(force_control),
        "n_kernels": int(n_kernels),
        "max_offset_mm": MAX_OFFSET_MM,
        "max_yaw_deg": MAX_YAW_DEG,
        "conditions": list(CONDITIONS),
        "compliant_grasp_force_limit_N": COMPLIANT_GRASP_FORCE_LIMIT_N,
        "max_grasp_tilt_deg": MAX_GRASP_TILT_DEG,
        "contact_breaking_threshold_m": CONTACT_BREAKING_THRESHOLD_M,
        "provenance": provenance(),
        "summary": summarize_table2(demonstrations),
        "paper_table2": {task: dict(rates) for task, rates in PAPER_TABLE2.items()},
        "demonstrations": [dict(d) for d in demonstrations],
    }
