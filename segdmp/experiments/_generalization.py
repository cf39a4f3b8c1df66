"""The paper's Experiment 2 (Sec. V-C.2, Fig. 7): regular vs segmented DMPs on a moved target.

A USB insertion is taught once. The insertion target (the socket rig) is then moved in 5 mm
steps along x and along y of the robot base frame (0, +-5, +-10, +-15 mm), and both primitives
are replayed: the segmented one with only its insertion segment moved (the insertion approach
retargeted, see :mod:`segdmp.experiments._task_primitive`); the regular one as the paper's
baseline, one DMP from the start to the insertion end (the release) with the retraction joined
after it and as many kernels in total, with that DMP's goal moved to the new insertion end
(the demonstrated insertion end plus the offset) and the retraction starting there. Both run at
the demonstrated speed and, as every execution of the kit, with the force P-controller of
eqs. 13-14 during their insertion phase (``force_control=False``: the stiff replay), so the
only difference is segmentation.

For each run the record holds the outcome, the peak part-fixture contact force and the
insertion path error: the largest distance from the executed TCP path during the insertion
phase to the demonstrated insertion path translated to the new target
(:func:`~segdmp.experiments.insertion_path_error_m`). The zero offset is the same target for
both axes, so it is run once per method and reported under both.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from segdmp.data import Demonstration
from segdmp.experiments._task_primitive import (
    TaskPrimitive,
    insertion_path_error_m,
    learn_regular,
    learn_segmented,
)
from segdmp.segment import segment_task

__all__ = [
    "GeneralizationRecord",
    "DEFAULT_OFFSETS_MM",
    "execute_primitive",
    "run_generalization",
    "plot_generalization",
]

DEFAULT_OFFSETS_MM = (-15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0)
MAX_OFFSET_MM = 50.0
"""Targets further than this from the taught one leave the bench area the cell models."""
_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0])}


@dataclasses.dataclass(frozen=True)
class GeneralizationRecord:
    """One replay of Experiment 2 (JSON-friendly fields, SI units except where named)."""

    axis: str
    offset_mm: float
    method: str
    success: bool
    failure: str | None
    insertion_path_error_mm: float | None
    peak_force_N: float
    executed_path_m: np.ndarray = dataclasses.field(repr=False, compare=False)

    def to_dict(self) -> dict:
        return {
            "axis": self.axis,
            "offset_mm": round(self.offset_mm, 3),
            "method": self.method,
            "success": bool(self.success),
            "failure": self.failure,
            "insertion_path_error_mm": None
            if self.insertion_path_error_mm is None
            else round(self.insertion_path_error_mm, 3),
            "peak_force_N": round(self.peak_force_N, 3),
        }


def execute_primitive(
    primitive: TaskPrimitive,
    task: str,
    offset_m,
    yaw_rad: float = 0.0,
    speed_factors=None,
    force_control=True,
    seed: int = 0,
    controller="track",
    force_control_from: str = "insertion",
    grasp=None,
):
    """Generalize ``primitive`` to the moved target, run it in the cell, measure the insertion.

    ``force_control``: True (default) runs the force P-controller (eqs. 13-14, default gains)
    during the moved primitive's insertion phase and position control elsewhere; a
    :class:`segdmp.dmp.ForceCoupling` is used as given; False runs the stiff replay.
    ``controller``: as :func:`segdmp.sim.execute`, e.g. ``"spiral-search"``, which wraps the
    same force control in the insertion phase.
    ``force_control_from``: the phase from whose start to the insertion's end the controller
    acts (its insertion window): ``"insertion"`` (default, the paper) or an earlier one, e.g.
    ``"insertion_approach"``, so that a contact the moved approach makes before the insertion
    begins meets force control (and a search) instead of stiff position control.
    ``grasp``: a :class:`segdmp.sim.GraspModel` (default the stiff grasp), e.g. a compliant one
    that gives way above a force.

    Returns
    -------
    outcome : segdmp.sim.ExecutionOutcome
    insertion_path_error_m : float or None
        None when the execution stopped before the insertion phase began.
    executed_insertion_m : (K, 3) array
        The executed TCP positions during the insertion phase.
    """
    from segdmp import sim

    moved = primitive.generalized(offset_m, yaw_rad)
    rollout = moved.rollout(speed_factors)
    windows = moved.phase_windows_s(speed_factors)
    start_s, end_s = windows["insertion"]
    if force_control_from not in windows or windows[force_control_from][0] > start_s:
        raise ValueError(
            f"force_control_from: {force_control_from!r} is not a phase at or before the "
            f"insertion; use one of {[p for p, (s, _) in windows.items() if s <= start_s]}"
        )
    controlled_s = (windows[force_control_from][0], end_s)
    outcome = sim.execute(
        (rollout.t, rollout.positions, rollout.quaternions),
        moved.event_times(speed_factors),
        task=task,
        goal_offset_m=offset_m,
        goal_yaw_rad=yaw_rad,
        force_control=force_control,
        seed=seed,
        insertion_window_s=controlled_s,
        controller=controller,
        grasp=grasp,
    )
    recording = outcome.recording
    executed = np.zeros((0, 3))
    if recording is not None:
        mask = (recording.t_s >= start_s - 1e-9) & (recording.t_s <= end_s + 1e-9)
        executed = np.array(recording.position_m[mask])
    error = (
        insertion_path_error_m(executed, primitive.demonstration_insertion_m, offset_m, yaw_rad)
        if len(executed)
        else None
    )
    return outcome, error, executed


def _replay(
    primitive: TaskPrimitive, task: str, offset_m: np.ndarray, seed: int, force_control: bool
):
    """One replay of Experiment 2: a pure task for :class:`segdmp._parallel.WorkPool`.

    Returns only what a record needs (small enough to travel back from a remote worker).
    """
    outcome, error, executed = execute_primitive(
        primitive, task, offset_m, seed=seed, force_control=force_control
    )
    return bool(outcome.success), outcome.failure, error, float(outcome.peak_force_N), executed


def run_generalization(
    demo: Demonstration | None = None,
    task: str = "usb",
    seed: int = 0,
    offsets_mm: Sequence[float] = DEFAULT_OFFSETS_MM,
    axes: Sequence[str] = ("x", "y"),
    methods: Sequence[str] = ("regular", "segmented"),
    n_kernels: int = 50,
    progress: bool = False,
    jobs: int = 1,
    scheduler: str | None = None,
    force_control: bool = True,
) -> tuple[Demonstration, list[GeneralizationRecord]]:
    """Teach once (or use ``demo``), then replay both methods at every offset.

    Parameters
    ----------
    demo : Demonstration, optional
        The taught insertion; default ``segdmp.sim.teach(task, seed=seed)``.
    progress : bool
        Show a tqdm bar over the replays.
    force_control : bool
        Run each replay's insertion phase under the force P-controller (eqs. 13-14; the
        default) or stiff throughout (False).
    jobs, scheduler
        Where the replays run (:class:`segdmp._parallel.WorkPool`): in this process
        (``jobs=1``), on a local Dask cluster of ``jobs`` workers, or on the cluster at
        ``scheduler``; each replay is a pure function of the primitive, offset and seed, so the
        records are the same wherever they run.

    Returns
    -------
    demo, records
    """
    from segdmp._parallel import WorkPool

    for axis in axes:
        if axis not in _AXES:
            raise ValueError(f"axes: {axis!r} is not one of {sorted(_AXES)}")
    for offset_mm in offsets_mm:
        if not np.isfinite(offset_mm) or abs(offset_mm) > MAX_OFFSET_MM:
            raise ValueError(
                f"offsets_mm: {offset_mm!r} is not a finite offset within "
                f"+-{MAX_OFFSET_MM:g} mm of the taught target"
            )
    unknown = set(methods) - {"segmented", "regular"}
    if unknown:
        raise ValueError(f"methods: unknown {sorted(unknown)}; use ['regular', 'segmented']")
    # Reach the cluster first: a wrong address fails at once, not after the teaching.
    with WorkPool(jobs=jobs, scheduler=scheduler) as pool:
        return _teach_and_replay(
            pool, demo, task, seed, offsets_mm, axes, methods, n_kernels, progress, force_control
        )


def _teach_and_replay(
    pool, demo, task, seed, offsets_mm, axes, methods, n_kernels, progress, force_control
):
    """The body of :func:`run_generalization`, its replays on ``pool``."""
    from segdmp import sim

    learners = {"segmented": learn_segmented, "regular": learn_regular}
    if demo is None:
        demo = sim.teach(task, seed=seed)
    segmentation = segment_task(demo)
    primitives = {m: learners[m](demo, segmentation, n_kernels) for m in methods}
    runs = [(m, 0.0, None) for m in methods]
    runs += [(m, o, a) for a in axes for o in offsets_mm if o != 0.0 for m in methods]
    arguments = [
        (
            primitives[method],
            task,
            np.zeros(3) if axis is None else _AXES[axis] * offset_mm / 1000.0,
            seed,
            bool(force_control),
        )
        for method, offset_mm, axis in runs
    ]
    records: list[GeneralizationRecord] = []
    results = pool.map_unordered(_replay, arguments, progress=progress, desc="replays", unit="run")
    for position, (success, failure, error, peak_force_N, executed) in results:
        method, offset_mm, axis = runs[position]
        for record_axis in [axis] if axis else list(axes):
            records.append(
                GeneralizationRecord(
                    axis=record_axis,
                    offset_mm=float(offset_mm),
                    method=method,
                    success=success,
                    failure=failure,
                    insertion_path_error_mm=None if error is None else 1000.0 * error,
                    peak_force_N=peak_force_N,
                    executed_path_m=executed,
                )
            )
    records.sort(key=lambda r: (r.axis, r.method, r.offset_mm))
    return demo, records


def plot_generalization(
    demo: Demonstration, records: Sequence[GeneralizationRecord], path: str | Path | None = None
):
    """The Fig. 7 plot: executed insertion paths per method and axis, failures marked.

    One panel per (method, axis): the TCP's horizontal coordinate along the axis against its
    height, during the insertion phase, for every offset, shifted back by the offset so that a
    perfect generalization lies on the demonstrated path (black). Returns the figure; writes
    it atomically as PNG when ``path`` is given.
    """
    import io

    import matplotlib.pyplot as plt

    from segdmp._atomic import atomic_write_bytes

    methods = sorted({r.method for r in records}, key=("regular", "segmented").index)
    axes_names = sorted({r.axis for r in records})
    fig, panels = plt.subplots(
        len(axes_names),
        len(methods),
        figsize=(5 * len(methods), 3.6 * len(axes_names)),
        squeeze=False,
        sharey=True,
    )
    offsets = sorted({r.offset_mm for r in records})
    colours = plt.cm.coolwarm(np.linspace(0, 1, len(offsets)))
    segmentation = segment_task(demo)
    start, stop = segmentation.phases["insertion"]
    reference = demo.position_m[start : stop + 1]
    for row, axis in enumerate(axes_names):
        k = "xy".index(axis)
        for col, method in enumerate(methods):
            ax = panels[row][col]
            ax.plot(
                1000 * reference[:, k], 1000 * reference[:, 2], "k-", lw=2.5, label="demonstration"
            )
            for record in (r for r in records if r.axis == axis and r.method == method):
                colour = colours[offsets.index(record.offset_mm)]
                path_m = record.executed_path_m
                if len(path_m) == 0:
                    continue
                shifted = 1000 * path_m[:, k] - record.offset_mm
                style = "-" if record.success else "--"
                ax.plot(
                    shifted,
                    1000 * path_m[:, 2],
                    style,
                    color=colour,
                    lw=1.2,
                    label=f"{record.offset_mm:+.0f} mm" + ("" if record.success else " (fail)"),
                )
            ax.set_title(f"{method} DMP, target moved along {axis}")
            ax.set_xlabel(f"{axis} - offset [mm]")
            ax.set_ylabel("z [mm]")
            ax.grid(alpha=0.3)
    panels[0][-1].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    if path is not None:
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=110)
        atomic_write_bytes(path, buffer.getvalue())
    return fig
