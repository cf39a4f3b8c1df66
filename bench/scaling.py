"""Throughput of the kit's Dask work pool with 1 and 2 workers, and the scheduler's overhead.

Run: ``.venv/bin/python bench/scaling.py [--demos N] [--executions N] [--noop-tasks N]``

Three measurements, each with the task function the kit itself runs:

- demonstrations per minute: :func:`segdmp.datasets.make_demonstration` (one ``insertion-v1``
  test demonstration taught by the simulated cell and serialised), in this process
  (``jobs=1``) and on an embedded local cluster of 2 worker processes;
- executions per minute: the replays of Experiment 2 (``segdmp experiment generalization``),
  one USB insertion taught once, its segmented primitive replayed at several offsets;
- the scheduler's overhead per task: a task that does nothing, submitted many times to the
  2-worker cluster, against a plain call in this process.

The cluster's start-up (worker processes started and the simulator imported in them) is timed
apart from the throughput. On a shared machine the ratio
includes other processes' load, so the load average is printed too; each worker uses one
thread.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")


def _nothing(k: int) -> int:
    return k


def _warm_up(k: int) -> int:
    """Import the simulator in a worker, so the throughput does not count its import."""
    import segdmp.sim  # noqa: F401

    time.sleep(0.2)
    return k


def _throughput(pool, function, arguments) -> float:
    """Tasks per minute of ``function`` over ``arguments`` on an open pool."""
    start = time.perf_counter()
    done = sum(1 for _ in pool.map_unordered(function, arguments))
    return done / ((time.perf_counter() - start) / 60.0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demos", type=int, default=4, help="demonstrations per run")
    parser.add_argument("--executions", type=int, default=4, help="replays per run")
    parser.add_argument("--noop-tasks", type=int, default=200, help="empty tasks")
    args = parser.parse_args()

    import numpy as np

    from segdmp import sim
    from segdmp._parallel import WorkPool
    from segdmp.datasets import INSERTION_V1, make_demonstration
    from segdmp.experiments import learn_segmented
    from segdmp.experiments._generalization import _replay
    from segdmp.segment import segment_task

    demo_args = [(INSERTION_V1, "test", k, 0, None, "segdmp.sim") for k in range(args.demos)]
    demo = sim.teach("usb", seed=0)
    primitive = learn_segmented(demo, segment_task(demo), 50)
    offsets = np.linspace(-0.01, 0.01, args.executions)
    replay_args = [(primitive, "usb", np.array([dx, 0.0, 0.0]), 0) for dx in offsets]
    noop_args = [(k,) for k in range(args.noop_tasks)]

    load_before = os.getloadavg()[0]
    rates: dict[str, dict[int, float]] = {"demonstrations": {}, "executions": {}}
    startup_s = {}
    overhead_ms = {}
    for jobs in (1, 2):
        start = time.perf_counter()
        with WorkPool(jobs=jobs) as pool:
            for _ in pool.map_unordered(_warm_up, [(k,) for k in range(2 * jobs)]):
                pass
            startup_s[jobs] = time.perf_counter() - start
            rates["demonstrations"][jobs] = _throughput(pool, make_demonstration, demo_args)
            rates["executions"][jobs] = _throughput(pool, _replay, replay_args)
            start = time.perf_counter()
            for _ in pool.map_unordered(_nothing, noop_args):
                pass
            overhead_ms[jobs] = 1000.0 * (time.perf_counter() - start) / len(noop_args)

    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"{cpus} CPUs visible; workers: 1 = in this process, 2 = local Dask cluster")
    print(
        f"load average {load_before:.2f} before, {os.getloadavg()[0]:.2f} after "
        f"(above {cpus}, other processes compete for the {cpus} CPUs and the ratio shows it)"
    )
    print(f"cluster start-up: {startup_s[2]:.2f} s for 2 worker processes (simulator imported)")
    print(f"{'':<28}{'1 worker':>10}{'2 workers':>11}{'ratio':>8}")
    for name, unit in (("demonstrations", "demos/min"), ("executions", "runs/min")):
        one, two = rates[name][1], rates[name][2]
        label = f"{name} ({unit})"
        print(f"{label:<28}{one:>10.1f}{two:>11.1f}{two / one:>8.2f}")
    print(
        f"overhead per task: {overhead_ms[2]:.2f} ms on the cluster, {overhead_ms[1]:.4f} ms "
        f"in process ({args.noop_tasks} empty tasks)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
