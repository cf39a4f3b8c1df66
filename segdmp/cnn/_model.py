"""The insertion-detection network (paper Sec. IV-A.1, Fig. 3), in torch.

Architecture (input ``1000 x 9``: ``Fx Fy Fz Tx Ty Tz Vx Vy Vz``, normalised per channel with the
training statistics held in the buffers ``signal_mean`` / ``signal_std``):

============================ ========= ============================================
block                        filters   output (channels x length) for one window
============================ ========= ============================================
shared block 1               32        32 x 498
shared block 2               64        64 x 247
shared block 3               128       128 x 121
classification block         32        32 x 58  -> linear -> 2 logits (softmax)
localisation block           32        32 x 58  -> linear -> 2 (start, end)
============================ ========= ============================================

Each block is two 1-D convolutions (kernel 3, *valid*: no padding), each followed by batch
normalisation and ReLU, then max-pooling of size 2 and stride 2, as in the paper's Fig. 3. The
localisation outputs are the insertion's start and end within the window as fractions of the
window length. 135 972 parameters with the default filters.

Whole-demonstration pass, equal to window-by-window evaluation up to float rounding
(:meth:`InsertionCNN.scan`). In eval mode every layer but pooling is shift-equivariant: a valid
convolution's output ``j`` depends on inputs ``j .. j+2`` only, and batch norm and ReLU act per
sample. Max-pooling pairs ``(2j, 2j+1)`` depend on where the window starts: the window at ``n``
pools global pairs starting at ``n``, a whole-demo pass those starting at 0, so the two agree
only when ``n`` is a multiple of the accumulated stride (2, 4, 8 after the shared blocks, 16
after a head block). The stride of 10 is not a multiple of 16, so :meth:`scan` keeps one feature
map per pooling phase (shift-and-stitch): before each pooling it pools every map at both
offsets, 0 and 1, and keeps the phases some window start falls on (``n mod 16`` takes the
eight values 0, 2, ..., 14 for starts ``10 i``; odd offsets never occur at the first pooling).
The phase maps of a block are one batch (padded at their end to a common length, which changes
no position a window uses), so each convolution is one call. A map with offset ``o`` and step
``s`` holds, at index ``(n - o) / s``, exactly the features the window at ``n`` computes for its
first position. The head's fully connected layer over one window's ``C x L`` map is a
convolution with an ``L``-wide kernel over the whole-demo map: its output at index
``(n - o) / s`` is the linear layer applied to exactly that window's features. Batch norm is
folded into the convolutions (``w' = w g / sqrt(var + eps)``, ``b' = (b - mean) g /
sqrt(var + eps) + beta``); the difference from the window-by-window result is float rounding.
``bench/cnn_speed.py`` times both on a 60 s demonstration.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from segdmp.cnn._windows import N_SIGNALS, WINDOW_SAMPLES, WINDOW_STRIDE

__all__ = ["InsertionCNN"]


class _ConvBlock(nn.Module):
    """Two valid 1-D convolutions (kernel 3) with batch norm and ReLU, then max-pool 2."""

    def __init__(self, in_channels: int, filters: int) -> None:
        super().__init__()
        self.convs = nn.Sequential(
            nn.Conv1d(in_channels, filters, kernel_size=3),
            nn.BatchNorm1d(filters),
            nn.ReLU(),
            nn.Conv1d(filters, filters, kernel_size=3),
            nn.BatchNorm1d(filters),
            nn.ReLU(),
        )
        self.pool = nn.MaxPool1d(kernel_size=2, stride=2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.pool(self.convs(x))


class InsertionCNN(nn.Module):
    """VGG-like 1-D CNN: is there an insertion in this window, and where (paper Fig. 3).

    Parameters
    ----------
    trunk_filters : three ints
        Filters of the shared blocks (default 32, 64, 128).
    head_filters : int
        Filters of the classification and of the localisation block (default 32).
    window : int
        Input length in samples (default 1000).
    """

    def __init__(
        self,
        trunk_filters: tuple[int, int, int] = (32, 64, 128),
        head_filters: int = 32,
        window: int = WINDOW_SAMPLES,
    ) -> None:
        super().__init__()
        if len(trunk_filters) != 3 or min(trunk_filters) < 1 or head_filters < 1:
            raise ValueError(
                f"need three trunk filter counts and head_filters >= 1, got "
                f"{trunk_filters}, {head_filters}"
            )
        self.config = {
            "trunk_filters": [int(f) for f in trunk_filters],
            "head_filters": int(head_filters),
            "window": int(window),
        }
        channels = [N_SIGNALS, *trunk_filters]
        self.trunk = nn.ModuleList(_ConvBlock(channels[k], channels[k + 1]) for k in range(3))
        self.classification_block = _ConvBlock(trunk_filters[-1], head_filters)
        self.localisation_block = _ConvBlock(trunk_filters[-1], head_filters)
        self.head_length = self._feature_length(window)
        if self.head_length < 1:
            raise ValueError(f"window {window} is too short for four conv blocks")
        self.classifier = nn.Linear(head_filters * self.head_length, 2)
        self.localiser = nn.Linear(head_filters * self.head_length, 2)
        self.register_buffer("signal_mean", torch.zeros(N_SIGNALS))
        self.register_buffer("signal_std", torch.ones(N_SIGNALS))

    @staticmethod
    def _feature_length(window: int) -> int:
        length = window
        for _ in range(4):  # each block: two valid convs (-2 each), then pool 2
            length = (length - 4) // 2
        return length

    @property
    def window(self) -> int:
        return self.config["window"]

    def set_normalisation(self, mean: np.ndarray, std: np.ndarray) -> None:
        """Per-channel statistics (9,) of the training signals; std must be > 0."""
        mean = torch.as_tensor(np.asarray(mean, dtype=np.float32))
        std = torch.as_tensor(np.asarray(std, dtype=np.float32))
        if mean.shape != (N_SIGNALS,) or std.shape != (N_SIGNALS,):
            raise ValueError(f"mean and std must have shape ({N_SIGNALS},)")
        if not torch.all(torch.isfinite(mean)) or not torch.all(std > 0):
            raise ValueError("normalisation must be finite with std > 0")
        self.signal_mean.copy_(mean)
        self.signal_std.copy_(std)

    def _normalise(self, signals: torch.Tensor) -> torch.Tensor:
        # (..., T, 9) raw -> (..., 9, T) normalised
        return ((signals - self.signal_mean) / self.signal_std).transpose(-1, -2)

    def forward(self, windows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Window-by-window evaluation.

        Parameters
        ----------
        windows : (B, window, 9) tensor
            Raw signals (N, N m, m/s).

        Returns
        -------
        logits : (B, 2)
            Class scores ``[no insertion, insertion]`` (softmax gives p).
        location : (B, 2)
            Insertion start and end as fractions of the window.
        """
        if windows.ndim != 3 or windows.shape[1:] != (self.window, N_SIGNALS):
            raise ValueError(
                f"windows must have shape (B, {self.window}, {N_SIGNALS}), "
                f"got {tuple(windows.shape)}"
            )
        x = self._normalise(windows)
        for block in self.trunk:
            x = block(x)
        logits = self.classifier(self.classification_block(x).flatten(1))
        location = self.localiser(self.localisation_block(x).flatten(1))
        return logits, location

    def scan(
        self, signals: torch.Tensor, stride: int = WINDOW_STRIDE
    ) -> tuple[np.ndarray, torch.Tensor, torch.Tensor]:
        """The outputs of every window ``[n, n + window)``, ``n = 0, stride, ...``, in one pass.

        Equal to ``forward`` on the stacked windows up to float rounding (see the module
        docstring for how pooling is kept aligned). Call in eval mode.

        Parameters
        ----------
        signals : (T, 9) tensor
            Raw signals of a whole (already padded) demonstration, ``T >= window``.
        stride : int
            Distance between window starts, samples.

        Returns
        -------
        starts : (M,) int array
            Window starts.
        logits, location : (M, 2) tensors
            As :meth:`forward` gives for those windows.
        """
        if self.training:
            raise RuntimeError("scan() is exact only in eval mode (batch norm); call .eval()")
        if signals.ndim != 2 or signals.shape[1] != N_SIGNALS or signals.shape[0] < self.window:
            raise ValueError(
                f"signals must have shape (T >= {self.window}, {N_SIGNALS}), "
                f"got {tuple(signals.shape)}"
            )
        if stride < 1:
            raise ValueError(f"stride must be >= 1, got {stride}")
        length = int(signals.shape[0])
        starts = np.arange(0, length - self.window + 1, stride, dtype=np.int64)
        # (phase maps, C, T'), their offsets and their common step
        maps, offsets, step = self._normalise(signals)[None], np.zeros(1, dtype=np.int64), 1
        for block in self.trunk:
            maps, offsets, step = _pool_phases(_folded_convs(block, maps), offsets, step, starts)
        outputs = []
        for block, linear in (
            (self.classification_block, self.classifier),
            (self.localisation_block, self.localiser),
        ):
            head, head_offsets, head_step = _pool_phases(
                _folded_convs(block, maps), offsets, step, starts
            )
            # the linear layer on each window's own (C, L) slice: a convolution over the map
            kernel = linear.weight.view(2, -1, self.head_length)
            scores = nn.functional.conv1d(head, kernel, linear.bias)  # (phases, 2, positions)
            # window n reads the map of offset n mod step at index n // step
            phase = torch.as_tensor(np.searchsorted(head_offsets, starts % head_step))
            outputs.append(scores[phase, :, torch.as_tensor(starts // head_step)])
        return starts, outputs[0], outputs[1]


def _folded_convs(block: _ConvBlock, x: torch.Tensor) -> torch.Tensor:
    """``block.convs(x)`` in eval mode with each batch norm folded into its convolution."""
    conv_a, norm_a, _, conv_b, norm_b, _ = block.convs
    for conv, norm in ((conv_a, norm_a), (conv_b, norm_b)):
        scale = norm.weight / torch.sqrt(norm.running_var + norm.eps)
        weight = conv.weight * scale[:, None, None]
        bias = (conv.bias - norm.running_mean) * scale + norm.bias
        x = torch.relu(nn.functional.conv1d(x, weight, bias))
    return x


def _pool_phases(
    h: torch.Tensor, offsets: np.ndarray, step: int, starts: np.ndarray
) -> tuple[torch.Tensor, np.ndarray, int]:
    """Max-pool every phase map at offsets 0 and 1; keep the phases some window start uses.

    Returns the pooled maps (one batch, sorted by offset), their offsets and their new step.
    """
    new_step = 2 * step
    used = set((starts % new_step).tolist())
    even = nn.functional.max_pool1d(h, 2, 2)
    odd = nn.functional.max_pool1d(h[..., 1:], 2, 2)
    if odd.shape[-1] < even.shape[-1]:  # pad at the end: no window reads that position
        odd = torch.cat([odd, odd[..., -1:]], dim=-1)
    candidates = np.concatenate([offsets, offsets + step])
    keep = [k for k in np.argsort(candidates, kind="stable") if int(candidates[k]) in used]
    both = torch.cat([even, odd])
    return both[torch.as_tensor(keep)], candidates[keep], new_step
