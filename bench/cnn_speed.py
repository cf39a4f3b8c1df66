"""Milliseconds to segment a 60 s demonstration (7500 samples at 125 Hz) with the insertion CNN.

Compares, in one run on this machine: the whole-demonstration pass (the trunk once over the
demonstration, :meth:`segdmp.cnn.InsertionCNN.scan`) with window-by-window evaluation of the
~650 stride-10 windows (the paper's procedure), and the force-threshold baseline. Target: at
most 50 ms for the whole-demo path on 2 cores.

Uses the shipped weights when present (``assets/cnn/insertion-v1.pt``), otherwise an untrained
network of the same architecture: speed does not depend on the weights' values.

    OMP_NUM_THREADS=1 .venv/bin/python bench/cnn_speed.py [--threads 2] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch

import segdmp.cnn as cnn
from segdmp.datasets import synthetic_teach

N_SAMPLES = 7500  # 60 s at 125 Hz


def _sixty_second_demo() -> np.ndarray:
    """(7500, 9) signals: synthetic demonstrations back to back, cut to 60 s."""
    pieces, total, seed = [], 0, 0
    while total < N_SAMPLES:
        demo = synthetic_teach(("usb", "put-down", "pipe")[seed % 3], seed=seed)
        pieces.append(demo.cnn_signals())
        total += demo.n_samples
        seed += 1
    return np.concatenate(pieces)[:N_SAMPLES].astype(np.float32)


def _time_ms(fn, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append((time.perf_counter() - start) * 1e3)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--threads", default="1,2", help="torch thread counts to compare (default 1,2)"
    )
    parser.add_argument("--repeats", type=int, default=5, help="repeats of the fast paths")
    args = parser.parse_args()
    thread_counts = [int(t) for t in args.threads.split(",")]

    try:
        model, meta = cnn.load_detector()
        weights = f"shipped weights (sha256 {meta['weights_sha256'][:12]})"
    except cnn.WeightsError:
        torch.manual_seed(0)
        model = cnn.InsertionCNN().eval()
        weights = "untrained network (no shipped weights yet)"
    signals = _sixty_second_demo()
    n_params = sum(p.numel() for p in model.parameters())
    baseline = cnn.ForceThresholdDetector()
    magnitude = np.linalg.norm(signals[:, :3], axis=1)
    threshold_ms = statistics.median(
        _time_ms(lambda: cnn.hysteresis_segments(magnitude, baseline.on_N, baseline.off_N), 5)
    )

    rows, diff, n_windows = [], 0.0, 0
    for threads in thread_counts:
        torch.set_num_threads(threads)
        cnn.window_outputs(model, signals)  # warm-up: first-call allocations
        whole = _time_ms(lambda: cnn.detect_insertions(model, signals), args.repeats)
        windowed = _time_ms(lambda: cnn.detect_insertions(model, signals, whole_demo=False), 1)
        rows.append((threads, statistics.median(whole), windowed[0], whole))
        _, p_whole, loc_whole = cnn.window_outputs(model, signals, whole_demo=True)
        starts, p_win, loc_win = cnn.window_outputs(model, signals, whole_demo=False)
        n_windows = len(starts)
        diff = max(diff, np.max(np.abs(p_whole - p_win)), np.max(np.abs(loc_whole - loc_win)))

    print(f"Segmenting a 60 s demonstration ({N_SAMPLES} samples, {n_windows} windows of 1000)")
    print(f"torch {torch.__version__}; {weights}, {n_params} parameters")
    print()
    print(f"| threads | whole-demo ms (median of {args.repeats}) | window-by-window ms | ratio |")
    print("|--------:|-------------------------------:|--------------------:|------:|")
    for threads, med_whole, med_win, _ in rows:
        print(
            f"| {threads:7d} | {med_whole:30.1f} | {med_win:19.1f} | {med_win / med_whole:5.1f} |"
        )
    print(f"force threshold + hysteresis baseline: {threshold_ms:.3f} ms")
    print()
    for threads, _, _, whole in rows:
        print(
            f"whole-demo runs with {threads} thread(s), ms: {', '.join(f'{t:.1f}' for t in whole)}"
        )
    print(f"max |whole-demo - window-by-window| over p and location: {diff:.2e}")
    best = min(rows, key=lambda r: r[1])
    verdict = "meets" if best[1] <= 50.0 else "MISSES"
    print(
        f"target <= 50 ms for the whole-demo pass: {verdict} "
        f"({best[1]:.1f} ms with {best[0]} thread(s))"
    )


if __name__ == "__main__":
    main()
