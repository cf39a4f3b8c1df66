"""Real-time factor of the simulated cell: teaching and replaying a USB demonstration.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/sim_speed.py [--seeds N] [--physics-hz HZ]``

The CNN's training set (about a thousand demonstrations) is generated with this cell, so teaching
must run well above real time (target >= 10x on one core). Prints, per seed, the demonstration's
simulated duration, the wall time of teaching and of replay, and their real-time factors
(simulated seconds per wall second), then the medians. On a shared machine the wall clock
includes other processes' load, so the real-time factor per CPU second of this process (one
core, ``time.process_time``) is printed as well.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="usb")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--physics-hz", type=int, default=500)
    parser.add_argument(
        "--speed",
        type=float,
        default=0.6,
        help="demonstrator speed (0.6 gives USB demonstrations of about 30 s)",
    )
    args = parser.parse_args()

    from segdmp import sim

    print(f"task {args.task}, physics {args.physics_hz} Hz, control 125 Hz, one process")
    header = ("seed", "sim s", "teach s", "RTF wall", "RTF cpu", "replay s", "RTF wall", "RTF cpu")
    widths = (4, 7, 8, 8, 8, 8, 8, 8)
    print(" ".join(f"{h:>{w}}" for h, w in zip(header, widths, strict=True)) + "  ok")
    teach_rtf, replay_rtf, teach_cpu_rtf, replay_cpu_rtf = [], [], [], []
    for seed in range(args.seeds):
        start, cpu = time.perf_counter(), time.process_time()
        style = sim.DemonstratorStyle(speed=args.speed)
        demo = sim.teach(args.task, seed=seed, style=style, physics_hz=args.physics_hz)
        teach_s, teach_cpu = time.perf_counter() - start, time.process_time() - cpu
        start, cpu = time.perf_counter(), time.process_time()
        outcome = sim.replay(demo, physics_hz=args.physics_hz)
        replay_s, replay_cpu = time.perf_counter() - start, time.process_time() - cpu
        sim_s = demo.duration_s
        teach_rtf.append(sim_s / teach_s)
        teach_cpu_rtf.append(sim_s / teach_cpu)
        replay_rtf.append(sim_s / replay_s)
        replay_cpu_rtf.append(sim_s / replay_cpu)
        ok = demo.metadata["outcome"]["success"] and outcome.success
        print(
            f"{seed:>4} {sim_s:>7.1f} {teach_s:>8.2f} {teach_rtf[-1]:>8.1f} "
            f"{teach_cpu_rtf[-1]:>8.1f} "
            f"{replay_s:>8.2f} {replay_rtf[-1]:>8.1f} {replay_cpu_rtf[-1]:>8.1f}  "
            f"{'yes' if ok else 'NO'}"
        )
    med = statistics.median
    print(
        f"median real-time factor, wall: teaching {med(teach_rtf):.1f}x, replay "
        f"{med(replay_rtf):.1f}x; per CPU second: teaching {med(teach_cpu_rtf):.1f}x, replay "
        f"{med(replay_cpu_rtf):.1f}x (target >= 10x)"
    )
    per_demo_s = 30.0 / med(teach_cpu_rtf)
    print(
        f"a 30 s demonstration takes {per_demo_s:.1f} CPU s to teach; "
        f"1000 of them take {per_demo_s * 1000 / 60:.0f} CPU min"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
