"""Demonstrations: the one record every part of the kit reads and writes.

A :class:`Demonstration` holds what the simulated cell records at 125 Hz during kinesthetic
teaching (time, TCP pose and twist, wrist wrench, gripper), and the ground truth the simulation
knows (task phase per sample, insertion intervals, the human's force). Pose logs imported from CSV
(:func:`segdmp.io.read_pose_log`) fill only time and pose.

File format (``.npz``, read with ``np.load(..., allow_pickle=False)``; no pickled objects):

========================== ====== ======= =================================================
key                        shape  dtype   meaning
========================== ====== ======= =================================================
``t_s``                    (N,)   float64 time, strictly increasing, s
``position_m``             (N, 3) float64 TCP position in the robot base frame, m
``quaternion_wxyz``        (N, 4) float64 TCP orientation in the base frame, unit, [w, x, y, z]
``linear_velocity_mps``    (N, 3) float64 TCP linear velocity in the base frame, m/s
``angular_velocity_radps`` (N, 3) float64 TCP angular velocity in the base frame, rad/s
``force_N``                (N, 3) float64 wrist force, tool frame, gravity-compensated, N
``torque_Nm``              (N, 3) float64 wrist torque, tool frame, gravity-compensated, N m
``gripper_command``        (N,)   int8    0 = open, 1 = close (the button the human presses)
``gripper_width_m``        (N,)   float64 measured finger opening, m
``phase``                  (N,)   int8    ground-truth task phase, a :class:`Phase` code
``insertion_intervals``    (K, 2) int64   ground-truth insertions, [start, end) sample indices
``human_force_N``          (N, 3) float64 the simulated human's force on the tool, base frame, N
``joint_positions_rad``    (N, 6) float64 UR5 joint angles (shoulder pan ... wrist 3), rad
``metadata_json``          ()     str     JSON object: task, seeds, demonstrator style, ...
========================== ====== ======= =================================================

Only ``t_s``, ``position_m`` and ``quaternion_wxyz`` are required; every other array is optional
and stored only when present. ``schema_version`` is stored as well.
"""

from __future__ import annotations

import dataclasses
import enum
import io
import json
import os
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from segdmp._atomic import atomic_write_bytes
from segdmp._units import check_position_metres, check_time_scale

__all__ = [
    "Demonstration",
    "Phase",
    "PHASE_COLOURS",
    "DemonstrationError",
    "SCHEMA_VERSION",
    "SAMPLE_RATE_HZ",
]

SCHEMA_VERSION = 1
SAMPLE_RATE_HZ = 125.0
"""The rate of the simulated cell's controller and recorder (as the UR5's 125 Hz RTDE loop)."""

# Quaternions further than this from unit norm are rejected rather than silently normalised.
_UNIT_TOLERANCE = 1e-6

MAX_MEMBER_BYTES = 256 * 2**20
"""Largest array a demonstration file may hold: 256 MiB is 2.5 hours of a 125 Hz (N, 3)
float64 signal, so a larger member is damaged or hostile and is refused before it is read."""
MAX_MEMBERS = 64
"""A demonstration has 14 arrays at most; an archive with more members is not one."""


class DemonstrationError(ValueError):
    """A demonstration (or its file) is malformed. The message names the file, field and problem."""


class Phase(enum.IntEnum):
    """Task phases, as in the paper's segmentation (Sec. IV-B.3), plus "other" for free moves."""

    OTHER = 0
    INITIAL_APPROACH = 1
    PICKUP = 2
    INSERTION_APPROACH = 3
    INSERTION = 4
    RETRACTION = 5


PHASE_COLOURS: dict[Phase, tuple[float, float, float]] = {
    Phase.OTHER: (0.5, 0.5, 0.5),
    Phase.INITIAL_APPROACH: (0.12, 0.47, 0.71),
    Phase.PICKUP: (1.0, 0.5, 0.05),
    Phase.INSERTION_APPROACH: (0.17, 0.63, 0.17),
    Phase.INSERTION: (0.84, 0.15, 0.16),
    Phase.RETRACTION: (0.58, 0.4, 0.74),
}
"""The colour (RGB, 0-1) of each phase wherever phases are drawn: pages, plots (tab10)."""

