"""What a compliant grasp does to Table II's executions: stiff pads against pads that give way.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/grasp_compliance.py [--n 20]
[--limits 40 20] [--method segmented-height] [--jobs 2]`` (about 20 minutes for the default on
two cores)

The cell's grasp is a fixed constraint between the tool and the part. ``sim.GraspModel(
force_limit_N=F)`` caps the constraint's force at ``F``: under a larger load the part shifts and
turns in the pads, as a part in the soft pads of a 2F-85 does, and the constraint pulls it back
with at most ``F`` once the load drops. For the first ``--n`` Table II demonstrators of every
insertion task (:func:`segdmp.experiments.demonstration_seeds`, master seed 0, as the shipped
table), this teaches the task with the stiff grasp, learns ``--method`` and executes it at the
condition (I) and (III) targets of :func:`segdmp.experiments.draw_targets`, with the stiff grasp
and with each ``--limits`` cap, in one run. It prints successes per task, condition and grasp,
and the failure kinds. Teachings that fail are left out, as in Table II. Table II's own
``compliant-grasp`` condition runs every method at the (III) targets with one of these caps
(``segdmp.experiments.COMPLIANT_GRASP_FORCE_LIMIT_N``, 20 N); this bench compares caps.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")

TASKS = ("usb", "usb-b", "pipe", "ring", "square-peg")
CONDITIONS = ("original", "position+rotation")


def _one(item: tuple[str, int, str, tuple[float | None, ...]]) -> list | None:
    import numpy as np

    from segdmp import sim
    from segdmp.experiments import METHODS, draw_targets, execute_primitive
    from segdmp.segment import segment_task

    task, demo_seed, method_name, limits = item
    demo = sim.teach(task, seed=demo_seed)
    if not demo.metadata["outcome"]["success"]:
        return None
    method = METHODS[method_name]
    primitive = method.learn(demo, segment_task(demo), 50)
    targets = draw_targets(demo_seed)
    rows = []
    for condition in CONDITIONS:
        offset_mm, yaw_deg = targets[condition]
        offset_m = np.array([offset_mm[0], offset_mm[1], 0.0]) / 1000.0
        for limit in limits:
            outcome, _, _ = execute_primitive(
                primitive,
                task,
                offset_m,
                math.radians(yaw_deg),
                seed=demo_seed,
                grasp=sim.GraspModel(limit),
            )
            rows.append((task, condition, limit, bool(outcome.success), outcome.failure))
    return rows


def _grasp_name(limit: float | None) -> str:
    return "stiff" if limit is None else f"{limit:g} N"


def main() -> int:
    from segdmp.experiments import METHODS, demonstration_seeds

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20, help="demonstrators per task")
    parser.add_argument(
        "--limits", type=float, nargs="+", default=[40.0, 20.0], help="grasp force caps, N"
    )
    parser.add_argument("--method", default="segmented-height", choices=sorted(METHODS))
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    limits = (None, *args.limits)
    work = [
        (task, demo_seed, args.method, limits)
        for task in TASKS
        for demo_seed in demonstration_seeds(0, task, args.n)
    ]
    results = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for rows in pool.map(_one, work):
            if rows is not None:
                results.extend(rows)
                print(f"{rows[0][0]}: {[r[3] for r in rows]}", file=sys.stderr, flush=True)
    print(
        f"{args.method}, the first {args.n} Table II demonstrators per task at their (I) and "
        "(III) targets, force control on, executed with each grasp"
    )
    header = "".join(f"{_grasp_name(limit):>10}" for limit in limits)
    print(f"{'task':<12}{'condition':<19}{header}")
    for task in (*TASKS, "all"):
        for condition in CONDITIONS:
            cells = []
            for limit in limits:
                chosen = [
                    r
                    for r in results
                    if (task == "all" or r[0] == task) and r[1] == condition and r[2] == limit
                ]
                cells.append(f"{sum(r[3] for r in chosen):>6}/{len(chosen):<3}")
            print(f"{task:<12}{condition:<19}{''.join(cells)}")
    for limit in limits:
        for condition in CONDITIONS:
            kinds = Counter(
                r[4] for r in results if r[2] == limit and r[1] == condition and not r[3]
            )
            shown = ", ".join(f"{kind} {n}" for kind, n in sorted(kinds.items())) or "-"
            print(f"failures, {_grasp_name(limit)} grasp, {condition}: {shown}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
