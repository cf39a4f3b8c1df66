"""A figure of one detection: the nine signals, each window's p(insertion), the insertions found."""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from segdmp._atomic import atomic_write_bytes
from segdmp.cnn._detection import DETECTION_THRESHOLD, Detection, demonstration_signals
from segdmp.cnn._windows import WINDOW_SAMPLES
from segdmp.data import SAMPLE_RATE_HZ

__all__ = ["plot_detection", "save_detection_plot"]

_COLOURS = ("tab:red", "tab:green", "tab:blue")


def plot_detection(
    recording,
    detection: Detection,
    threshold: float = DETECTION_THRESHOLD,
    window: int = WINDOW_SAMPLES,
    rate_hz: float = SAMPLE_RATE_HZ,
    title: str | None = None,
):
    """Force, torque and velocity over time, with each window's ``p`` and the insertions shaded.

    Parameters
    ----------
    recording : Demonstration, WrenchLog or (N, 9) array
        What the detector read; ground-truth ``insertion_intervals``, when it has them, are
        shaded green, the detected insertions red (with their confidence).
    detection : Detection
    threshold : float
        Drawn as a dotted line on the ``p`` axis.

    Returns
    -------
    matplotlib Figure with four stacked axes.
    """
    import matplotlib.pyplot as plt

    signals = demonstration_signals(recording)
    t = np.arange(len(signals)) / rate_hz
    fig, axes = plt.subplots(4, 1, figsize=(10, 7.5), sharex=True)
    labels = (("F", "N"), ("T", "N m"), ("V", "m/s"))
    for row, (symbol, unit) in enumerate(labels):
        for k, colour in enumerate(_COLOURS):
            axes[row].plot(
                t, signals[:, 3 * row + k], color=colour, linewidth=0.7, label=f"{symbol}{'xyz'[k]}"
            )
        axes[row].set_ylabel(f"{symbol} ({unit})")
        axes[row].legend(loc="upper right", fontsize=7, ncol=3)
    centres = (detection.window_starts + window / 2) / rate_hz
    axes[3].plot(centres, detection.p_insertion, color="k", linewidth=0.8)
    axes[3].axhline(threshold, color="grey", linestyle=":")
    axes[3].set_ylim(-0.05, 1.05)
    axes[3].set_ylabel("p(insertion)")
    axes[3].set_xlabel("time (s), p at window centres")
    truth = getattr(recording, "insertion_intervals", None)
    for ax in axes:
        if truth is not None:
            for start, end in truth:
                ax.axvspan(start / rate_hz, end / rate_hz, color="green", alpha=0.15)
        for start, end in detection.segments:
            ax.axvspan(start / rate_hz, end / rate_hz, color="red", alpha=0.2)
    for (start, end), confidence in zip(detection.segments, detection.confidence, strict=True):
        axes[3].text((start + end) / 2 / rate_hz, 0.5, f"{confidence:.2f}", ha="center", fontsize=8)
    found = len(detection.segments)
    axes[0].set_title(
        title or f"{found} insertion(s) detected (red; ground truth green when known)"
    )
    fig.tight_layout()
    return fig


def save_detection_plot(path: str | os.PathLike, fig) -> Path:
    """Write the figure to ``path`` atomically (format from the suffix: .png, .svg or .pdf)."""
    import matplotlib.pyplot as plt

    path = Path(path)
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in ("png", "svg", "pdf"):
        raise ValueError(f"{path}: a plot must end in .png, .svg or .pdf")
    buffer = io.BytesIO()
    fig.savefig(buffer, format=suffix, dpi=120)
    plt.close(fig)
    atomic_write_bytes(path, buffer.getvalue())
    return path
