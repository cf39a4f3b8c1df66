"""The headline pipeline: one demonstration in, a segmented DMP replayed on a moved target out.

``teach -> detect -> segment -> learn -> generalize -> execute -> report``, as the paper's method
(Sec. IV-B) on the simulated cell. The report is a folder with ``summary.json``, a plot of the
demonstration's signals with the five phases shaded, a 3-D plot of demonstrated and executed
paths, and a meshcat page of the execution.
"""

from __future__ import annotations

import dataclasses
import io
import json
import time
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from segdmp._atomic import atomic_write_bytes, atomic_write_text
from segdmp.data import PHASE_COLOURS, Demonstration, Phase
from segdmp.experiments._generalization import execute_primitive
from segdmp.experiments._task_primitive import DEFAULT_SPEED_FACTORS, learn_segmented
from segdmp.segment import PHASE_NAMES, TaskSegmentation, ground_truth_detector, segment_task

__all__ = [
    "PipelineResult",
    "DETECTORS",
    "PIPELINE_FILES",
    "make_detector",
    "plot_phases",
    "run_pipeline",
]

PIPELINE_FILES = (
    "summary.json",
    "phases.png",
    "paths.png",
    "demonstration.npz",
    "execution.html",
)
"""The files :func:`run_pipeline` writes into ``out_dir``."""

DETECTORS = ("cnn", "threshold", "ground-truth")


def make_detector(name: str, weights: str | Path | None = None):
    """A detector for :func:`segdmp.segment.segment_task` by name.

    ``cnn``: the shipped (or given) CNN weights; ``threshold``: the force-threshold baseline of
    :mod:`segdmp.cnn`; ``ground-truth``: the simulator's labels (for teaching).
    """
    if name == "ground-truth":
        return ground_truth_detector
    if name == "threshold":
        from segdmp.cnn import ForceThresholdDetector

        detector = ForceThresholdDetector()
        return lambda demo: detector.detect(demo)
    if name == "cnn":
        from segdmp.cnn import detect_insertions, load_detector

        model, _ = load_detector(weights)
        return lambda demo: detect_insertions(model, demo).segments
    raise ValueError(f"detector: {name!r} is not one of {DETECTORS}")


@dataclasses.dataclass(frozen=True)
class PipelineResult:
    """What one pipeline run produced (see :meth:`summary` for the JSON)."""

    demo: Demonstration
    segmentation: TaskSegmentation
    outcome: object
    insertion_path_error_m: float | None
    offset_m: np.ndarray
    yaw_rad: float
    detector: str
    speed_factors: Mapping[str, float]
    force_control: bool
    timings_s: Mapping[str, float]
    files: Mapping[str, str]
    approach_rule: str = "path"

    def summary(self) -> dict:
        outcome = self.outcome.to_dict()
        return {
            "task": self.demo.metadata.get("task"),
            "success": outcome["success"],
            "failure": outcome["failure"],
            "peak_force_N": outcome["peak_force_N"],
            "insertion_path_error_mm": None
            if self.insertion_path_error_m is None
            else round(1000.0 * self.insertion_path_error_m, 3),
            "offset_mm": [round(1000.0 * float(v), 3) for v in self.offset_m],
            "yaw_deg": round(float(np.degrees(self.yaw_rad)), 3),
            "detector": self.detector,
            "force_control": self.force_control,
            "speed_factors": dict(self.speed_factors),
            "phases": {
                name: {
                    "start": int(a),
                    "stop": int(b),
                    "start_s": round(float(self.demo.t_s[a] - self.demo.t_s[0]), 3),
                }
                for name, (a, b) in self.segmentation.phases.items()
            },
            "approach_rule": self.approach_rule,
            "approach_point_index": int(self.segmentation.approach_point_index),
            "execution": outcome,
            "timings_s": {k: round(v, 2) for k, v in self.timings_s.items()},
            "files": dict(self.files),
        }


def _save_figure(fig, path: Path) -> None:
    import matplotlib.pyplot as plt

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    atomic_write_bytes(path, buffer.getvalue())


def plot_phases(demo: Demonstration, segmentation: TaskSegmentation, title: str | None = None):
    """Forces, torques and velocities of the demonstration with the five phases shaded.

    The phases take the kit's phase colours (:data:`segdmp.data.PHASE_COLOURS`, as the 3-D pages);
    the legends sit outside the axes, above them (phases) and to their right (signals), so no
    curve is hidden. ``title`` defaults to one naming the demonstration's task.
    """
    import matplotlib.pyplot as plt

    t = demo.t_s - demo.t_s[0]
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    signals = [
        (demo.force_N, "force [N]", ("Fx", "Fy", "Fz")),
        (demo.torque_Nm, "torque [N m]", ("Tx", "Ty", "Tz")),
        (demo.linear_velocity_mps, "velocity [m/s]", ("Vx", "Vy", "Vz")),
    ]
    line_colours = ("black", "tab:cyan", "tab:olive")  # none of them a phase colour
    spans = []
    for ax, (values, label, names) in zip(axes, signals, strict=True):
        for name in PHASE_NAMES:
            a, b = segmentation.phases[name]
            span = ax.axvspan(
                t[a],
                t[min(b, len(t) - 1)],
                color=PHASE_COLOURS[Phase[name.upper()]],
                alpha=0.18,
                lw=0,
                label=name.replace("_", " "),
            )
            if ax is axes[0]:
                spans.append(span)
        lines = [
            ax.plot(t, values[:, k], lw=0.8, color=line_colours[k], label=names[k])[0]
            for k in range(3)
        ]
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(
            handles=lines, loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False
        )
    fig.legend(
        handles=spans,
        loc="upper center",
        bbox_to_anchor=(0.45, 0.955),
        ncol=len(PHASE_NAMES),
        fontsize=8,
        frameon=False,
    )
    task = demo.metadata.get("task") if isinstance(demo.metadata, dict) else None
    fig.suptitle(
        title or f"The demonstration{f' ({task})' if task else ''} and its five phases",
        fontsize=11,
    )
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    return fig