_VECTOR_FIELDS: dict[str, tuple[int | None, type]] = {
    # name: (columns or None for 1-D, dtype)
    "linear_velocity_mps": (3, np.float64),
    "angular_velocity_radps": (3, np.float64),
    "force_N": (3, np.float64),
    "torque_Nm": (3, np.float64),
    "gripper_command": (None, np.int8),
    "gripper_width_m": (None, np.float64),
    "phase": (None, np.int8),
    "human_force_N": (3, np.float64),
    "joint_positions_rad": (6, np.float64),
}


@dataclasses.dataclass(frozen=True, eq=False)
class Demonstration:
    """One recorded demonstration, sampled at the times ``t_s``.

    Arrays are validated on construction (shapes, finiteness, strictly increasing time on a
    recording's time scale, positions in metres, unit quaternions) and made read-only, so a
    Demonstration can be shared without copies.

    Parameters
    ----------
    t_s : (N,) array
        Sample times in seconds, strictly increasing. They need not start at 0 (epoch seconds
        are fine); the median step must be 10 us to 1 s and the whole at most 24 h
        (:func:`segdmp._units.check_time_scale`: stamps in ms, us or ns are refused with the
        unit named).
    position_m : (N, 3) array
        TCP position in the robot base frame, metres.
    quaternion_wxyz : (N, 4) array
        TCP orientation, unit quaternions ``[w, x, y, z]``.
    linear_velocity_mps, angular_velocity_radps : (N, 3), optional
        TCP twist in the base frame.
    force_N, torque_Nm : (N, 3), optional
        Gravity-compensated wrist wrench in the tool frame.
    human_force_N : (N, 3), optional
        Ground truth: the simulated human's force on the tool, base frame.
    joint_positions_rad : (N, 6), optional
        The arm's joint angles, for rendering and exact replay.
    gripper_command : (N,) int, optional
        0 open, 1 close.
    gripper_width_m : (N,), optional
        Finger opening in metres.
    phase : (N,) int, optional
        Ground-truth :class:`Phase` per sample.
    insertion_intervals : (K, 2) int, optional
        Ground-truth insertions as half-open sample-index intervals ``[start, end)``.
    metadata : mapping, optional
        JSON-serialisable facts about the recording (task name, seeds, style).
    source : str, optional
        Where the demonstration came from (a file name); used in error messages only.
    """

    t_s: np.ndarray
    position_m: np.ndarray
    quaternion_wxyz: np.ndarray
    linear_velocity_mps: np.ndarray | None = None
    angular_velocity_radps: np.ndarray | None = None
    force_N: np.ndarray | None = None
    torque_Nm: np.ndarray | None = None
    gripper_command: np.ndarray | None = None
    gripper_width_m: np.ndarray | None = None
    phase: np.ndarray | None = None
    insertion_intervals: np.ndarray | None = None
    human_force_N: np.ndarray | None = None
    joint_positions_rad: np.ndarray | None = None
    metadata: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    source: str = "<memory>"

    def __post_init__(self) -> None:
        where = self.source
        t = _as_array(self.t_s, "t_s", where, np.float64)
        if t.ndim != 1:
            raise DemonstrationError(f"{where}: field 't_s' must be 1-D, got shape {t.shape}")
        n = t.shape[0]
        if n < 2:
            raise DemonstrationError(f"{where}: field 't_s' needs at least 2 samples, got {n}")
        _check_finite(t, "t_s", where)
        dt = np.diff(t)
        if np.any(dt <= 0):
            k = int(np.flatnonzero(dt <= 0)[0])
            kind = "duplicate" if dt[k] == 0 else "unsorted"
            raise DemonstrationError(
                f"{where}: field 't_s' has {kind} timestamps at samples {k} and {k + 1} "
                f"({float(t[k])!r} s, {float(t[k + 1])!r} s); times must be strictly increasing"
            )
        check_time_scale(t, f"{where}: field 't_s'", DemonstrationError)
        object.__setattr__(self, "t_s", _freeze(t))

        pos = _as_array(self.position_m, "position_m", where, np.float64)
        _check_shape(pos, (n, 3), "position_m", where)
        _check_finite(pos, "position_m", where)
        check_position_metres(pos, f"{where}: field 'position_m'", DemonstrationError)
        object.__setattr__(self, "position_m", _freeze(pos))

        quat = _as_array(self.quaternion_wxyz, "quaternion_wxyz", where, np.float64)
        _check_shape(quat, (n, 4), "quaternion_wxyz", where)
        _check_finite(quat, "quaternion_wxyz", where)
        norm_error = np.abs(np.linalg.norm(quat, axis=1) - 1.0)
        if np.any(norm_error > _UNIT_TOLERANCE):
            k = int(np.argmax(norm_error))
            raise DemonstrationError(
                f"{where}: field 'quaternion_wxyz' is not unit at sample {k} "
                f"(norm {np.linalg.norm(quat[k]):.6f}); normalise it, order is [w, x, y, z]"
            )
        object.__setattr__(self, "quaternion_wxyz", _freeze(quat))

        for name, (cols, dtype) in _VECTOR_FIELDS.items():
            value = getattr(self, name)
            if value is None:
                continue
            arr = _as_array(value, name, where, dtype)
            _check_shape(arr, (n,) if cols is None else (n, cols), name, where)
            if arr.dtype.kind == "f":
                _check_finite(arr, name, where)
            object.__setattr__(self, name, _freeze(arr))

        if self.gripper_command is not None and not np.all(np.isin(self.gripper_command, (0, 1))):
            raise DemonstrationError(f"{where}: field 'gripper_command' must hold only 0 and 1")
        if self.phase is not None:
            valid = [int(p) for p in Phase]
            if not np.all(np.isin(self.phase, valid)):
                raise DemonstrationError(
                    f"{where}: field 'phase' holds codes outside {valid} (see segdmp.data.Phase)"
                )

        if self.insertion_intervals is not None:
            iv = np.asarray(self.insertion_intervals)
            if iv.size == 0:
                iv = np.zeros((0, 2), dtype=np.int64)
            if iv.ndim != 2 or iv.shape[1] != 2 or iv.dtype.kind not in "iu":
                raise DemonstrationError(
                    f"{where}: field 'insertion_intervals' must be a (K, 2) integer array, "
                    f"got shape {iv.shape} dtype {iv.dtype}"
                )
            iv = iv.astype(np.int64)
            if np.any(iv[:, 0] < 0) or np.any(iv[:, 1] > n) or np.any(iv[:, 1] <= iv[:, 0]):
                raise DemonstrationError(
                    f"{where}: field 'insertion_intervals' must hold [start, end) with "
                    f"0 <= start < end <= {n}, got {iv.tolist()}"
                )
            object.__setattr__(self, "insertion_intervals", _freeze(iv))

        try:
            meta = json.loads(json.dumps(dict(self.metadata)))
        except (TypeError, ValueError) as err:
            raise DemonstrationError(f"{where}: metadata is not JSON-serialisable: {err}") from err
        object.__setattr__(self, "metadata", meta)

    # -- derived views -------------------------------------------------------------------------
    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return int(self.t_s.shape[0])

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample, seconds."""
        return float(self.t_s[-1] - self.t_s[0])

    @property
    def pose(self) -> np.ndarray:
        """(N, 7) array ``[x, y, z, qw, qx, qy, qz]``."""
        return np.hstack([self.position_m, self.quaternion_wxyz])

    @property
    def wrench(self) -> np.ndarray:
        """(N, 6) array ``[Fx, Fy, Fz, Tx, Ty, Tz]`` in the tool frame (N, N m)."""
        self._require("force_N", "torque_Nm")
        return np.hstack([self.force_N, self.torque_Nm])

    def cnn_signals(self) -> np.ndarray:
        """(N, 9) ``[Fx, Fy, Fz, Tx, Ty, Tz, Vx, Vy, Vz]``: the paper's CNN input (Sec. IV-A)."""
        self._require("force_N", "torque_Nm", "linear_velocity_mps")
        return np.hstack([self.force_N, self.torque_Nm, self.linear_velocity_mps])

    def _require(self, *names: str) -> None:
        missing = [name for name in names if getattr(self, name) is None]
        if missing:
            raise DemonstrationError(
                f"{self.source}: this demonstration has no {', '.join(missing)}"
            )

    def replace(self, **changes: Any) -> Demonstration:
        """A copy with some fields replaced (validated again)."""
        return dataclasses.replace(self, **changes)

    def slice(self, start: int, stop: int) -> Demonstration:
        """Samples ``[start, stop)`` as a new Demonstration; intervals are clipped and shifted."""
        n = self.n_samples
        if not 0 <= start < stop <= n or stop - start < 2:
            raise DemonstrationError(
                f"{self.source}: slice [{start}, {stop}) is not a range of >= 2 samples in [0, {n}]"
            )
        changes: dict[str, Any] = {"t_s": self.t_s[start:stop]}
        for name in ("position_m", "quaternion_wxyz", *_VECTOR_FIELDS):
            value = getattr(self, name)
            if value is not None:
                changes[name] = value[start:stop]
        if self.insertion_intervals is not None:
            iv = np.clip(self.insertion_intervals, start, stop) - start
            changes["insertion_intervals"] = iv[iv[:, 1] > iv[:, 0]]
        return dataclasses.replace(self, **changes)

    def equals(self, other: Demonstration) -> bool:
        """True when every field is identical, bit for bit (``source`` is ignored)."""
        for field in dataclasses.fields(self):
            if field.name == "source":
                continue
            a, b = getattr(self, field.name), getattr(other, field.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if a is None or b is None or a.dtype != b.dtype or not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    # -- files ---------------------------------------------------------------------------------
    def to_bytes(self) -> bytes:
        """The ``.npz`` file content (uncompressed members, stable member order)."""
        arrays: dict[str, np.ndarray] = {
            "schema_version": np.asarray(SCHEMA_VERSION, dtype=np.int64),
            "metadata_json": np.asarray(json.dumps(self.metadata, sort_keys=True)),
        }
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, np.ndarray):
                arrays[field.name] = value
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        return buffer.getvalue()

    def save(self, path: str | os.PathLike) -> Path:
        """Write the demonstration to ``path`` (``.npz``) atomically and return the path."""
        path = Path(path)
        if path.suffix != ".npz":
            raise DemonstrationError(f"{path}: a demonstration file must end in .npz")
        atomic_write_bytes(path, self.to_bytes())
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> Demonstration:
        """Read a demonstration written by :meth:`save`; never unpickles.

        Raises
        ------
        DemonstrationError
            When the file is missing, is not an ``.npz``, lacks a required field, or holds a
            field of the wrong shape, with the file and field named.
        """
        path = Path(path)
        if not path.is_file():
            raise DemonstrationError(f"{path}: no such demonstration file")
        if not zipfile.is_zipfile(path):
            raise DemonstrationError(f"{path}: not a readable .npz file (not a zip archive)")
        _check_members(path)
        try:
            with np.load(path, allow_pickle=False) as npz:
                members = {key: npz[key] for key in npz.files}
        except ValueError as err:
            raise DemonstrationError(f"{path}: holds pickled objects, which are refused") from err
        except Exception as err:  # zipfile.BadZipFile, OSError, ...
            raise DemonstrationError(f"{path}: not a readable .npz file ({err})") from err
        return cls.from_arrays(members, source=str(path))

    @classmethod
    def from_arrays(
        cls, members: Mapping[str, np.ndarray], source: str = "<memory>"
    ) -> Demonstration:
        """Build from the arrays of a demonstration file (see the module docstring)."""
        version = int(members.get("schema_version", SCHEMA_VERSION))
        if version != SCHEMA_VERSION:
            raise DemonstrationError(
                f"{source}: schema_version {version} is not supported (this kit reads "
                f"{SCHEMA_VERSION})"
            )
        for required in ("t_s", "position_m", "quaternion_wxyz"):
            if required not in members:
                raise DemonstrationError(f"{source}: required field '{required}' is missing")
        names = {f.name for f in dataclasses.fields(cls)} - {"metadata", "source"}
        unknown = set(members) - names - {"schema_version", "metadata_json"}
        if unknown:
            raise DemonstrationError(f"{source}: unknown fields {sorted(unknown)}")
        kwargs: dict[str, Any] = {k: np.asarray(v) for k, v in members.items() if k in names}
        if "metadata_json" in members:
            try:
                kwargs["metadata"] = json.loads(str(members["metadata_json"]))
            except ValueError as err:
                raise DemonstrationError(f"{source}: field 'metadata_json' is not JSON") from err
        return cls(source=source, **kwargs)


