"""How often does replaying a demonstration's own recorded path succeed, stiff and force-controlled?

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/replay_success.py [--seeds N] [--jobs J]``
(``--demos DIR`` keeps the taught demonstrations there, so a second run only replays;
``--contact-breaking-threshold-m 0.02`` teaches and replays with Bullet's own contact breaking
threshold instead of the cell's 1 mm, whose contacts hold a part that has slid past them, see
``segdmp.sim.CellConfig``)

For every insertion workpiece and demonstrator seeds ``0 .. N-1`` (default styles), a simulated
human teaches the task (``segdmp.sim.teach``; with ``--demos DIR`` the demonstrations are kept
there and taught only when missing) and the recorded TCP path and gripper events are replayed
at the original goal three times: stiff (``force_control=False``), with the default force
P-controller of eqs. 13-14 in the insertion (``force_control=True``), and with that controller
and an :class:`segdmp.sim.InsertionGuard` slowing the path's clock while the part pushes back
(``controller="guarded-force-control"``), and with the guard and a search (spiral or tilt)
that starts when the guarded insertion waits without progress (``--methods`` picks some of
these; the spiral one is ``segdmp.sim.REPLAY_CONTROLLER``, what ``sim.replay`` and ``segdmp
replay`` use unless told otherwise). A run succeeds when the part
is seated and its contact force never exceeded ``segdmp.sim.PART_FORCE_LIMIT_N`` (above it the
cell stops and the run fails as ``force_limit``). One table: per workpiece and method, successes,
the largest and the median peak contact force, and the failures; the teaching peaks beside them.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

TASKS = ("usb", "usb-b", "pipe", "ring", "square-peg")
METHODS = (
    ("stiff", False, "track"),
    ("force control", True, "track"),
    ("guarded", True, "guarded-force-control"),
    ("guarded spiral", True, "guarded-spiral-search"),
    ("guarded tilt", True, "guarded-tilt-search"),
)


def _demo(task: str, seed: int, folder: str | None, contacts_m: float):
    from segdmp import sim
    from segdmp.data import Demonstration

    config = sim.CellConfig(task, seed=seed, contact_breaking_threshold_m=contacts_m)
    if folder is None:
        return sim.teach(config=config)
    path = Path(folder) / f"{task}-{seed}.npz"
    if path.is_file():
        demo = Demonstration.load(path)
        if sim.CellConfig.from_metadata(demo.metadata) == config:
            return demo
    demo = sim.teach(config=config)
    demo.save(path)
    return demo


def _one(item: tuple[str, int, str | None, float, tuple]) -> list[tuple]:
    from segdmp import sim

    task, seed, folder, contacts_m, methods = item
    demo = _demo(task, seed, folder, contacts_m)
    taught = demo.metadata["outcome"]
    rows = []
    for method, force_control, controller in methods:
        outcome = sim.replay(demo, force_control=force_control, controller=controller)
        rows.append(
            (
                task,
                seed,
                method,
                bool(outcome.success),
                outcome.failure,
                float(outcome.peak_force_N),
                bool(taught["success"]),
                float(taught["peak_force_N"]),
            )
        )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--demos", default=None, help="folder to keep the demonstrations in")
    names = [m[0].replace(" ", "-") for m in METHODS]
    parser.add_argument("--methods", nargs="+", choices=names, default=names)
    parser.add_argument(
        "--contact-breaking-threshold-m",
        type=float,
        default=None,
        help="the cell's contact breaking threshold for teaching and replay, m (default: the "
        "cell's, segdmp.sim.CONTACT_BREAKING_THRESHOLD_M = 0.001; Bullet's own is 0.02)",
    )
    args = parser.parse_args()
    from segdmp.sim import CONTACT_BREAKING_THRESHOLD_M, CellConfig

    contacts_m = args.contact_breaking_threshold_m
    if contacts_m is None:
        contacts_m = CONTACT_BREAKING_THRESHOLD_M
    CellConfig("usb", contact_breaking_threshold_m=contacts_m)  # refused here when out of range
    methods = tuple(m for m in METHODS if m[0].replace(" ", "-") in args.methods)
    if args.demos is not None:
        Path(args.demos).mkdir(parents=True, exist_ok=True)
    work = [
        (task, seed, args.demos, contacts_m, methods)
        for task in TASKS
        for seed in range(args.seeds)
    ]
    results = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for rows in pool.map(_one, work):
            results += rows
            # progress on stderr, one line per demonstration, for long runs
            print(
                *(f"{r[0]} {r[1]} {r[2]}: {r[4] or 'success'} {r[5]:.1f} N" for r in rows),
                sep="; ",
                file=sys.stderr,
                flush=True,
            )
    import segdmp.sim as sim

    print(
        f"replays of each demonstration's own path at its goal, seeds 0-{args.seeds - 1}; "
        f"force limit {sim.PART_FORCE_LIMIT_N:g} N; contact breaking threshold "
        f"{1000 * contacts_m:g} mm"
    )
    print(
        f"{'workpiece':<11}{'method':<15}{'success':>9}{'peak N':>8}{'median N':>10}"
        f"{'teach peak N':>14}  failures (seed: reason, replay peak N)"
    )
    for task in TASKS:
        taught = sorted(r[7] for r in results if r[0] == task and r[2] == methods[0][0])
        for method, _, _ in methods:
            rows = [r for r in results if r[0] == task and r[2] == method]
            ok = sum(r[3] for r in rows)
            peaks = [r[5] for r in rows]
            failures = ", ".join(f"{r[1]}: {r[4]}, {r[5]:.0f}" for r in rows if not r[3]) or "-"
            print(
                f"{task:<11}{method:<15}{ok:>5}/{len(rows):<3}{max(peaks):>8.1f}"
                f"{statistics.median(peaks):>10.1f}{taught[-1]:>9.1f} max  {failures}"
            )
    for method, _, _ in methods:
        rows = [r for r in results if r[2] == method]
        ok = sum(r[3] for r in rows)
        peaks = [r[5] for r in rows]
        print(
            f"{'all':<11}{method:<15}{ok:>5}/{len(rows):<3}{max(peaks):>8.1f}"
            f"{statistics.median(peaks):>10.1f}  ({100 * ok / len(rows):.1f} % success)"
        )
    default = [m[0] for m in methods if m[1] and m[2] == sim.REPLAY_CONTROLLER]
    if default:
        print(f"{default[0]}: what sim.replay and segdmp replay use ({sim.REPLAY_CONTROLLER})")
    untaught = [r for r in results if not r[6] and r[2] == methods[0][0]]
    if untaught:
        print(
            "teachings that did not seat the part:", ", ".join(f"{r[0]} {r[1]}" for r in untaught)
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