def _with_phases(recording: Demonstration, windows: Mapping[str, tuple[float, float]]):
    """The recording with each sample labelled by the primitive's phase window it falls in."""
    phase = np.full(recording.n_samples, int(Phase.OTHER), dtype=np.int8)
    for name, (start_s, end_s) in windows.items():
        inside = (recording.t_s >= start_s - 1e-9) & (recording.t_s <= end_s + 1e-9)
        phase[inside & (phase == int(Phase.OTHER))] = int(Phase[name.upper()])
    return recording.replace(phase=phase)


def _plot_paths(demo: Demonstration, outcome, offset_m):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    p = 1000 * demo.position_m
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "k-", lw=1.5, label="demonstration")
    if outcome.recording is not None:
        e = 1000 * outcome.recording.position_m
        ax.plot(
            e[:, 0],
            e[:, 1],
            e[:, 2],
            "-",
            color="tab:orange",
            lw=1.2,
            label=f"executed, target moved {np.round(1000 * offset_m, 1).tolist()} mm",
        )
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def run_pipeline(
    task: str = "usb",
    offset_m=(0.01, 0.0, 0.0),
    yaw_rad: float = 0.0,
    seed: int = 0,
    detector: str = "cnn",
    weights: str | Path | None = None,
    speed_factors: Mapping[str, float] | None = DEFAULT_SPEED_FACTORS,
    force_control: bool = True,
    n_kernels: int = 50,
    out_dir: str | Path | None = None,
    render: bool = True,
    progress=None,
    approach_rule: str = "path",
) -> PipelineResult:
    """Teach, detect, segment, learn, generalize, execute and report (paper Sec. IV-B).

    Parameters
    ----------
    task : str
        An insertion task of :data:`segdmp.sim.TASKS`.
    offset_m, yaw_rad
        Where the insertion target moves to (base frame).
    detector : {"cnn", "threshold", "ground-truth"}
        How the insertion is found (:func:`make_detector`).
    speed_factors : mapping, optional
        Per-phase speed (default :data:`DEFAULT_SPEED_FACTORS`); None replays at demo speed.
    force_control : bool
        Apply the paper's force P-controller (eqs. 13-14) during the insertion phase (default);
        False replays stiffly.
    out_dir : path, optional
        Folder for ``summary.json``, ``phases.png``, ``paths.png`` and ``execution.html``.
    progress : callable, optional
        ``progress(stage_name)`` is called as each stage begins (e.g. to advance a tqdm bar).
    approach_rule : {"path", "height"}
        Where the insertion phase starts (:func:`segdmp.segment.segment_task`): 50 mm of path
        back from the insertion's end (the paper's rule, default) or 50 mm above it.
    """
    from segdmp import sim
    from segdmp._atomic import check_writable_folder

    offset = np.asarray(offset_m, dtype=float).reshape(3)
    timings: dict[str, float] = {}
    # refuse damaged weights and an unwritable report folder before minutes of teaching
    if out_dir is not None:
        check_writable_folder(out_dir)
    started = time.perf_counter()
    detect = make_detector(detector, weights)
    load_s = time.perf_counter() - started

    def timed(name: str, function, *args, **kwargs):
        if progress:
            progress(name)
        started = time.perf_counter()
        value = function(*args, **kwargs)
        timings[name] = time.perf_counter() - started
        return value

    demo = timed("teach", sim.teach, task, seed=seed)
    if progress:
        progress("detect")
    timings["detect"] = load_s
    segmentation = timed("segment", segment_task, demo, detect, approach_rule=approach_rule)
    primitive = timed("learn", learn_segmented, demo, segmentation, n_kernels)
    outcome, error, _ = timed(
        "execute",
        execute_primitive,
        primitive,
        task,
        offset,
        yaw_rad,
        speed_factors,
        bool(force_control),
        seed=seed,
    )
    if progress:
        progress("report")
    started = time.perf_counter()
    files: dict[str, str] = {}
    result = PipelineResult(
        demo,
        segmentation,
        outcome,
        error,
        offset,
        float(yaw_rad),
        detector,
        dict(speed_factors or {}),
        bool(force_control),
        timings,
        files,
        approach_rule,
    )
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        _save_figure(plot_phases(demo, segmentation), out / "phases.png")
        files["phases_plot"] = "phases.png"
        _save_figure(_plot_paths(demo, outcome, offset), out / "paths.png")
        files["paths_plot"] = "paths.png"
        demo.save(out / "demonstration.npz")
        files["demonstration"] = "demonstration.npz"
        if render and outcome.recording is not None:
            from segdmp.viz import write_scene_page

            windows = primitive.phase_windows_s(speed_factors)
            moved_mm = ", ".join(f"{v:+.1f}" for v in 1000 * offset)
            write_scene_page(
                _with_phases(outcome.recording, windows),
                out / "execution.html",
                title=f"Segmented DMP executed: {task}, target moved ({moved_mm}) mm",
                caption=(
                    f"The executed TCP path, coloured by the primitive's phase; "
                    f"{'success' if outcome.success else 'failure'}, peak contact force "
                    f"{outcome.peak_force_N:.1f} N. Drag to turn, scroll to zoom."
                ),
            )
            files["scene_page"] = "execution.html"
        timings["report"] = time.perf_counter() - started
        atomic_write_text(out / "summary.json", json.dumps(result.summary(), indent=2) + "\n")
    return result
