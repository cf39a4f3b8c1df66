"""Saving and loading a trained network: ``NAME.pt`` (weights) and ``NAME.json`` beside it.

``NAME.pt`` is ``torch.save(model.state_dict())`` (tensors only: loaded with
``weights_only=True``, so nothing but tensors is unpickled), written atomically, at most 5 MB.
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
``provenance``     optional: :func:`segdmp._environment.provenance` of the training run
``command``        optional: the command line that made the file
================== ================================================================

Loading refuses, with a :class:`WeightsError` naming the file: a missing file or JSON, a JSON
key it does not know (or a missing one), a ``.pt`` over 5 MB, a checksum that differs from the
JSON, a file that holds anything but tensors, and tensors that are not those of the JSON's
architecture: other names, shapes or dtypes, NaN or infinity, a batch-norm variance that is not
positive, or a value beyond ±1e4 (a trained network's largest is below 10; corrupted float bytes
give huge values). Saving refuses non-finite weights and, unless asked, an existing file.
torch is imported on first use.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import pickle
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from segdmp._atomic import atomic_write_bytes, atomic_write_text
from segdmp._paths import assets_dir
from segdmp.cnn._windows import N_SIGNALS, SIGNAL_NAMES

if TYPE_CHECKING:
    from segdmp.cnn._model import InsertionCNN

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
_MAX_ABS_WEIGHT = 1e4
_REQUIRED_KEYS = ("format", "architecture", "signals", "normalisation", "weights_sha256")
_OPTIONAL_KEYS = ("info", "provenance", "command")
_ARCHITECTURE_KEYS = ("trunk_filters", "head_filters", "window")


class WeightsError(ValueError):
    """A weights file or its JSON is missing or does not fit; the message names the file."""


def default_weights_path(dataset: str = "insertion-v1") -> Path:
    """``assets/cnn/<dataset>.pt`` of the kit (``dataset`` must be a plain name)."""
    if (
        not isinstance(dataset, str)
        or not dataset
        or Path(dataset).name != dataset
        or (dataset in (".", ".."))
    ):
        raise WeightsError(f"dataset {dataset!r} is not a plain name (no folders, no '..')")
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


def _check_tensors(state: dict, expected: dict, where: str) -> None:
    """Names, shapes, dtypes and values of a state dict against a fresh model's."""
    import torch

    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise WeightsError(f"{where}: does not hold a state dict of tensors")
    missing = sorted(set(expected) - set(state))
    extra = sorted(set(state) - set(expected))
    if missing or extra:
        raise WeightsError(
            f"{where}: tensors do not fit the architecture (missing {missing[:3]}, "
            f"unexpected {extra[:3]})"
        )
    for name, reference in expected.items():
        tensor = state[name]
        if tensor.shape != reference.shape or tensor.dtype != reference.dtype:
            raise WeightsError(
                f"{where}: tensor '{name}' is {tuple(tensor.shape)} {tensor.dtype}, the "
                f"architecture needs {tuple(reference.shape)} {reference.dtype}"
            )
        if not tensor.is_floating_point():
            continue
        if not bool(torch.all(torch.isfinite(tensor))):
            raise WeightsError(f"{where}: tensor '{name}' holds NaN or infinity")
        largest = float(tensor.abs().max()) if tensor.numel() else 0.0
        if largest > _MAX_ABS_WEIGHT:
            raise WeightsError(
                f"{where}: tensor '{name}' holds {largest:.3g}, beyond ±{_MAX_ABS_WEIGHT:g}: "
                "not a trained network's value (is the file damaged?)"
            )
        if name.endswith("running_var") and not bool(torch.all(tensor > 0)):
            raise WeightsError(f"{where}: batch-norm variance '{name}' is not positive")


def save_detector(
    path: str | Path,
    model: InsertionCNN,
    info: dict[str, Any] | None = None,
    *,
    provenance: dict[str, Any] | None = None,
    command: Sequence[str] | None = None,
    overwrite: bool = False,
) -> Path:
    """Write ``path`` (``.pt``) and its ``.json`` atomically; return the ``.pt`` path.

    Parameters
    ----------
    info : dict, optional
        Free facts stored under ``info``.
    provenance : dict, optional
        The environment of the training run (:func:`segdmp._environment.provenance`).
    command : sequence of str, optional
        The command line that made the weights.
    overwrite : bool
        Replace an existing ``.pt`` or ``.json``; refused by default.

    Raises
    ------
    WeightsError
        When the path does not end in ``.pt``, a file exists and ``overwrite`` is False, a
        tensor holds NaN or infinity, or the weights exceed 5 MB.
    """
    import torch

    path = Path(path)
    if path.suffix != ".pt":
        raise WeightsError(f"{path}: weights file must end in .pt")
    if not overwrite:
        for existing in (path, _json_path(path)):
            if existing.exists():
                raise WeightsError(f"{existing}: exists; pass overwrite=True to replace it")
    state = model.state_dict()
    for name, tensor in state.items():
        if tensor.is_floating_point() and not bool(torch.all(torch.isfinite(tensor))):
            raise WeightsError(f"{path}: tensor '{name}' holds NaN or infinity; not saved")
    buffer = io.BytesIO()
    torch.save(state, buffer)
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
    if provenance is not None:
        meta["provenance"] = _clean(provenance)
    if command is not None:
        meta["command"] = [str(c) for c in command]
    atomic_write_bytes(path, data)
    atomic_write_text(_json_path(path), json.dumps(meta, sort_keys=True, indent=1) + "\n")
    return path


