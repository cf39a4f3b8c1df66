"""Input checks shared by the primitives: one clear error per problem, naming the argument."""

from __future__ import annotations

import numpy as np

from segdmp import _units
from segdmp import quaternion as quat

# Quaternions further than this from unit norm are refused, not silently normalised.
UNIT_TOLERANCE = 1e-6


class DMPInputError(ValueError):
    """An argument to a movement primitive is malformed; the message names it and the problem."""


def times(t_s, name: str = "t_s", min_samples: int = 2, demonstration: bool = False) -> np.ndarray:
    """A 1-D, finite, strictly increasing float array of at least ``min_samples`` times.

    ``demonstration=True`` (the times a primitive is fitted to) also checks that they are a
    recording's time scale in seconds (:func:`segdmp._units.check_time_scale`): times in ms
    would make a primitive a thousand times too slow, in ns exhaust the memory.
    """
    t = np.asarray(t_s, dtype=np.float64)
    if t.ndim != 1:
        raise DMPInputError(f"{name}: must be 1-D, got shape {t.shape}")
    if t.shape[0] < min_samples:
        raise DMPInputError(f"{name}: needs at least {min_samples} samples, got {t.shape[0]}")
    finite(t, name)
    dt = np.diff(t)
    if np.any(dt <= 0):
        k = int(np.flatnonzero(dt <= 0)[0])
        kind = "duplicate" if dt[k] == 0 else "unsorted"
        raise DMPInputError(
            f"{name}: {kind} timestamps at samples {k} and {k + 1} ({t[k]!r} s, {t[k + 1]!r} s);"
            " times must be strictly increasing"
        )
    if demonstration:
        _units.check_time_scale(t, name, DMPInputError)
    return t


def finite(arr: np.ndarray, name: str) -> None:
    """Raise when ``arr`` holds NaN or inf, naming the first bad sample."""
    bad = ~np.isfinite(arr)
    if np.any(bad):
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise DMPInputError(f"{name}: holds NaN or inf at index {where}")


def samples(values, n: int, name: str, columns: int | None = None) -> np.ndarray:
    """A finite ``(n, D)`` float array (a 1-D input becomes ``(n, 1)``)."""
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] != n:
        raise DMPInputError(f"{name}: must have shape ({n}, D) to match t_s, got {arr.shape}")
    if columns is not None and arr.shape[1] != columns:
        raise DMPInputError(f"{name}: must have {columns} columns, got shape {arr.shape}")
    finite(arr, name)
    return arr


def vector(value, size: int, name: str) -> np.ndarray:
    """A finite float vector of length ``size`` (scalars allowed when ``size == 1``)."""
    arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
    if arr.shape != (size,):
        raise DMPInputError(f"{name}: must have shape ({size},), got {arr.shape}")
    finite(arr, name)
    return arr


def unit_quaternions(values, name: str) -> np.ndarray:
    """Finite ``(..., 4)`` quaternions of unit norm (to 1e-6), renormalised to round-off."""
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != 4:
        raise DMPInputError(f"{name}: last axis must be 4 ([w, x, y, z]), got shape {arr.shape}")
    finite(arr, name)
    norm = np.linalg.norm(arr, axis=-1)
    error = np.abs(norm - 1.0)
    if np.any(error > UNIT_TOLERANCE):
        k = tuple(int(i) for i in np.unravel_index(np.argmax(error), error.shape))
        raise DMPInputError(
            f"{name}: not a unit quaternion at index {k} (norm {norm[k]:.6f}); "
            "normalise it first, order is [w, x, y, z]"
        )
    return arr / norm[..., None]


def quaternion_samples(values, n: int, name: str) -> np.ndarray:
    """``(n, 4)`` unit quaternions, one per time sample, made sign-continuous
    (:func:`segdmp.quaternion.make_continuous`)."""
    q = unit_quaternions(values, name)
    if q.shape != (n, 4):
        raise DMPInputError(f"{name}: must have shape ({n}, 4) to match t_s, got {q.shape}")
    return quat.make_continuous(q)


def positive(value, name: str) -> float:
    """A finite float > 0."""
    x = float(value)
    if not np.isfinite(x) or x <= 0:
        raise DMPInputError(f"{name}: must be a finite number > 0, got {value!r}")
    return x
