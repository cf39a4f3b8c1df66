"""Saving and loading a trained network: ``NAME.pt`` (weights) and ``NAME.json`` beside it.

``NAME.pt`` is ``torch.save(model.state_dict())`` (tensors only: loaded with
``weights_only=True``, so nothing is unpickled but tensors), written atomically, at most 5 MB.
``NAME.json`` (UTF-8, sorted keys):

================== ================================================================
key                meaning
================== ================================================================
``format``         ``"segdmp-insertion-cnn/1"``
``architecture``   ``trunk_filters``, ``head_filters``, ``window`` (samples)
``signals``        channel order of the input: ``Fx Fy Fz Tx Ty Tz Vx Vy Vz``
``normalisation``  ``mean`` and ``std`` per channel (N, N m, m/s) of the training data
``weights_sha256`` sha256 of ``NAME.pt``
``info``           free facts: seed, training-data checksums, metrics, history ...
================== ================================================================
"""

from __future__ import annotations

import hashlib
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import torch

from segdmp._atomic import atomic_write_bytes, atomic_write_text
from segdmp._paths import assets_dir
from segdmp.cnn._model import SIGNAL_NAMES, InsertionCNN

__all__ = [
    "WEIGHTS_FORMAT",
    "MAX_WEIGHTS_BYTES",
    "WeightsError",
    "default_weights_path",
    "save_detector",
    "load_detector",
]

WEIGHTS_FORMAT = "segdmp-insertion-cnn/1"
MAX_WEIGHTS_BYTES = 5 * 1024 * 1024


class WeightsError(ValueError):
    """A weights file or its JSON is missing or does not fit; the message names the file."""


def default_weights_path(dataset: str = "insertion-v1") -> Path:
    """``assets/cnn/<dataset>.pt`` of the kit."""
    return assets_dir() / "cnn" / f"{dataset}.pt"


def _json_path(path: Path) -> Path:
    return path.with_suffix(".json")


def _clean(value: Any) -> Any:
    """JSON-safe copy: numpy scalars to Python, NaN to None."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def save_detector(
    path: str | Path, model: InsertionCNN, info: dict[str, Any] | None = None
) -> Path:
    """Write ``path`` (``.pt``) and its ``.json`` atomically; return the ``.pt`` path.

    Raises
    ------
    WeightsError
        When the path does not end in ``.pt`` or the weights exceed 5 MB.
    """
    path = Path(path)
    if path.suffix != ".pt":
        raise WeightsError(f"{path}: weights file must end in .pt")
    buffer = io.BytesIO()
    torch.save(model.state_dict(), buffer)
    data = buffer.getvalue()
    if len(data) > MAX_WEIGHTS_BYTES:
        raise WeightsError(f"{path}: weights are {len(data) / 1e6:.1f} MB, over the 5 MB limit")
    meta = {
        "format": WEIGHTS_FORMAT,
        "architecture": model.config,
        "signals": list(SIGNAL_NAMES),
        "normalisation": {
            "mean": [float(v) for v in model.signal_mean],
            "std": [float(v) for v in model.signal_std],
        },
        "weights_sha256": hashlib.sha256(data).hexdigest(),
        "info": _clean(info or {}),
    }
    atomic_write_bytes(path, data)
    atomic_write_text(_json_path(path), json.dumps(meta, sort_keys=True, indent=1) + "\n")
    return path


def load_detector(path: str | Path | None = None) -> tuple[InsertionCNN, dict[str, Any]]:
    """The network in ``path`` (default: the shipped ``assets/cnn/insertion-v1.pt``) and its JSON.

    The network is returned in eval mode.

    Raises
    ------
    WeightsError
        Missing files, a checksum that differs from the JSON, a state dict that does not fit
        the architecture, or normalisation that disagrees with the JSON.
    """
    path = Path(path) if path is not None else default_weights_path()
    meta_path = _json_path(path)
    if not path.is_file():
        raise WeightsError(
            f"{path}: no such weights file; train with `segdmp cnn train` or pass --weights"
        )
    if not meta_path.is_file():
        raise WeightsError(f"{meta_path}: the JSON beside the weights is missing")
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except ValueError as err:
        raise WeightsError(f"{meta_path}: not valid JSON ({err})") from err
    if meta.get("format") != WEIGHTS_FORMAT:
        raise WeightsError(
            f"{meta_path}: format {meta.get('format')!r}, expected {WEIGHTS_FORMAT!r}"
        )
    data = path.read_bytes()
    if hashlib.sha256(data).hexdigest() != meta.get("weights_sha256"):
        raise WeightsError(f"{path}: sha256 differs from 'weights_sha256' in {meta_path.name}")
    try:
        state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except Exception as err:
        raise WeightsError(f"{path}: not a loadable tensor state dict ({err})") from err
    arch = meta.get("architecture", {})
    try:
        model = InsertionCNN(tuple(arch["trunk_filters"]), arch["head_filters"], arch["window"])
        model.load_state_dict(state, strict=True)
    except (KeyError, TypeError, RuntimeError) as err:
        raise WeightsError(
            f"{path}: does not fit the architecture in {meta_path.name}: {err}"
        ) from err
    norm = meta.get("normalisation", {})
    for key, buffer in (("mean", model.signal_mean), ("std", model.signal_std)):
        if not np.allclose(np.asarray(norm.get(key, []), dtype=float), buffer.numpy(), rtol=1e-6):
            raise WeightsError(f"{meta_path}: normalisation '{key}' differs from the weights")
    model.eval()
    return model, meta