def _read_meta(meta_path: Path) -> dict[str, Any]:
    """The JSON beside the weights, with every key checked."""
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as err:
        raise WeightsError(f"{meta_path}: not valid UTF-8 JSON ({err})") from err
    if not isinstance(meta, dict):
        raise WeightsError(f"{meta_path}: must hold a JSON object")
    if meta.get("format") != WEIGHTS_FORMAT:
        raise WeightsError(
            f"{meta_path}: format {meta.get('format')!r}, expected {WEIGHTS_FORMAT!r}"
        )
    unknown = sorted(set(meta) - set(_REQUIRED_KEYS) - set(_OPTIONAL_KEYS))
    missing = [k for k in _REQUIRED_KEYS if k not in meta]
    if unknown or missing:
        raise WeightsError(
            f"{meta_path}: unknown key(s) {unknown} / missing key(s) {missing}; the format "
            f"{WEIGHTS_FORMAT} has {list(_REQUIRED_KEYS)} and optionally {list(_OPTIONAL_KEYS)}"
        )
    arch = meta["architecture"]
    if not isinstance(arch, dict) or sorted(arch) != sorted(_ARCHITECTURE_KEYS):
        raise WeightsError(
            f"{meta_path}: 'architecture' must have exactly the keys {list(_ARCHITECTURE_KEYS)}, "
            f"got {sorted(arch) if isinstance(arch, dict) else type(arch).__name__}"
        )
    filters = arch["trunk_filters"]
    if (
        not isinstance(filters, list)
        or len(filters) != 3
        or not all(_positive_int(f) for f in filters)
        or not _positive_int(arch["head_filters"])
        or not _positive_int(arch["window"])
    ):
        raise WeightsError(
            f"{meta_path}: 'architecture' needs three positive trunk_filters and positive "
            f"head_filters and window, got {arch}"
        )
    if meta["signals"] != list(SIGNAL_NAMES):
        raise WeightsError(
            f"{meta_path}: 'signals' is {meta['signals']}, this kit feeds {list(SIGNAL_NAMES)}"
        )
    norm = meta["normalisation"]
    if not isinstance(norm, dict) or sorted(norm) != ["mean", "std"]:
        raise WeightsError(f"{meta_path}: 'normalisation' must have exactly 'mean' and 'std'")
    for key in ("mean", "std"):
        values = norm[key]
        if (
            not isinstance(values, list)
            or len(values) != N_SIGNALS
            or not all(isinstance(v, int | float) and math.isfinite(v) for v in values)
        ):
            raise WeightsError(
                f"{meta_path}: 'normalisation.{key}' must be {N_SIGNALS} finite numbers"
            )
    if not all(v > 0 for v in norm["std"]):
        raise WeightsError(f"{meta_path}: 'normalisation.std' must be > 0")
    if not isinstance(meta.get("info", {}), dict):
        raise WeightsError(f"{meta_path}: 'info' must be a JSON object")
    return meta


def _positive_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value > 0


def load_detector(path: str | Path | None = None) -> tuple[InsertionCNN, dict[str, Any]]:
    """The network in ``path`` (default: the shipped ``assets/cnn/insertion-v1.pt``) and its JSON.

    The network is returned in eval mode, on the CPU.

    Raises
    ------
    WeightsError
        For every refusal listed in the module docstring.
    """
    import torch

    from segdmp.cnn._model import InsertionCNN

    path = Path(path) if path is not None else default_weights_path()
    meta_path = _json_path(path)
    if not path.is_file():
        raise WeightsError(
            f"{path}: no such weights file; train with `segdmp cnn train` or pass --weights"
        )
    if not meta_path.is_file():
        raise WeightsError(f"{meta_path}: the JSON beside the weights is missing")
    meta = _read_meta(meta_path)
    size = path.stat().st_size
    if size > MAX_WEIGHTS_BYTES:
        raise WeightsError(f"{path}: {size / 1e6:.1f} MB, over the 5 MB limit of a weights file")
    data = path.read_bytes()
    if hashlib.sha256(data).hexdigest() != meta["weights_sha256"]:
        raise WeightsError(f"{path}: sha256 differs from 'weights_sha256' in {meta_path.name}")
    try:
        state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as err:
        # torch's own message suggests unpickling anyway; the kit never does.
        raise WeightsError(
            f"{path}: holds Python objects besides tensors, and the kit loads only plain "
            "tensor state dicts (it never unpickles anything else); save the network with "
            "segdmp.cnn.save_detector"
        ) from err
    except Exception as err:  # a damaged archive: RuntimeError, EOFError, zipfile errors ...
        raise WeightsError(
            f"{path}: not a readable torch weights file ({type(err).__name__}; is it damaged "
            "or truncated?)"
        ) from err
    arch = meta["architecture"]
    try:
        model = InsertionCNN(tuple(arch["trunk_filters"]), arch["head_filters"], arch["window"])
    except ValueError as err:
        raise WeightsError(f"{meta_path}: 'architecture' {arch}: {err}") from err
    _check_tensors(state, model.state_dict(), str(path))
    model.load_state_dict(state, strict=True)
    norm = meta["normalisation"]
    for key, buffer in (("mean", model.signal_mean), ("std", model.signal_std)):
        if not np.allclose(np.asarray(norm[key], dtype=float), buffer.numpy(), rtol=1e-6):
            raise WeightsError(f"{meta_path}: normalisation '{key}' differs from the weights")
    model.eval()
    return model, meta
