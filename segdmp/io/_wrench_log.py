"""Import a real robot's force/torque recording (CSV) for the insertion detector.

:func:`read_wrench_log` reads a CSV of time, wrist force and torque and, when logged, the TCP
pose, the TCP velocity and the gripper, and returns a :class:`WrenchLog` on the kit's 125 Hz
grid: SI units, the wrench in the tool frame, the velocity in the robot base frame, as the
simulated cell records them (:class:`segdmp.data.Demonstration`). ``log.cnn_signals()`` is the
detector's input; ``log.demonstration()`` (when a pose was logged) the record the segmentation
and the DMPs read.

Header convention
-----------------
Column names are matched without case and surrounding spaces. Each signal has names, and a name
may carry its unit after an underscore or in brackets (``fz_N``, ``Fz [kN]``, ``x (mm)``,
``t_ms``):

=============== ================================= ============================================
signal          names                             units (default first)
=============== ================================= ============================================
time            ``t``, ``time``, ``timestamp``    s, ms, us, ns (epoch or relative); or
                                                  date-time strings
force           ``fx fy fz``                      N, kN, mN
torque          ``tx ty tz`` or ``mx my mz``      Nm, Nmm, kNm
position        ``x y z`` (optional)              m, mm
orientation     ``qw qx qy qz`` (unit quaternion) rad, deg (rotation vector only)
                or ``rx ry rz`` (rotation vector,
                as UR robots log it) (optional)
velocity        ``vx vy vz`` (optional)           mps (m/s), mmps (mm/s)
gripper         ``gripper`` (optional)            0 open, 1 closed
=============== ================================= ============================================

Other columns are ignored and listed in the metadata. ``columns={"fx": "Force X", ...}`` maps
signals to other names (``columns="ur-rtde"``: the names of a UR RTDE recording,
:data:`UR_RTDE_COLUMNS`); ``units={"force": "kN", "time": "ms"}`` states units without
renaming (a unit in the name and a different one in ``units`` is an error).

Frames: ``wrench_frame="tool"`` (a wrist sensor's own frame, the default) or ``"base"`` (as UR's
``actual_TCP_force`` is given): a base-frame wrench is turned into the tool frame with the
logged orientation, ``F_tool = R^T F_base`` (likewise the torque, about the same point).
``velocity_frame="base"`` (default) or ``"tool"`` (``v_base = R v_tool``). Without logged
velocity, the velocity is the derivative of the resampled position (central differences).

Resampling: the stamps are interpolated (linearly) onto a uniform grid near their median rate
``r`` chosen so that ``125 / r = p / q`` exactly with small integers, then
``scipy.signal.resample_poly`` resamples by ``p / q``: its FIR filter (Kaiser window, beta 8)
low-passes the signal below the lower of the two Nyquist frequencies before decimation, so a
500 Hz log loses what a 125 Hz one cannot hold instead of aliasing it (a 100 Hz tone in a 1 kHz
log comes out below 1 %), and a 50 Hz log is interpolated band-limited (tests measure both).
The gripper channel is held (no filter).

Refused, with the reason: a file that is not UTF-8 text (gzip, zip, UTF-16), no time or no
wrench column, a partial group (``fx fy`` without ``fz``), unsorted or repeated stamps, a time
scale no demonstration has, a median rate below 10 Hz, a gap in the stamps over ``max_gap_s``,
a recording shorter than one detector window (8 s), and units that the values contradict
(positions beyond 10 m: millimetres? speeds over 5 m/s: mm/s? forces over 2000 N or, when no
unit was given, never above 0.2 N: mN or kN? torques over 500 N m: N mm?).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from collections.abc import Mapping
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from segdmp.data import SAMPLE_RATE_HZ, Demonstration, DemonstrationError
from segdmp.io._pose_log import MAX_POSITION_M, unit_continuous_quaternions
from segdmp.io._text import numeric_column, read_csv_table, stamps_to_seconds

__all__ = [
    "WrenchLog",
    "read_wrench_log",
    "resample_uniform",
    "UR_RTDE_COLUMNS",
    "MIN_RATE_HZ",
    "MIN_DURATION_S",
]

MIN_RATE_HZ = 10.0
"""Slowest median rate accepted: slower logs miss the sub-second contact events."""
MIN_DURATION_S = 8.0
"""Shortest recording accepted: one window of the detector (1000 samples at 125 Hz)."""
MAX_FORCE_N = 2000.0
"""Beyond any wrist F/T sensor's range (an FT 300 reads up to 300 N)."""
MIN_PEAK_FORCE_N = 0.2
"""A hand guiding a robot pushes several newtons: a peak below this means another unit."""
MAX_TORQUE_NM = 500.0
MAX_SPEED_MPS = 5.0
"""Faster than any collaborative arm's TCP (a UR5 moves at most about 1 m/s when guided)."""

