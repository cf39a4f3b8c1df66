"""Where does the force P-controller (eqs. 13-14) of an execution ring or jam? A gain sweep.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/force_control.py [--runs usb:0 pipe:1] [--jobs J]``
(``--demos DIR`` as in ``bench/replay_success.py``: demonstrations are kept there)

For each ``task:seed``, that demonstration is replayed at its goal with
``K_F`` swept at the default ``K_M``, ``K_M`` swept at the default ``K_F``, and the default and
the first gains (5e-5 m/N, 2e-4 rad/(N m)) behind a 20 Hz filter instead of the 2 Hz one. Printed
per run: the per-period loop gains ``g_F = K_F k alpha`` and ``g_M = K_M k_rot alpha`` (``k``,
``k_rot``: the arm's stiffest axes at the goal, :func:`segdmp.sim.tcp_stiffness`; ``alpha`` the
filter's per-tick factor), the outcome, the peak contact force, and the ringing: the RMS of the
tick-to-tick change of the measured force in the insertion (N; sensor noise alone gives ~0.14 N).
"""

from __future__ import annotations

import argparse
import os
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")

DEFAULT_KF, DEFAULT_KM = 8e-5, 1e-3
SWEEP = (
    [("K_F", kf, DEFAULT_KM, 2.0) for kf in (0.0, 2e-5, 8e-5, 1.6e-4, 3.2e-4, 6.4e-4)]
    + [("K_M", DEFAULT_KF, km, 2.0) for km in (0.0, 4e-3, 1.6e-2)]
    + [("20 Hz", DEFAULT_KF, DEFAULT_KM, 20.0), ("20 Hz", 5e-5, 2e-4, 20.0)]
)


def _demo(task, seed, folder):
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location(
        "replay_success", Path(__file__).with_name("replay_success.py")
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module._demo(task, seed, folder)


def _one(item):
    import functools

    from segdmp import sim
    from segdmp.dmp import ForceCoupling

    task, seed, folder, (label, kf, km, cutoff) = item
    name = f"{task}:{seed}"
    demo = _demo(task, seed, folder)
    start, end = sim.insertion_window_of(demo)
    factory = functools.partial(
        sim.force_controlled,
        coupling=ForceCoupling(kf, km),
        centre_in_tool_m=sim.compliance_centre_in_tool(task),
        cutoff_hz=cutoff,
    )
    outcome = sim.replay(demo, controller=factory)
    rec = outcome.recording
    ringing = sim.force_ringing_N(rec, (start, end), start_s=demo.t_s[0])
    # the replay's clock starts at the demonstration's first sample
    t = rec.t_s - rec.t_s[0] + demo.t_s[0]
    inside = (t >= start) & (t <= end)
    joints = rec.joint_positions_rad
    q_goal = joints[inside][-1] if inside.any() else joints[-1]
    return name, label, kf, km, cutoff, outcome.failure, outcome.peak_force_N, ringing, q_goal


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", nargs="+", default=["usb:0", "pipe:1"], help="task:seed")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--demos", default=None)
    args = parser.parse_args()
    from segdmp import sim

    runs = [(spec.split(":")[0], int(spec.split(":")[1])) for spec in args.runs]
    work = [(task, seed, args.demos, row) for task, seed in runs for row in SWEEP]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(_one, work))
    print(f"gain sweep, replays at the original goal of {', '.join(args.runs)}")
    print(
        f"{'task':<11}{'sweep':<7}{'K_F m/N':>9}{'K_M':>9}{'f_c Hz':>7}{'g_F':>6}{'g_M':>6}"
        f"  {'outcome':<13}{'peak N':>8}{'ringing N':>10}"
    )
    for task, label, kf, km, cutoff, failure, peak, ringing, q_goal in results:
        k, k_rot = sim.tcp_stiffness(q_goal, sim.EXECUTION_GAINS)
        g_f = sim.force_loop_gain(kf, k, cutoff)
        g_m = sim.force_loop_gain(km, k_rot, cutoff)
        print(
            f"{task:<11}{label:<7}{kf:>9.1e}{km:>9.1e}{cutoff:>7.0f}{g_f:>6.2f}"
            f"{g_m:>6.2f}  {failure or 'success':<13}{peak:>8.1f}"
            f"{ringing:>10.2f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
