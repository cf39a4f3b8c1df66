"""Milliseconds to segment a 60 s demonstration (7500 samples at 125 Hz) with the insertion CNN.

Compares, in one run on this machine and on one torch thread (inference always runs on one,
:func:`segdmp.cnn.window_outputs`): the whole-demonstration pass (the trunk once over the
demonstration, the heads as convolutions over every stride position,
:meth:`segdmp.cnn.InsertionCNN.scan`) with window-by-window evaluation of the 651 stride-10
windows (the paper's procedure), and prints both, their ratio, and how far their outputs differ.
Target: at most 50 ms for the whole-demo pass on one core, judged on the process's CPU time
(on a machine shared with other work the wall-clock time also counts the waiting; both are
printed). The force-threshold baseline is timed as well.

Uses the shipped weights when present (``assets/cnn/insertion-v1.pt``), otherwise an untrained
network of the same architecture: speed does not depend on the weights' values.

    OMP_NUM_THREADS=1 .venv/bin/python bench/cnn_speed.py [--repeats 7]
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
TARGET_MS = 50.0


def _sixty_second_demo() -> np.ndarray:
    """(7500, 9) signals: synthetic demonstrations back to back, cut to 60 s."""
    pieces, total, seed = [], 0, 0
    while total < N_SAMPLES:
        demo = synthetic_teach(("usb", "put-down", "pipe")[seed % 3], seed=seed)
        pieces.append(demo.cnn_signals())
        total += demo.n_samples
        seed += 1
    return np.concatenate(pieces)[:N_SAMPLES].astype(np.float32)


def _time_ms(fn, repeats: int) -> tuple[list[float], list[float]]:
    """Wall-clock and process CPU milliseconds of each of ``repeats`` calls."""
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append((time.perf_counter() - start) * 1e3)
        cpu.append((time.process_time() - start_cpu) * 1e3)
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="repeats of each path (>= 1)")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")

    try:
        model, meta = cnn.load_detector()
        weights = f"shipped weights (sha256 {meta['weights_sha256'][:12]})"
    except cnn.WeightsError:
        torch.manual_seed(0)
        model = cnn.InsertionCNN().eval()
        weights = "untrained network (no shipped weights)"
    signals = _sixty_second_demo()
    n_params = sum(p.numel() for p in model.parameters())
    cnn.window_outputs(model, signals)  # warm-up: first-call allocations
    whole, whole_cpu = _time_ms(lambda: cnn.detect_insertions(model, signals), args.repeats)
    windowed, windowed_cpu = _time_ms(
        lambda: cnn.detect_insertions(model, signals, whole_demo=False), max(1, args.repeats // 3)
    )
    starts, p_whole, loc_whole = cnn.window_outputs(model, signals, whole_demo=True)
    _, p_win, loc_win = cnn.window_outputs(model, signals, whole_demo=False)
    same = np.array_equal(
        cnn.detect_insertions(model, signals).segments,
        cnn.detect_insertions(model, signals, whole_demo=False).segments,
    )
    baseline = cnn.ForceThresholdDetector(damping_Nspm=80.0)
    magnitude = np.linalg.norm(signals[:, :3], axis=1) - 80.0 * np.linalg.norm(
        signals[:, 6:], axis=1
    )
    threshold_ms = statistics.median(
        _time_ms(lambda: baseline._runs(magnitude, 125.0), args.repeats)[0]
    )

    med_whole, med_win = statistics.median(whole), statistics.median(windowed)
    cpu_whole, cpu_win = statistics.median(whole_cpu), statistics.median(windowed_cpu)
    print(f"Segmenting a 60 s demonstration ({N_SAMPLES} samples, {len(starts)} windows of 1000)")
    print(f"torch {torch.__version__}, 1 torch thread; {weights}, {n_params} parameters")
    print()
    print("| path | wall ms (median) | CPU ms (median) | runs | ratio (CPU) |")
    print("|------|-----------------:|----------------:|-----:|------------:|")
    print(f"| whole-demo pass | {med_whole:.1f} | {cpu_whole:.1f} | {len(whole)} | 1.0 |")
    print(
        f"| window-by-window | {med_win:.1f} | {cpu_win:.1f} | {len(windowed)} | "
        f"{cpu_win / cpu_whole:.1f} |"
    )
    print(f"| force threshold (hysteresis only) | {threshold_ms:.3f} | - | {args.repeats} | - |")
    print()
    print(f"whole-demo runs, ms: {', '.join(f'{t:.1f}' for t in whole)}")
    diff = max(np.max(np.abs(p_whole - p_win)), np.max(np.abs(loc_whole - loc_win)))
    print(f"max |whole-demo - window-by-window| over p and location: {diff:.2e}")
    print(f"same detected insertions: {same}")
    verdict = "meets" if cpu_whole <= TARGET_MS else "MISSES"
    print(
        f"target <= {TARGET_MS:.0f} ms of one core for the whole-demo pass: {verdict} "
        f"({cpu_whole:.1f} ms CPU, {med_whole:.1f} ms wall)"
    )


if __name__ == "__main__":
    main()