UR_RTDE_COLUMNS = {
    "t": "timestamp",
    **{axis: f"actual_TCP_pose_{k}" for k, axis in enumerate(("x", "y", "z", "rx", "ry", "rz"))},
    **{axis: f"actual_TCP_speed_{k}" for k, axis in enumerate(("vx", "vy", "vz"))},
    **{
        axis: f"actual_TCP_force_{k}" for k, axis in enumerate(("fx", "fy", "fz", "tx", "ty", "tz"))
    },
}
"""Signals of a UR RTDE recording (``record.py``); UR logs the wrench in the base frame."""

_GROUPS = {
    "time": ("t",),
    "force": ("fx", "fy", "fz"),
    "torque": ("tx", "ty", "tz"),
    "position": ("x", "y", "z"),
    "quaternion": ("qw", "qx", "qy", "qz"),
    "rotation_vector": ("rx", "ry", "rz"),
    "velocity": ("vx", "vy", "vz"),
    "gripper": ("gripper",),
}
_ALIASES = {
    "t": ("t", "time", "timestamp"),
    "tx": ("tx", "mx"),
    "ty": ("ty", "my"),
    "tz": ("tz", "mz"),
    "gripper": ("gripper", "gripper_command"),
}
# unit name -> factor to SI, per quantity; the first is the default
_UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "sec": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9},
    "force": {"n": 1.0, "kn": 1e3, "mn": 1e-3},
    "torque": {"nm": 1.0, "n.m": 1.0, "n*m": 1.0, "nmm": 1e-3, "n.mm": 1e-3, "knm": 1e3},
    "position": {"m": 1.0, "mm": 1e-3},
    "rotation_vector": {"rad": 1.0, "deg": math.pi / 180.0},
    "velocity": {"mps": 1.0, "m/s": 1.0, "mmps": 1e-3, "mm/s": 1e-3},
}
_TIME_UNIT_NAMES = {"s": "s", "sec": "s", "ms": "ms", "us": "us", "µs": "us", "ns": "ns"}
_BRACKET = re.compile(r"^(?P<name>.+?)\s*[\[(](?P<unit>[^\])]+)[\])]$")


def _quantity(signal: str) -> str:
    return next(group for group, names in _GROUPS.items() if signal in names)


