"""How sensitive are the kit's results to what a user's machine brings?

Run: ``.venv/bin/python bench/reproducibility.py [--tasks usb pipe ring] [--seeds 0 1]
[--offsets-mm 5 10] [--python OTHER_VENV/bin/python] [--jobs 2] [--json]``

The same experiments run in fresh subprocesses under perturbations a user's machine brings:

- ``threads 2``: ``OMP_NUM_THREADS`` (and MKL's, OpenBLAS's) 2 instead of 1;
- ``start +1e-12``: a 1e-12 m shift of the start state: the goal fixture when teaching, every
  pose of the replayed path, the target offset of the pipeline and of the generalizations;
- ``numpy AVX2`` and ``OpenBLAS SkylakeX`` (on a CPU with AVX-512 only): numpy without its
  AVX-512 loops (``NPY_DISABLE_CPU_FEATURES``), as on a CPU without AVX-512, and OpenBLAS with
  the AVX-512 kernels it picks on an Intel server instead of the ones it picks here
  (``OPENBLAS_CORETYPE``): the same wheels on another CPU;
- ``python OTHER`` (with ``--python``): another interpreter with the kit importable, e.g. a venv
  with another numpy or pybullet; its versions are printed.

Experiments, through the public API only: teach + exact replay for every task and seed
(``segdmp.sim.teach`` / ``segdmp.sim.execute``), a DMP fit of each taught path
(``segdmp.dmp.DMP``), the paper's pipeline with the CNN (``segdmp.experiments.run_pipeline``),
and generalizations of the regular and segmented primitives of the first task and seed
(``segdmp.experiments.execute_primitive``). The baseline is one thread, unperturbed.

For each perturbation the table gives how many outcomes flip (success or the failure's name)
and the largest change of each figure over the cases whose outcome did not flip, and from all
perturbations together the printed resolution that is stable: the finest power of ten at least
40 x the largest change, so that a printed last digit moves in at most 5 % of values (a change
d moves a rounding in a fraction 2 d / resolution of them). "exact": no change was seen;
"none": that resolution is coarser than the figure's median value, so a notebook should assert
a property (an outcome, a bound) rather than print the number. The default run takes about six
minutes on two cores; ``--tasks``, ``--seeds`` and ``--offsets-mm`` widen it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import threading
from collections.abc import Iterable
from pathlib import Path

EPSILON_M = 1e-12
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
# figure key: (label, unit)
FIGURES = {
    "samples": ("samples per demonstration", "samples"),
    "teach_peak_force_N": ("teaching peak force", "N"),
    "peak_force_N": ("execution peak force", "N"),
    "final_depth_mm": ("final depth", "mm"),
    "path_error_mm": ("insertion path error", "mm"),
    "dmp_fit_rmse_mm": ("DMP fit error (RMSE)", "mm"),
}


# -- the worker: one perturbation, every case, one JSON line per case ---------------------------
def _outcome_figures(outcome) -> dict:
    return {
        "outcome": "success" if outcome.success else str(outcome.failure),
        "peak_force_N": float(outcome.peak_force_N),
        "final_depth_mm": 1000.0 * float(outcome.final_depth_m),
    }


def _teach_replay(task: str, seed: int, epsilon: float) -> tuple[dict, object]:
    import numpy as np

    from segdmp import sim
    from segdmp.dmp import DMP

    demo = sim.teach(task, seed=seed, goal_offset_m=(epsilon, 0.0, 0.0))
    replayed = sim.execute(
        (demo.t_s, demo.position_m + epsilon, demo.quaternion_wxyz),
        sim.gripper_events_of(demo),
        task=task,
        goal_offset_m=demo.metadata.get("goal_offset_m", (0.0, 0.0, 0.0)),
        goal_yaw_rad=demo.metadata.get("goal_yaw_rad", 0.0),
        seed=seed,
    )
    fit = DMP.fit(demo.t_s - demo.t_s[0], demo.position_m, n_kernels=50).rollout().y
    rmse = float(np.sqrt(np.mean(np.sum((fit - demo.position_m) ** 2, axis=1))))
    figures = {
        "taught": bool(demo.metadata["outcome"]["success"]),
        "samples": int(demo.t_s.size),
        "teach_peak_force_N": float(demo.metadata["outcome"]["peak_force_N"]),
        "dmp_fit_rmse_mm": 1000.0 * rmse,
        **_outcome_figures(replayed),
    }
    return figures, demo


def _generalizations(demo, task: str, seed: int, offsets_mm, epsilon: float) -> Iterable:
    from segdmp.experiments import execute_primitive, learn_regular, learn_segmented
    from segdmp.segment import segment_task

    segmentation = segment_task(demo)
    for method, learn in (("regular", learn_regular), ("segmented", learn_segmented)):
        primitive = learn(demo, segmentation)
        for offset_mm in offsets_mm:
            offset_m = (offset_mm / 1000.0 + epsilon, 0.0, 0.0)
            outcome, error_m, _ = execute_primitive(primitive, task, offset_m, seed=seed)
            figures = _outcome_figures(outcome)
            figures["path_error_mm"] = None if error_m is None else 1000.0 * float(error_m)
            yield f"generalize {task} s{seed} {method} x+{offset_mm:g}mm", figures


def _pipeline(task: str, seed: int, offset_mm: float, epsilon: float) -> dict:
    from segdmp.experiments import run_pipeline

    result = run_pipeline(
        task=task, offset_m=(offset_mm / 1000.0 + epsilon, 0.0, 0.0), seed=seed, render=False
    )
    figures = _outcome_figures(result.outcome)
    error = result.insertion_path_error_m
    figures["path_error_mm"] = None if error is None else 1000.0 * float(error)
    figures["samples"] = int(result.demo.t_s.size)
    return figures


def _versions() -> dict:
    import importlib.metadata
    import platform

    versions = {"python": platform.python_version()}
    for name in ("numpy", "scipy", "pybullet", "torch"):
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "missing"
    from segdmp._environment import describe_cpu_code_paths

    versions["cpu"] = describe_cpu_code_paths()
    return versions


def run_worker(plan: dict) -> None:
    """Run every case of ``plan`` and print one JSON object per line to stdout."""
    epsilon = float(plan["epsilon_m"])

    def emit(name: str, figures: dict) -> None:
        print(json.dumps({"case": name, "figures": figures}), flush=True)

    print(json.dumps({"versions": _versions()}), flush=True)
    first = None
    for task in plan["tasks"]:
        for seed in plan["seeds"]:
            figures, demo = _teach_replay(task, seed, epsilon)
            emit(f"teach+replay {task} s{seed}", figures)
            first = first or (demo, task, seed)
    if first is not None and plan["offsets_mm"]:
        demo, task, seed = first
        for name, figures in _generalizations(demo, task, seed, plan["offsets_mm"], epsilon):
            emit(name, figures)
    if plan["pipeline"]:
        task, seed = plan["tasks"][0], plan["seeds"][0]
        offset_mm = max(plan["offsets_mm"], default=10.0)
        figures = _pipeline(task, seed, offset_mm, epsilon)
        emit(f"pipeline {task} s{seed} x+{offset_mm:g}mm", figures)


# -- the parent: run the perturbations, compare with the baseline ------------------------------
def _environment(threads: int, extra: dict) -> dict:
    env = dict(os.environ, PYTHONHASHSEED="0", MPLBACKEND="Agg")
    env.update({name: str(threads) for name in THREAD_VARIABLES})
    env.update(extra)
    return env


def _other_cpu_runs() -> list[tuple[str, dict]]:
    """Perturbations that give this machine's wheels another CPU's code paths (AVX-512 only)."""
    from segdmp._environment import cpu_code_paths

    simd = cpu_code_paths()["numpy_simd"] or []
    if "X86_V4" not in simd:
        return []
    return [
        ("numpy AVX2", {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR"}),
        ("OpenBLAS SkylakeX", {"OPENBLAS_CORETYPE": "SkylakeX"}),
    ]


def _run(
    label: str, python: str, threads: int, plan: dict, extra: dict, results: dict, advance
) -> None:
    """One perturbation in a fresh worker process; ``advance()`` is called per finished case."""
    command = [python, str(Path(__file__).resolve()), "--worker", json.dumps(plan)]
    process = subprocess.Popen(
        command, env=_environment(threads, extra), stdout=subprocess.PIPE, text=True, bufsize=1
    )
    cases: dict = {}
    versions: dict = {}
    for line in process.stdout:
        if not line.startswith("{"):  # a library's own chatter on stdout
            continue
        record = json.loads(line)
        if "versions" in record:
            versions = record["versions"]
            continue
        cases[record["case"]] = record["figures"]
        advance()
    if process.wait() != 0:
        raise RuntimeError(f"{label}: the worker ({python}) exited with {process.returncode}")
    results[label] = {"python": python, "versions": versions, "cases": cases}


def _resolution(change: float | None, typical: float) -> str:
    """The stable printed resolution for a figure whose value moves by ``change``."""
    if change is None:
        return "-"
    if change == 0.0:
        return "exact"
    resolution = 10.0 ** math.ceil(math.log10(40.0 * change))
    # a resolution coarser than the figure itself: print the property, not the number
    return "none" if resolution > typical else f"{resolution:g}"


def _typical(cases: dict, key: str) -> float:
    values = sorted(abs(float(f[key])) for f in cases.values() if f.get(key) is not None)
    return values[len(values) // 2] if values else 0.0


def compare(baseline: dict, other: dict) -> tuple[int, int, dict[str, float | None], list[str]]:
    """Outcome flips (and how many outcomes), the largest change per figure, flipped cases."""
    flips, outcomes, flipped = 0, 0, []
    changes: dict[str, float | None] = dict.fromkeys(FIGURES)
    for case, base in baseline["cases"].items():
        figures = other["cases"].get(case)
        if figures is None:
            continue
        same = True
        for key in ("taught", "outcome"):
            if key in base:
                outcomes += 1
                if figures.get(key) != base[key]:
                    flips += 1
                    same = False
                    flipped.append(f"{case}: {key} {base[key]} -> {figures.get(key)}")
        if not same:
            continue
        for key in FIGURES:
            a, b = base.get(key), figures.get(key)
            if a is None or b is None:
                continue
            change = abs(float(a) - float(b))
            changes[key] = change if changes[key] is None else max(changes[key], change)
    return flips, outcomes, changes, flipped


def print_table(results: dict, baseline_label: str) -> None:
    labels = [label for label in results if label != baseline_label]
    base = results[baseline_label]
    print(f"baseline: {baseline_label}; {_format_versions(base['versions'])}")
    for label in labels:
        run = results[label]
        if run["versions"] != base["versions"]:
            print(f"{label}: {run.get('python', '')} {_format_versions(run['versions'])}")
    compared = {label: compare(base, results[label]) for label in labels}
    print(f"{len(base['cases'])} cases: " + ", ".join(sorted(base["cases"])))
    print()
    width = max(16, *(len(label) + 2 for label in labels))
    header = f"{'figure':<28}{'unit':<9}" + "".join(f"{label:>{width}}" for label in labels)
    print(header + f"{'stable resolution':>20}")
    row = f"{'outcome flips':<28}{'':<9}"
    for label in labels:
        flips, outcomes, _, _ = compared[label]
        row += f"{f'{flips}/{outcomes}':>{width}}"
    print(row)
    for key, (name, unit) in FIGURES.items():
        row = f"{name:<28}{unit:<9}"
        worst = None
        for label in labels:
            change = compared[label][2][key]
            row += f"{'-' if change is None else f'{change:.3g}':>{width}}"
            if change is not None:
                worst = change if worst is None else max(worst, change)
        print(row + f"{_resolution(worst, _typical(base['cases'], key)):>20}")
    print()
    print(
        "largest change of each figure over the cases whose outcome did not flip; stable "
        "resolution: a printed last digit of that size moves in at most 5 % of values ('none': "
        "coarser than the figure's median, print a property instead). Flipped outcomes:"
    )
    any_flip = False
    for label in labels:
        for line in compared[label][3]:
            print(f"  {label}: {line}")
            any_flip = True
    if not any_flip:
        print("  none")


def _format_versions(versions: dict) -> str:
    return " ".join(f"{k} {v}" for k, v in versions.items())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=["usb", "pipe", "ring"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    parser.add_argument("--offsets-mm", nargs="*", type=float, default=[5.0, 10.0])
    parser.add_argument("--no-pipeline", action="store_true", help="skip the pipeline run")
    parser.add_argument("--python", help="another interpreter with segdmp importable")
    parser.add_argument("--jobs", type=int, default=2, help="perturbations run side by side")
    parser.add_argument("--json", action="store_true", help="also print every case's figures")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        run_worker(json.loads(args.worker))
        return 0

    from concurrent.futures import ThreadPoolExecutor

    from tqdm import tqdm

    plan = {
        "tasks": args.tasks,
        "seeds": args.seeds,
        "offsets_mm": args.offsets_mm,
        "pipeline": not args.no_pipeline,
        "epsilon_m": 0.0,
    }
    runs = [
        ("threads 1 (baseline)", sys.executable, 1, plan, {}),
        ("threads 2", sys.executable, 2, plan, {}),
        (f"start +{EPSILON_M:g}", sys.executable, 1, {**plan, "epsilon_m": EPSILON_M}, {}),
    ]
    runs += [(label, sys.executable, 1, plan, extra) for label, extra in _other_cpu_runs()]
    if args.python:
        if not Path(args.python).is_file():
            parser.error(f"--python {args.python}: no such interpreter")
        runs.append(("other python", args.python, 1, plan, {}))
    per_run = len(args.tasks) * len(args.seeds) + 2 * len(args.offsets_mm) + (not args.no_pipeline)
    results: dict = {}
    lock = threading.Lock()
    with tqdm(total=per_run * len(runs), desc="cases", unit="case", file=sys.stderr) as bar:

        def advance() -> None:  # called from several reader threads
            with lock:
                bar.update(1)

        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            futures = [
                pool.submit(_run, label, python, threads, run_plan, extra, results, advance)
                for label, python, threads, run_plan, extra in runs
            ]
            for future in futures:
                future.result()
    ordered = {label: results[label] for label, *_ in runs}
    print_table(ordered, runs[0][0])
    if args.json:
        print(json.dumps(ordered, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        print("interrupted: nothing was written", file=sys.stderr)
        sys.exit(130)
