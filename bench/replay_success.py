"""How often does replaying a demonstration's own recorded path succeed, per workpiece?

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/replay_success.py [--seeds N] [--jobs J]``

For every insertion workpiece and demonstrator seeds ``0 .. N-1`` (default styles), a simulated
human teaches the task (``segdmp.sim.teach``) and the recorded TCP path and gripper events are
replayed exactly, stiff and without force control (``segdmp.sim.replay``). Prints per workpiece
how many teachings seated the part, how many exact replays succeeded, and why the others failed,
with the largest contact force seen while teaching. The tests replay seeds 0-2 of each workpiece;
this measures the rate behind them.
"""

from __future__ import annotations

import argparse
import collections
import os
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")

TASKS = ("usb", "usb-b", "pipe", "ring", "square-peg")


def _one(item: tuple[str, int]) -> tuple[str, int, bool, str | None, float, int]:
    from segdmp import sim

    task, seed = item
    demo = sim.teach(task, seed=seed)
    outcome = sim.replay(demo)
    taught = demo.metadata["outcome"]
    return (
        task,
        seed,
        bool(taught["success"]),
        outcome.failure,
        float(taught["peak_force_N"]),
        int(demo.metadata["wiggles"]),
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    work = [(task, seed) for task in TASKS for seed in range(args.seeds)]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(_one, work))
    print(f"exact replays of each demonstration's own path, seeds 0-{args.seeds - 1}")
    print(
        f"{'workpiece':<11}{'taught':>8}{'replayed':>10}{'teach peak N':>14}"
        "  failures (seed: reason, teaching peak)"
    )
    for task in TASKS:
        rows = [r for r in results if r[0] == task]
        taught = sum(r[2] for r in rows)
        replayed = sum(r[3] is None for r in rows)
        peaks = sorted(r[4] for r in rows)
        peak_range = f"{peaks[0]:.0f}-{peaks[-1]:.0f}"
        failures = (
            ", ".join(f"{r[1]}: {r[3]}, {r[4]:.0f} N" for r in rows if r[3] is not None) or "-"
        )
        print(
            f"{task:<11}{taught:>5}/{len(rows):<2}{replayed:>7}/{len(rows):<2}"
            f"{peak_range:>14}  {failures}"
        )
    counts = collections.Counter((r[5] > 0, r[3] is None) for r in results)
    for wiggled, label in (
        (True, "with a wiggle (the part stuck, the human freed it)"),
        (False, "without a wiggle"),
    ):
        ok, total = counts[(wiggled, True)], counts[(wiggled, True)] + counts[(wiggled, False)]
        print(f"demonstrations {label}: {ok}/{total} replays succeed")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