@dataclasses.dataclass(frozen=True, eq=False)
class WrenchLog:
    """A recording on the kit's grid: 125 Hz from t = 0, SI units, tool-frame wrench.

    Attributes
    ----------
    t_s : (N,) float64
        ``k / 125`` s.
    force_N, torque_Nm : (N, 3) float64
        Wrist wrench in the tool frame.
    linear_velocity_mps : (N, 3) float64 or None
        TCP velocity in the base frame (logged, or the derivative of the position).
    position_m : (N, 3) float64 or None
        TCP position in the base frame.
    quaternion_wxyz : (N, 4) float64 or None
        TCP orientation, unit ``[w, x, y, z]``.
    gripper_command : (N,) int8 or None
        0 open, 1 closed.
    metadata : dict
        How the file was read: rates, units, frames, columns, resampling.
    source : str
        The file, for messages.
    """

    t_s: np.ndarray
    force_N: np.ndarray
    torque_Nm: np.ndarray
    linear_velocity_mps: np.ndarray | None = None
    position_m: np.ndarray | None = None
    quaternion_wxyz: np.ndarray | None = None
    gripper_command: np.ndarray | None = None
    metadata: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    source: str = "<memory>"

    def __post_init__(self) -> None:
        n = len(np.asarray(self.t_s))
        shapes = {
            "force_N": (n, 3),
            "torque_Nm": (n, 3),
            "linear_velocity_mps": (n, 3),
            "position_m": (n, 3),
            "quaternion_wxyz": (n, 4),
            "gripper_command": (n,),
        }
        for name, shape in shapes.items():
            value = getattr(self, name)
            if value is None:
                continue
            value = np.asarray(value)
            if value.shape != shape or not np.all(np.isfinite(value)):
                raise DemonstrationError(
                    f"{self.source}: '{name}' must be a finite {shape} array, got {value.shape}"
                )

    @property
    def n_samples(self) -> int:
        return int(len(self.t_s))

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0])

    def cnn_signals(self) -> np.ndarray:
        """(N, 9) ``[Fx, Fy, Fz, Tx, Ty, Tz, Vx, Vy, Vz]``: the detector's input."""
        if self.linear_velocity_mps is None:
            raise DemonstrationError(
                f"{self.source}: the detector needs the TCP velocity, and the log has neither "
                "velocity (vx vy vz) nor position (x y z) columns"
            )
        return np.hstack([self.force_N, self.torque_Nm, self.linear_velocity_mps])

    def demonstration(self) -> Demonstration:
        """The recording as a :class:`segdmp.data.Demonstration` (needs the logged pose)."""
        if self.position_m is None or self.quaternion_wxyz is None:
            raise DemonstrationError(
                f"{self.source}: a Demonstration needs the TCP pose (x y z and an orientation)"
            )
        return Demonstration(
            t_s=self.t_s,
            position_m=self.position_m,
            quaternion_wxyz=self.quaternion_wxyz,
            linear_velocity_mps=self.linear_velocity_mps,
            force_N=self.force_N,
            torque_Nm=self.torque_Nm,
            gripper_command=self.gripper_command,
            metadata=self.metadata,
            source=self.source,
        )


