"""segdmp.dmp against pydmps 0.2 and movement_primitives on the pick-and-place of peers.md.

One run prints one table: reproduction RMSE (mm; degrees for orientation), the "slide" (largest
distance from the start during the first 2 s pause) when the goal moves +5 cm in x and in z,
fit time and rollout time (medians of ``--repeats`` runs, one BLAS thread), then the speed
ratios against movement_primitives' CartesianDMP measured in the same run and the targets of
issue 3. Peers are imported here only (``pip install segdmp[bench]``).

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/dmp_peers.py``
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np

from segdmp import quaternion as quat
from segdmp.dmp import DMP, CartesianDMP, join, pick_and_place

N_WEIGHTS = 50
PAUSE_S = 2.0
GOAL_SHIFTS_M = {"x": np.array([0.05, 0.0, 0.0]), "z": np.array([0.0, 0.0, 0.05])}


def _median_ms(function, repeats: int) -> tuple[float, object]:
    result = function()  # warm-up (caches, imports, JIT-free but first-touch costs)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times)), result


def _rmse_mm(a: np.ndarray, b: np.ndarray) -> float:
    return 1e3 * float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


def _rmse_deg(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.rad2deg(np.sqrt(np.mean(quat.angle_between(a, b) ** 2))))


def _slide_mm(t: np.ndarray, positions: np.ndarray, start: np.ndarray) -> float:
    if not np.all(np.isfinite(positions)):
        return float("inf")
    pause = t <= PAUSE_S + 1e-9
    return 1e3 * float(np.max(np.linalg.norm(positions[pause] - start, axis=1)))


def _fmt_slide(value: float) -> str:
    # More than a metre of "slide" in a 35 cm task is no longer a slide.
    return "diverges" if not np.isfinite(value) or value > 1e3 else f"{value:.1f}"


# -- segdmp ------------------------------------------------------------------------------
def bench_segdmp_position(demo, repeats):
    t, p = demo.t_s, demo.positions_m
    fit_ms, dmp = _median_ms(lambda: DMP.fit(t, p, n_kernels=N_WEIGHTS), repeats)
    roll_ms, result = _median_ms(dmp.rollout, repeats)
    slides = {
        k: _slide_mm(t, dmp.rollout(goal=p[-1] + d).y, p[0]) for k, d in GOAL_SHIFTS_M.items()
    }
    return dict(rmse=_rmse_mm(result.y, p), deg=None, fit=fit_ms, roll=roll_ms, **slides)


def bench_segdmp_cartesian(demo, repeats):
    t, p, q = demo.t_s, demo.positions_m, demo.quaternions_wxyz
    fit_ms, dmp = _median_ms(lambda: CartesianDMP.fit(t, p, q, n_kernels=N_WEIGHTS), repeats)
    roll_ms, result = _median_ms(dmp.rollout, repeats)
    slides = {}
    for k, d in GOAL_SHIFTS_M.items():
        goal = dmp.goal.copy()
        goal[:3] += d
        slides[k] = _slide_mm(t, dmp.rollout(goal=goal).positions, p[0])
    return dict(
        rmse=_rmse_mm(result.positions, p),
        deg=_rmse_deg(result.quaternions, q),
        fit=fit_ms,
        roll=roll_ms,
        **slides,
    )


def bench_segdmp_joined(demo, repeats):
    """Segmented at the phase boundaries (gripper events among them): the pause is a segment."""
    t, p, q = demo.t_s, demo.positions_m, demo.quaternions_wxyz
    idx = demo.segment_indices()

    def fit():
        pieces = [
            CartesianDMP.fit(t[a : b + 1], p[a : b + 1], q[a : b + 1], n_kernels=N_WEIGHTS)
            for a, b in zip(idx[:-1], idx[1:], strict=True)
        ]
        return join(pieces)

    fit_ms, dmp = _median_ms(fit, repeats)
    roll_ms, result = _median_ms(dmp.rollout, repeats)
    slides = {}
    for k, d in GOAL_SHIFTS_M.items():
        # The place moves: the lowering and the final pause move with it, the transfer adapts.
        moved = dmp.translated(d, segment=[3, 4])
        slides[k] = _slide_mm(t, moved.rollout().positions, p[0])
    return dict(
        rmse=_rmse_mm(result.positions, p),
        deg=_rmse_deg(result.quaternions, q),
        fit=fit_ms,
        roll=roll_ms,
        **slides,
    )


# -- pydmps 0.2 ------------------------------------------------------------------------------
def bench_pydmps(demo, repeats):
    import pydmps

    t, p = demo.t_s, demo.positions_m
    n_steps = t.size - 1
    dt = 1.0 / n_steps  # pydmps runs in normalised time (run_time 1)

    def fit():
        dmp = pydmps.DMPs_discrete(n_dmps=3, n_bfs=N_WEIGHTS, dt=dt)
        dmp.imitate_path(y_des=p.T.copy())
        return dmp

    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        fit_ms, dmp = _median_ms(fit, repeats)
        roll_ms, (y, _, _) = _median_ms(dmp.rollout, repeats)
        # pydmps' first output sample is t = dt: compare with the demonstration from sample 1.
        rmse = _rmse_mm(y, p[1:])
        slides = {}
        for k, d in GOAL_SHIFTS_M.items():
            moved = fit()
            moved.goal = moved.goal + d
            y_moved, _, _ = moved.rollout()
            slides[k] = _slide_mm(t[1:], y_moved, p[0])
    # pydmps nudges an equal start and goal apart by 1e-4 and divides by the difference.
    largest = np.max(np.abs(dmp.w), axis=1)
    note = "pydmps 0.2 largest |w| per dimension (x, y, z): " + ", ".join(
        f"{w:.1e}" for w in largest
    )
    return dict(rmse=rmse, deg=None, fit=fit_ms, roll=roll_ms, note=note, **slides)


# -- movement_primitives -----------------------------------------------------------------------
def bench_mp_dmp(demo, repeats, smooth_scaling=False):
    from movement_primitives.dmp import DMP as MpDMP

    t, p = demo.t_s, demo.positions_m
    dt = float(t[1] - t[0])

    def fit():
        dmp = MpDMP(
            n_dims=3,
            execution_time=float(t[-1]),
            dt=dt,
            n_weights_per_dim=N_WEIGHTS,
            smooth_scaling=smooth_scaling,
        )
        dmp.imitate(t, p)
        dmp.configure(start_y=p[0], goal_y=p[-1])
        return dmp

    fit_ms, dmp = _median_ms(fit, repeats)
    roll_ms, (_, y) = _median_ms(dmp.open_loop, repeats)
    slides = {}
    for k, d in GOAL_SHIFTS_M.items():
        dmp.configure(start_y=p[0], goal_y=p[-1] + d)
        slides[k] = _slide_mm(t, dmp.open_loop()[1], p[0])
    return dict(rmse=_rmse_mm(y[: t.size], p), deg=None, fit=fit_ms, roll=roll_ms, **slides)


def bench_mp_cartesian(demo, repeats):
    from movement_primitives.dmp import CartesianDMP as MpCartesianDMP

    t, p, q = demo.t_s, demo.positions_m, demo.quaternions_wxyz
    dt = float(t[1] - t[0])
    poses = np.hstack([p, q])

    def fit():
        dmp = MpCartesianDMP(execution_time=float(t[-1]), dt=dt, n_weights_per_dim=N_WEIGHTS)
        dmp.imitate(t, poses)
        dmp.configure(start_y=poses[0], goal_y=poses[-1])
        return dmp

    fit_ms, dmp = _median_ms(fit, repeats)
    roll_ms, (_, y) = _median_ms(dmp.open_loop, repeats)
    y = y[: t.size]
    goal = poses[-1].copy()
    goal[:3] += GOAL_SHIFTS_M["x"]
    dmp.configure(start_y=poses[0], goal_y=goal)
    slide_x = _slide_mm(t, dmp.open_loop()[1][:, :3], p[0])
    return dict(
        rmse=_rmse_mm(y[:, :3], p),
        deg=_rmse_deg(quat.normalize(y[:, 3:]), q),
        fit=fit_ms,
        roll=roll_ms,
        x=slide_x,
        z=None,
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per figure (median)")
    args = parser.parse_args(argv)
    if os.environ.get("OMP_NUM_THREADS") != "1":
        print("note: set OMP_NUM_THREADS=1 for comparable timings")

    flat = pick_and_place(yaw_deg=0.0)
    yawed = pick_and_place(yaw_deg=90.0)
    rows = []
    steps = [
        ("segdmp DMP", lambda: bench_segdmp_position(flat, args.repeats)),
        ("segdmp CartesianDMP (+90 deg yaw)", lambda: bench_segdmp_cartesian(yawed, args.repeats)),
        ("segdmp joined, pause as a segment", lambda: bench_segdmp_joined(yawed, args.repeats)),
        ("pydmps 0.2", lambda: bench_pydmps(flat, args.repeats)),
        ("movement_primitives DMP", lambda: bench_mp_dmp(flat, args.repeats)),
        (
            "movement_primitives DMP, smooth_scaling",
            lambda: bench_mp_dmp(flat, args.repeats, smooth_scaling=True),
        ),
        (
            "movement_primitives CartesianDMP (+90 deg yaw)",
            lambda: bench_mp_cartesian(yawed, args.repeats),
        ),
    ]
    for name, run in steps:
        print(f"running {name} ...", flush=True)
        rows.append((name, run()))

    print()
    print(
        f"Pick-and-place, 125 Hz, 12 s, start z == goal z, {N_WEIGHTS} weights per dimension; "
        f"medians of {args.repeats} runs"
    )
    header = (
        "| library / setting | RMSE mm (deg) | slide mm, goal +5 cm x | slide, goal +5 cm z "
        "| fit ms | rollout ms |"
    )
    print(header)
    print("|---|---|---|---|---|---|")
    for name, r in rows:
        rmse = f"{r['rmse']:.3f}" if np.isfinite(r["rmse"]) and r["rmse"] < 1e6 else "diverges"
        if r["deg"] is not None:
            rmse += f" ({r['deg']:.3f} deg)"
        z = "-" if r["z"] is None else _fmt_slide(r["z"])
        print(
            f"| {name} | {rmse} | {_fmt_slide(r['x'])} | {z} | {r['fit']:.1f} | {r['roll']:.1f} |"
        )

    for _, r in rows:
        if "note" in r:
            print(r["note"])
    ours = dict(rows)["segdmp CartesianDMP (+90 deg yaw)"]
    peer = dict(rows)["movement_primitives CartesianDMP (+90 deg yaw)"]
    fit_ratio = peer["fit"] / ours["fit"]
    roll_ratio = peer["roll"] / ours["roll"]
    joined = dict(rows)["segdmp joined, pause as a segment"]
    print()
    print(
        "CartesianDMP speed-up over movement_primitives: "
        f"fit {fit_ratio:.1f}x, rollout {roll_ratio:.1f}x"
    )
    checks = [
        ("RMSE <= 0.2 mm", ours["rmse"] <= 0.2),
        ("RMSE <= 0.1 deg", ours["deg"] <= 0.1),
        ("fit <= 10 ms", ours["fit"] <= 10.0),
        ("rollout <= 20 ms", ours["roll"] <= 20.0),
        ("fit >= 10x faster", fit_ratio >= 10.0),
        ("rollout >= 10x faster", roll_ratio >= 10.0),
        (
            "joined slide prints 0.0",
            _fmt_slide(joined["x"]) == "0.0" and _fmt_slide(joined["z"]) == "0.0",
        ),
    ]
    print("targets: " + ", ".join(f"{name} {'PASS' if ok else 'FAIL'}" for name, ok in checks))
    return 0 if all(ok for _, ok in checks) else 1


if __name__ == "__main__":
    raise SystemExit(main())