def _check_members(path: Path) -> None:
    """Refuse an archive whose members would be too large, from the headers alone.

    The zip directory gives each member's unpacked size, and each ``.npy`` header its shape
    and dtype: both are checked before numpy allocates or reads an array.
    """
    try:
        with zipfile.ZipFile(path) as archive:
            infos = archive.infolist()
            if len(infos) > MAX_MEMBERS:
                raise DemonstrationError(
                    f"{path}: {len(infos)} members, more than a demonstration file has "
                    f"({MAX_MEMBERS}); refused"
                )
            for info in infos:
                name = info.filename
                if info.file_size > MAX_MEMBER_BYTES:
                    raise DemonstrationError(
                        f"{path}: member {name!r} unpacks to {info.file_size} bytes, more than "
                        f"the {MAX_MEMBER_BYTES} a demonstration array may have; refused "
                        "without reading it"
                    )
                if not name.endswith(".npy"):
                    raise DemonstrationError(f"{path}: member {name!r} is not a .npy array")
                with archive.open(info) as member:
                    version = np.lib.format.read_magic(member)
                    if version == (1, 0):
                        shape, _, dtype = np.lib.format.read_array_header_1_0(member)
                    else:
                        shape, _, dtype = np.lib.format.read_array_header_2_0(member)
                if dtype.hasobject:
                    raise DemonstrationError(
                        f"{path}: member {name!r} holds pickled objects, which are refused"
                    )
                n_bytes = int(np.prod(shape, dtype=np.float64)) * dtype.itemsize
                if n_bytes > info.file_size:
                    raise DemonstrationError(
                        f"{path}: member {name!r} claims shape {shape} ({n_bytes} bytes) in a "
                        f"member of {info.file_size} bytes; the file is damaged"
                    )
    except DemonstrationError:
        raise
    except Exception as err:  # zipfile.BadZipFile, a truncated or malformed .npy header, ...
        raise DemonstrationError(f"{path}: not a readable .npz file ({err})") from err


def _as_array(value: Any, name: str, where: str, dtype: type) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        raise DemonstrationError(f"{where}: field '{name}' must be numeric, got dtype {arr.dtype}")
    if np.dtype(dtype).kind in "iu" and arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)) or not np.all(arr == np.round(arr)):
            raise DemonstrationError(f"{where}: field '{name}' must hold integers")
    return np.array(arr, dtype=dtype, copy=True)


def _check_shape(arr: np.ndarray, shape: tuple[int, ...], name: str, where: str) -> None:
    if arr.shape != shape:
        raise DemonstrationError(
            f"{where}: field '{name}' must have shape {shape}, got {arr.shape}"
        )


def _check_finite(arr: np.ndarray, name: str, where: str) -> None:
    bad = ~np.isfinite(arr)
    if np.any(bad):
        k = int(np.argwhere(bad)[0][0])
        raise DemonstrationError(f"{where}: field '{name}' has NaN or inf at sample {k}")


def _freeze(arr: np.ndarray) -> np.ndarray:
    arr.setflags(write=False)
    return arr