def resample_uniform(
    t_s: np.ndarray, values: np.ndarray, rate_hz: float = SAMPLE_RATE_HZ
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Resample (N, C) ``values`` at times ``t_s`` to ``rate_hz`` (module docstring).

    Returns
    -------
    t_s : (M,) float64
        ``k / rate_hz`` from 0 up to the last input time.
    values : (M, C) float64
    info : dict
        ``input_rate_hz``, ``grid_rate_hz`` and the ``up`` / ``down`` factors.
    """
    from scipy.signal import resample_poly

    t = np.asarray(t_s, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    v = v.reshape(len(v), -1)
    if len(t) < 2 or len(t) != len(v) or np.any(np.diff(t) <= 0):
        raise ValueError("resample_uniform needs >= 2 strictly increasing times, one per row")
    if not rate_hz > 0:
        raise ValueError(f"rate_hz must be > 0, got {rate_hz}")
    t = t - t[0]
    rate_in = 1.0 / float(np.median(np.diff(t)))
    ratio = Fraction(rate_hz / rate_in).limit_denominator(100)
    up, down = ratio.numerator, ratio.denominator
    rate_grid = rate_hz * down / up
    # the 1e-9 keeps a last stamp that lies on the grid up to rounding
    n_grid = int(math.floor(t[-1] * rate_grid * (1 + 1e-9))) + 1
    grid_t = np.arange(n_grid) / rate_grid
    grid = np.column_stack([np.interp(grid_t, t, v[:, c]) for c in range(v.shape[1])])
    if up == down:
        out = grid
    else:
        out = resample_poly(grid, up, down, axis=0, padtype="line", window=("kaiser", 8.0))
    n_out = min(len(out), int(math.floor(t[-1] * rate_hz * (1 + 1e-9))) + 1)
    info = {
        "input_rate_hz": round(rate_in, 6),
        "grid_rate_hz": round(rate_grid, 6),
        "up": up,
        "down": down,
    }
    return np.arange(n_out) / rate_hz, out[:n_out], info


def _header_signals(header: list[str]) -> dict[str, tuple[str, str | None]]:
    """``{signal: (column, unit)}`` found by the header convention."""
    lookup = {
        alias: signal
        for signal in (s for g in _GROUPS.values() for s in g)
        for alias in _ALIASES.get(signal, (signal,))
    }
    found: dict[str, tuple[str, str | None]] = {}
    for column in header:
        key = column.strip().lower()
        name, unit = key, None
        match = _BRACKET.match(key)
        if match:
            name, unit = match["name"].strip(), match["unit"].strip()
        elif key not in lookup and "_" in key:
            head, tail = key.rsplit("_", 1)
            if head in lookup and tail in _UNITS.get(_quantity(lookup[head]), {}):
                name, unit = head, tail
        if name in lookup and lookup[name] not in found:
            found[lookup[name]] = (column, unit)
    return found


def _resolve_columns(
    header: list[str], columns: Mapping[str, str] | str | None, where: str
) -> dict[str, tuple[str, str | None]]:
    if isinstance(columns, str):
        if columns != "ur-rtde":
            raise ValueError(f"columns: the only preset is 'ur-rtde', got {columns!r}")
        columns = UR_RTDE_COLUMNS
    found = _header_signals(header)
    if columns:
        known = {s for g in _GROUPS.values() for s in g}
        unknown = sorted(set(columns) - known)
        if unknown:
            raise ValueError(f"columns: unknown signal(s) {unknown}; known: {sorted(known)}")
        for signal, column in columns.items():
            if column not in header:
                raise DemonstrationError(
                    f"{where}: column {column!r} (for {signal!r}) is not in the header {header}"
                )
            found[signal] = (column, None)
    return found


def _group_unit(
    group: str, found: dict, units: Mapping[str, str], where: str
) -> tuple[str | None, bool]:
    """The unit of a group of columns and whether it was stated (suffix or ``units``)."""
    table = _UNITS[group]
    named = {found[s][1] for s in _GROUPS[group] if s in found and found[s][1] is not None}
    if len(named) > 1:
        raise DemonstrationError(f"{where}: the {group} columns disagree on their unit: {named}")
    if named and next(iter(named)) not in table:
        raise DemonstrationError(
            f"{where}: the {group} columns are in {next(iter(named))!r}, not one of {sorted(table)}"
        )
    given = units.get(group)
    if given is not None:
        given = given.strip().lower()
        if given not in table:
            raise ValueError(f"units: {given!r} is not a {group} unit; known: {sorted(table)}")
        if named and named != {given}:
            raise DemonstrationError(
                f"{where}: the {group} columns are named in {next(iter(named))!r} but units "
                f"gives {given!r}"
            )
        return given, True
    return (next(iter(named)), True) if named else (None, False)


def _group(table, found, group, lines, where, required: bool) -> np.ndarray | None:
    signals = _GROUPS[group]
    present = [s for s in signals if s in found]
    if not present:
        if required:
            raise DemonstrationError(
                f"{where}: no {group} columns; a wrench log needs {list(signals)} (by the "
                f"header convention of segdmp.io.read_wrench_log, or mapped with columns=...); "
                f"found {list(table.columns)}"
            )
        return None
    if len(present) != len(signals):
        missing = [s for s in signals if s not in found]
        raise DemonstrationError(
            f"{where}: {group} columns {[found[s][0] for s in present]} without {missing}"
        )
    return np.column_stack([numeric_column(table, found[s][0], lines, where) for s in signals])


def _check_range(values, limit, where, group, unit_hint, lines) -> None:
    worst = np.max(np.abs(values), axis=1)
    if worst.max() > limit:
        k = int(np.argmax(worst))
        raise DemonstrationError(
            f"{where}: {group} reaches {worst[k]:.4g} (SI) at line {lines[k]}, beyond {limit:g}; "
            f"{unit_hint}"
        )


def read_wrench_log(
    path: str | os.PathLike,
    *,
    columns: Mapping[str, str] | str | None = None,
    units: Mapping[str, str] | None = None,
    wrench_frame: str = "tool",
    velocity_frame: str = "base",
    time_unit: str = "auto",
    delimiter: str | None = None,
    rate_hz: float = SAMPLE_RATE_HZ,
    min_duration_s: float = MIN_DURATION_S,
    max_gap_s: float = 0.25,
) -> WrenchLog:
    """Read a force/torque recording into a :class:`WrenchLog` (see the module docstring).

    Parameters
    ----------
    path : path-like
        The CSV file (UTF-8).
    columns : mapping or "ur-rtde", optional
        ``{signal: column}`` for columns the header convention does not find.
    units : mapping, optional
        ``{"time" | "force" | "torque" | "position" | "velocity" | "rotation_vector": unit}``.
    wrench_frame : {"tool", "base"}
        Frame of the logged force and torque; "base" needs an orientation.
    velocity_frame : {"base", "tool"}
        Frame of the logged velocity; "tool" needs an orientation.
    time_unit : {"auto", "s", "ms", "us", "ns"}
        Unit of numeric stamps when neither the name nor ``units`` says.
    delimiter : str, optional
        Field separator (default: guessed from the header).
    rate_hz : float
        Output rate (the kit's 125 Hz).
    min_duration_s : float
        Shortest recording accepted (default: one detector window).
    max_gap_s : float
        Longest gap between two stamps that is interpolated over.

    Raises
    ------
    DemonstrationError
        A file that cannot be used, with the reason (module docstring).
    ValueError
        Arguments that are not valid (an unknown frame, signal or unit).
    """
    path = Path(path)
    where = str(path)
    if wrench_frame not in ("tool", "base"):
        raise ValueError(f"wrench_frame must be 'tool' or 'base', got {wrench_frame!r}")
    if velocity_frame not in ("tool", "base"):
        raise ValueError(f"velocity_frame must be 'tool' or 'base', got {velocity_frame!r}")
    for name, value in (("rate_hz", rate_hz), ("max_gap_s", max_gap_s)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value}")
    if not (math.isfinite(min_duration_s) and min_duration_s >= 0):
        raise ValueError(f"min_duration_s must be a finite number >= 0, got {min_duration_s}")
    units = {str(k): str(v) for k, v in (units or {}).items()}
    if set(units) - set(_UNITS):
        raise ValueError(
            f"units: unknown quantity {sorted(set(units) - set(_UNITS))}; known: {sorted(_UNITS)}"
        )
    table, lines = read_csv_table(path, "wrench log", delimiter)
    header = list(table.columns)
    found = _resolve_columns(header, columns, where)
    if "t" not in found:
        raise DemonstrationError(
            f"{where}: no time column ('t', 'time' or 'timestamp', or columns={{'t': ...}}); "
            f"found {header}"
        )
    if len(table) < 2:
        raise DemonstrationError(f"{where}: needs at least 2 rows, found {len(table)}")
    time_unit_given, _ = _group_unit("time", found, units, where)
    stamp_unit = _TIME_UNIT_NAMES[time_unit_given] if time_unit_given else time_unit
    t_s, stamp_kind, start = stamps_to_seconds(
        table[found["t"][0]], lines, where, stamp_unit, found["t"][0]
    )
    metadata: dict[str, Any] = {
        "format": "wrench_log_csv",
        "source_file": path.name,
        "timestamp_kind": stamp_kind,
        "wrench_frame_logged": wrench_frame,
    }
    if start is not None:
        metadata["start_time"] = start
    arrays = _si_channels(table, found, units, lines, where, metadata)
    quaternion = _orientation(arrays, lines, where, metadata)
    channels = _kit_frames(arrays, quaternion, wrench_frame, velocity_frame, where)
    step = _check_timing(t_s, lines, where, min_duration_s, max_gap_s)

    names = list(channels)
    t_out, resampled, info = resample_uniform(t_s, np.hstack([channels[n] for n in names]), rate_hz)
    out: dict[str, np.ndarray] = {}
    col = 0
    for name in names:
        width = channels[name].shape[1]
        out[name] = resampled[:, col : col + width]
        col += width
    if "quaternion_wxyz" in out:
        q = out["quaternion_wxyz"]
        out["quaternion_wxyz"] = q / np.linalg.norm(q, axis=1, keepdims=True)
    if "linear_velocity_mps" in out:
        metadata["velocity"] = f"logged ({velocity_frame} frame)"
    elif "position_m" in out:
        out["linear_velocity_mps"] = np.gradient(out["position_m"], 1.0 / rate_hz, axis=0)
        metadata["velocity"] = "derivative of the position"
    gripper = _held_gripper(table, found, lines, where, t_s, t_out)
    used = {column for column, _ in found.values()}
    metadata.update(
        {
            "columns": {signal: column for signal, (column, _) in sorted(found.items())},
            "ignored_columns": [c for c in header if c not in used],
            "resampling": info,
            "largest_gap_s": round(float(step.max()), 6),
        }
    )
    return WrenchLog(
        t_s=t_out,
        force_N=out["force_N"],
        torque_Nm=out["torque_Nm"],
        linear_velocity_mps=out.get("linear_velocity_mps"),
        position_m=out.get("position_m"),
        quaternion_wxyz=out.get("quaternion_wxyz"),
        gripper_command=gripper,
        metadata=metadata,
        source=where,
    )


def _si_channels(table, found, units, lines, where, metadata) -> dict[str, np.ndarray | None]:
    """Each group of columns as an (N, k) array in SI units, checked against what units allow."""
    arrays: dict[str, np.ndarray | None] = {}
    stated: dict[str, bool] = {}
    for group in ("force", "torque", "position", "quaternion", "rotation_vector", "velocity"):
        values = _group(table, found, group, lines, where, required=group in ("force", "torque"))
        if values is not None and group in _UNITS:
            unit, stated[group] = _group_unit(group, found, units, where)
            unit = unit or next(iter(_UNITS[group]))
            values = values * _UNITS[group][unit]
            metadata[f"{group}_unit"] = unit
        arrays[group] = values
    _check_range(
        arrays["force"], MAX_FORCE_N, where, "force (N)", "is it in mN, or not a force?", lines
    )
    if not stated["force"] and np.max(np.linalg.norm(arrays["force"], axis=1)) < MIN_PEAK_FORCE_N:
        raise DemonstrationError(
            f"{where}: the force never exceeds {MIN_PEAK_FORCE_N} N; a guiding hand pushes "
            "several newtons: is it in kN? Say so with units={'force': 'kN'} or a column "
            "name like fx_kN"
        )
    _check_range(arrays["torque"], MAX_TORQUE_NM, where, "torque (N m)", "is it in N mm?", lines)
    for group, limit, hint in (
        ("position", MAX_POSITION_M, "is it in mm?"),
        ("velocity", MAX_SPEED_MPS, "is it in mm/s?"),
    ):
        if arrays[group] is not None:
            _check_range(arrays[group], limit, where, f"{group} (SI)", hint, lines)
    return arrays


def _orientation(arrays, lines, where, metadata) -> np.ndarray | None:
    """Unit, sign-continuous ``[w, x, y, z]`` from a quaternion or a rotation vector (or None)."""
    from segdmp.quaternion import exp, make_continuous

    if arrays["quaternion"] is not None:
        quaternion, corrections = unit_continuous_quaternions(
            arrays["quaternion"], lines, where, 1e-2
        )
        metadata.update(corrections)
        metadata["orientation"] = "quaternion"
        return quaternion
    if arrays["rotation_vector"] is not None:
        metadata["orientation"] = "rotation_vector"
        return make_continuous(exp(arrays["rotation_vector"]))
    return None


def _kit_frames(arrays, quaternion, wrench_frame, velocity_frame, where) -> dict[str, np.ndarray]:
    """The channels to resample: wrench in the tool frame, velocity in the base frame, pose."""
    from segdmp.quaternion import conjugate, rotate

    force, torque, velocity = arrays["force"], arrays["torque"], arrays["velocity"]
    if wrench_frame == "base":
        if quaternion is None:
            raise DemonstrationError(
                f"{where}: a base-frame wrench needs the TCP orientation (qw qx qy qz or rx ry "
                "rz) to be turned into the tool frame"
            )
        to_tool = conjugate(quaternion)  # F_tool = R^T F_base
        force, torque = rotate(to_tool, force), rotate(to_tool, torque)
    if velocity is not None and velocity_frame == "tool":
        if quaternion is None:
            raise DemonstrationError(
                f"{where}: a tool-frame velocity needs the TCP orientation to be turned into "
                "the base frame"
            )
        velocity = rotate(quaternion, velocity)
    channels = {"force_N": force, "torque_Nm": torque}
    for name, value in (
        ("linear_velocity_mps", velocity),
        ("position_m", arrays["position"]),
        ("quaternion_wxyz", quaternion),
    ):
        if value is not None:
            channels[name] = value
    return channels


def _check_timing(t_s, lines, where, min_duration_s, max_gap_s) -> np.ndarray:
    """Refuse a rate below 10 Hz, a gap over ``max_gap_s`` and a too short recording."""
    step = np.diff(t_s)
    rate_in = 1.0 / float(np.median(step))
    if rate_in < MIN_RATE_HZ:
        raise DemonstrationError(
            f"{where}: logged at {rate_in:.3g} Hz (median step {1 / rate_in:.3g} s); the "
            f"detector needs at least {MIN_RATE_HZ:g} Hz to see contact events"
        )
    if step.max() > max_gap_s:
        k = int(np.argmax(step))
        raise DemonstrationError(
            f"{where}: a {step[k]:.3g} s gap in the stamps between lines {lines[k]} and "
            f"{lines[k + 1]} (at most {max_gap_s:g} s is interpolated over); cut the "
            "recording there or pass a larger max_gap_s"
        )
    if t_s[-1] < min_duration_s:
        raise DemonstrationError(
            f"{where}: lasts {t_s[-1]:.3g} s, shorter than the detector's {min_duration_s:g} s "
            "window (1000 samples at 125 Hz); record at least that long"
        )
    return step


def _held_gripper(table, found, lines, where, t_s, t_out) -> np.ndarray | None:
    """The gripper column on the output grid, each sample holding the last logged value."""
    if "gripper" not in found:
        return None
    column = found["gripper"][0]
    values = numeric_column(table, column, lines, where)
    bad = ~np.isin(values, (0.0, 1.0))
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise DemonstrationError(
            f"{where}: column {column!r}, line {lines[k]}: {values[k]!r} is not 0 (open) or 1 "
            "(closed)"
        )
    held = np.searchsorted(t_s, t_out + 1e-9, side="right") - 1
    return values[np.clip(held, 0, len(values) - 1)].astype(np.int8)
