"""The CNN over a whole demonstration (paper Sec. IV-B.1); torch is imported on first use.

The demonstration's signals are padded (:func:`segdmp.cnn.pad_signals`: edge replication at
the end, so a demonstration shorter than one window gives one window) and every stride-10
window is scored, with the trunk run once over the whole demonstration
(:meth:`InsertionCNN.scan`); :func:`segdmp.cnn.detection_from_outputs` turns the window outputs
into insertions. Inference runs on one torch thread (the setting is restored afterwards), so
its numbers do not depend on the machine's core count.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

from segdmp.cnn._detection import (
    DETECTION_THRESHOLD,
    MIN_WINDOWS,
    Detection,
    check_merge_settings,
    demonstration_signals,
    detection_from_outputs,
)
from segdmp.cnn._windows import WINDOW_STRIDE, pad_signals

if TYPE_CHECKING:
    from segdmp.cnn._model import InsertionCNN

__all__ = ["CNNDetector", "window_outputs", "detect_insertions", "one_torch_thread"]


@contextlib.contextmanager
def one_torch_thread() -> Iterator[None]:
    """Run the body on one torch intra-op thread; restore the previous count afterwards."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def window_outputs(
    model: InsertionCNN,
    signals: np.ndarray,
    whole_demo: bool = True,
    batch_size: int = 256,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Scores of every stride-10 window of a demonstration's (N, 9) signals, on one thread.

    Parameters
    ----------
    model : InsertionCNN
        On any device; the outputs come back as numpy arrays.
    signals : (N, 9) array
        Raw signals (N, N m, m/s) at 125 Hz.
    whole_demo : bool
        True: one pass of the trunk over the demonstration (:meth:`InsertionCNN.scan`);
        False: the windows one batch at a time (the reference the scan must equal).
    batch_size : int
        Windows per batch when ``whole_demo`` is False.

    Returns
    -------
    starts : (M,) int64
    p_insertion : (M,) float64
    location : (M, 2) float64
        Start and end within each window, fractions of the window.
    """
    import torch

    if batch_size < 1:
        raise ValueError(f"batch_size must be >= 1, got {batch_size}")
    device = next(model.parameters()).device
    padded = torch.from_numpy(np.ascontiguousarray(pad_signals(signals, model.window))).to(device)
    was_training = model.training
    model.eval()
    try:
        with one_torch_thread(), torch.inference_mode():
            if whole_demo:
                starts, logits, location = model.scan(padded, WINDOW_STRIDE)
            else:
                starts = np.arange(0, len(padded) - model.window + 1, WINDOW_STRIDE)
                views = padded.unfold(0, model.window, WINDOW_STRIDE).transpose(1, 2)
                pieces = [
                    model(views[k : k + batch_size]) for k in range(0, len(views), batch_size)
                ]
                logits = torch.cat([p[0] for p in pieces])
                location = torch.cat([p[1] for p in pieces])
            p = torch.softmax(logits.double(), dim=1)[:, 1].cpu()
            location = location.double().cpu()
    finally:
        model.train(was_training)
    return np.asarray(starts, dtype=np.int64), p.numpy(), location.numpy()


def detect_insertions(
    model: InsertionCNN,
    demo,
    threshold: float = DETECTION_THRESHOLD,
    min_windows: int = MIN_WINDOWS,
    whole_demo: bool = True,
) -> Detection:
    """Find the insertions in a demonstration (paper Sec. IV-B.1).

    Parameters
    ----------
    model : InsertionCNN
        A trained network (its normalisation buffers set).
    demo : Demonstration, WrenchLog or (N, 9) array
        Signals ``Fx Fy Fz`` (N), ``Tx Ty Tz`` (N m), ``Vx Vy Vz`` (m/s) at 125 Hz.
    threshold : float
        Keep windows with ``p(insertion) > threshold``.
    min_windows : int
        Smallest number of confident windows that make an insertion.
    whole_demo : bool
        False scores the windows one batch at a time (same result, slower).
    """
    check_merge_settings(threshold, min_windows)
    signals = demonstration_signals(demo)
    starts, p, location = window_outputs(model, signals, whole_demo=whole_demo)
    return detection_from_outputs(
        starts, p, location, signals.shape[0], model.window, threshold, min_windows
    )


@dataclasses.dataclass(frozen=True)
class CNNDetector:
    """The trained network as a :class:`segdmp.cnn.Detector`.

    Attributes
    ----------
    model : InsertionCNN
    threshold : float
        Keep windows with ``p(insertion) > threshold`` (paper: 0.95).
    min_windows : int
        Smallest number of confident windows that make an insertion.
    name : str
    """

    model: InsertionCNN
    threshold: float = DETECTION_THRESHOLD
    min_windows: int = MIN_WINDOWS
    name: str = "CNN"

    def detection(self, demo) -> Detection:
        """Segments, their confidence and every window's output."""
        return detect_insertions(self.model, demo, self.threshold, self.min_windows)

    def detect(self, demo) -> np.ndarray:
        """(K, 2) int64 detected insertions ``[start, end)``."""
        return self.detection(demo).segments

    def settings(self) -> dict:
        """JSON-ready description (the architecture and the merge settings)."""
        return {
            "architecture": dict(self.model.config),
            "threshold": self.threshold,
            "min_windows": self.min_windows,
        }
