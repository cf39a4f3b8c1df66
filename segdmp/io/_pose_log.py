"""Import pose logs recorded on a real robot (CSV, as a ROS pose logger writes them).

The course report's eleven demonstrations were recorded by a ROS 2 node that wrote one CSV row per
received pose, with a header such as::

    timestamp,x,y,z,qx,qy,qz,qw,roll,pitch,yaw,...,logging_active
    2026-01-14 21:12:17.933,0.2811,0.9094,0.1513,0.1012,0.9877,0.1117,0.0418,2.910,0.060,2.930,...,1

:func:`read_pose_log` turns such a file into a :class:`segdmp.data.Demonstration` (time from 0 s,
position in metres, quaternion reordered to ``[w, x, y, z]``), and refuses files it cannot read
correctly with a :class:`segdmp.data.DemonstrationError` that names the file, the column, the line
and the problem.

Decisions (stated once, here):

- ``timestamp`` holds wall-clock strings (``2026-01-14 21:12:17.933``, ISO 8601 also with a
  ``T``), epoch stamps in s, ms, us or ns (converted), or plain seconds; the first sample becomes
  t = 0 s and the wall-clock or epoch start is kept in the metadata (``start_time``). Stamps in
  another unit are refused with the unit named (``time_unit="ms"`` reads them); see
  :func:`segdmp.io.stamps_to_seconds`. The file must be UTF-8 text (a gzip, zip or UTF-16 file is
  refused with what it is).
- ``roll``, ``pitch``, ``yaw`` (when present) are **cross-checked** against the quaternion with the
  ROS convention (fixed-axis x-y-z, i.e. ``R = Rz(yaw) Ry(pitch) Rx(roll)``); a row whose two
  orientations differ by more than ``rpy_tolerance_deg`` is an error (``check_rpy=False`` skips
  the check). They are not stored: the quaternion is the orientation.
- ``logging_active`` (when present) **marks gaps**: rows with ``logging_active == 0`` were not part
  of the recording and are dropped, so they become a time gap exactly as when the logger writes
  nothing; the number dropped is kept in the metadata (``logging_inactive_rows``).
- ``gripper_command`` (optional, 0 open / 1 close) becomes the Demonstration's gripper channel.
  Other columns are ignored and listed in the metadata (``ignored_columns``).
- Quaternion signs are made continuous (``q`` and ``-q`` are the same rotation; a logger may flip
  between them), and quaternions whose norm is within ``quaternion_tolerance`` of 1 are normalised
  with a :class:`PoseLogWarning` that says how many and by how much.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from segdmp._units import MAX_POSITION_M, check_position_metres
from segdmp.data import Demonstration, DemonstrationError
from segdmp.io._text import numeric_column, read_csv_table, stamps_to_seconds

__all__ = [
    "read_pose_log",
    "write_pose_log",
    "PoseLogWarning",
    "POSE_LOG_COLUMNS",
    "MAX_POSITION_M",
    "unit_continuous_quaternions",
]

POSE_LOG_COLUMNS = ("timestamp", "x", "y", "z", "qx", "qy", "qz", "qw")
"""The columns every pose log must have."""

_OPTIONAL_COLUMNS = ("roll", "pitch", "yaw", "logging_active", "gripper_command")


class PoseLogWarning(UserWarning):
    """A pose log was read, but something in it was corrected (and the message says what)."""


def read_pose_log(
    path: str | os.PathLike,
    *,
    check_rpy: bool = True,
    rpy_tolerance_deg: float = 1.0,
    quaternion_tolerance: float = 1e-2,
    time_unit: str = "auto",
) -> Demonstration:
    """Read a CSV pose log into a Demonstration (time from 0 s, metres, ``[w, x, y, z]``).

    Parameters
    ----------
    path : path-like
        The CSV file. It needs the columns :data:`POSE_LOG_COLUMNS`; ``roll``, ``pitch``, ``yaw``,
        ``logging_active`` and ``gripper_command`` are used when present (see the module
        docstring), other columns are ignored.
    check_rpy : bool
        Cross-check ``roll``/``pitch``/``yaw`` against the quaternion when both are present.
    rpy_tolerance_deg : float
        Largest rotation angle, degrees, between the two orientations of a row.
    quaternion_tolerance : float
        Quaternions with ``|norm - 1| <= quaternion_tolerance`` are normalised (with a warning);
        larger deviations are an error (the file is not holding unit quaternions).
    time_unit : {"auto", "s", "ms", "us", "ns"}
        Unit of numeric stamps (``"auto"``: epoch stamps are recognised, others are seconds).

    Returns
    -------
    Demonstration
        ``t_s``, ``position_m``, ``quaternion_wxyz`` (and ``gripper_command`` if logged);
        ``metadata`` records the format, the start time and every correction made.

    Raises
    ------
    DemonstrationError
        Missing file or column, a file that is not UTF-8 text, a non-numeric or empty cell,
        NaN, unsorted or repeated timestamps, stamps whose time scale no demonstration has,
        positions that look like millimetres, quaternions far from unit norm, or an RPY that
        disagrees with the quaternion. The message names the file, column and line (line 1 is
        the header).
    """
    path = Path(path)
    where = str(path)
    table, lines = read_csv_table(path, "pose log")
    missing = [c for c in POSE_LOG_COLUMNS if c not in table.columns]
    if missing:
        raise DemonstrationError(
            f"{where}: missing column(s) {missing}; a pose log needs {list(POSE_LOG_COLUMNS)} "
            f"(found {list(table.columns)})"
        )
    metadata: dict = {"format": "pose_log_csv", "source_file": path.name}

    if "logging_active" in table.columns:
        active = numeric_column(table, "logging_active", lines, where)
        if not np.all(np.isin(active, (0.0, 1.0))):
            k = int(np.flatnonzero(~np.isin(active, (0.0, 1.0)))[0])
            raise DemonstrationError(
                f"{where}: column 'logging_active', line {lines[k]}: {float(active[k])!r} "
                "is not 0 or 1"
            )
        keep = active == 1.0
        metadata["logging_inactive_rows"] = int(np.count_nonzero(~keep))
        table, lines = table[keep].reset_index(drop=True), lines[keep]
    if len(table) < 2:
        raise DemonstrationError(f"{where}: needs at least 2 logged rows, found {len(table)}")

    t_s, timestamp_kind, start_time = stamps_to_seconds(table["timestamp"], lines, where, time_unit)
    metadata["timestamp_kind"] = timestamp_kind
    if start_time is not None:
        metadata["start_time"] = start_time

    position_m = np.column_stack([numeric_column(table, c, lines, where) for c in "xyz"])
    k = int(np.argmax(np.max(np.abs(position_m), axis=1)))
    check_position_metres(
        position_m, f"{where}: columns 'x', 'y', 'z', line {lines[k]}", DemonstrationError
    )

    quat_xyzw = np.column_stack(
        [numeric_column(table, c, lines, where) for c in POSE_LOG_COLUMNS[4:]]
    )
    quaternion_wxyz = quat_xyzw[:, [3, 0, 1, 2]]
    quaternion_wxyz, corrections = unit_continuous_quaternions(
        quaternion_wxyz, lines, where, quaternion_tolerance
    )
    metadata.update(corrections)

    if all(c in table.columns for c in ("roll", "pitch", "yaw")):
        if check_rpy:
            rpy = np.column_stack(
                [numeric_column(table, c, lines, where) for c in ("roll", "pitch", "yaw")]
            )
            _check_rpy(rpy, quaternion_wxyz, lines, where, rpy_tolerance_deg)
        metadata["rpy"] = "cross-checked" if check_rpy else "ignored"

    gripper = None
    if "gripper_command" in table.columns:
        values = numeric_column(table, "gripper_command", lines, where)
        bad = ~np.isin(values, (0.0, 1.0))
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise DemonstrationError(
                f"{where}: column 'gripper_command', line {lines[k]}: {float(values[k])!r} is not "
                "0 (open) or 1 (close)"
            )
        gripper = values.astype(np.int8)

    used = set(POSE_LOG_COLUMNS) | set(_OPTIONAL_COLUMNS)
    ignored = [c for c in table.columns if c not in used]
    if ignored:
        metadata["ignored_columns"] = ignored
    return Demonstration(
        t_s=t_s,
        position_m=position_m,
        quaternion_wxyz=quaternion_wxyz,
        gripper_command=gripper,
        metadata=metadata,
        source=where,
    )


def write_pose_log(
    path: str | os.PathLike, demo: Demonstration, *, start_time: str | None = None
) -> Path:
    """Write ``demo`` as a CSV pose log in the format :func:`read_pose_log` reads (atomically).

    Columns: ``timestamp, x, y, z, qx, qy, qz, qw, roll, pitch, yaw, logging_active`` and, when
    the demonstration has one, ``gripper_command``. Floats are written with full precision, so
    reading the file back gives the same positions and quaternions (up to the sign continuity
    and normalisation :func:`read_pose_log` applies).

    Parameters
    ----------
    path : path-like
        Target ``.csv`` file.
    demo : Demonstration
        Only time, pose and the gripper command are written.
    start_time : str, optional
        A wall-clock start such as ``"2026-01-14 21:12:17.933"``: timestamps are then written as
        wall-clock strings with millisecond resolution (as a ROS logger does); otherwise as
        seconds from the first sample.
    """
    import pandas as pd
    from scipy.spatial.transform import Rotation

    from segdmp._atomic import atomic_write_text

    path = Path(path)
    t = demo.t_s - demo.t_s[0]
    if start_time is None:
        stamps = [repr(float(v)) for v in t]
    else:
        start = pd.Timestamp(start_time)
        ms = np.round(t * 1000.0).astype(np.int64)
        if np.any(np.diff(ms) <= 0):
            raise DemonstrationError(
                f"{path}: samples closer than 1 ms cannot be written as millisecond wall-clock "
                "timestamps; write seconds (start_time=None)"
            )
        stamps = [
            (start + pd.Timedelta(milliseconds=int(v))).strftime("%Y-%m-%d %H:%M:%S.%f")[:-3]
            for v in ms
        ]
    q = demo.quaternion_wxyz
    rpy = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_euler("xyz")
    columns = {"timestamp": stamps}
    for k, name in enumerate("xyz"):
        columns[name] = demo.position_m[:, k]
    for k, name in zip((1, 2, 3, 0), ("qx", "qy", "qz", "qw"), strict=True):
        columns[name] = q[:, k]
    for k, name in enumerate(("roll", "pitch", "yaw")):
        columns[name] = rpy[:, k]
    columns["logging_active"] = np.ones(demo.n_samples, dtype=np.int64)
    if demo.gripper_command is not None:
        columns["gripper_command"] = demo.gripper_command.astype(np.int64)
    atomic_write_text(path, pd.DataFrame(columns).to_csv(index=False))
    return path


def unit_continuous_quaternions(
    quat: np.ndarray, lines: np.ndarray, where: str, tolerance: float
) -> tuple[np.ndarray, dict]:
    """Normalise near-unit ``[w, x, y, z]`` rows (refusing far ones); make their signs continuous.

    Returns the quaternions and the corrections made (for the metadata); warns with a
    :class:`PoseLogWarning` when any was normalised.
    """
    norm = np.linalg.norm(quat, axis=1)
    deviation = np.abs(norm - 1.0)
    if np.any(deviation > tolerance):
        k = int(np.flatnonzero(deviation > tolerance)[0])
        raise DemonstrationError(
            f"{where}: columns 'qx', 'qy', 'qz', 'qw', line {lines[k]}: quaternion norm "
            f"{norm[k]:.6f} is far from 1 (tolerance {tolerance:g}); the columns may be swapped "
            "or not a quaternion"
        )
    corrections: dict = {}
    needs = deviation > 1e-9
    if np.any(needs):
        k = int(np.argmax(deviation))
        warnings.warn(
            f"{where}: normalised {int(np.count_nonzero(needs))} quaternion(s) to unit norm "
            f"(largest deviation {deviation[k]:.2e} at line {lines[k]})",
            PoseLogWarning,
            stacklevel=3,
        )
        corrections["quaternions_normalised"] = int(np.count_nonzero(needs))
    from segdmp.quaternion import make_continuous

    quat = quat / norm[:, None]
    # q and -q are one rotation: a logger may flip between them
    flips = int(np.count_nonzero(np.einsum("ij,ij->i", quat[1:], quat[:-1]) < 0.0))
    if flips:
        corrections["quaternion_sign_flips_removed"] = flips
    return make_continuous(quat), corrections


def _check_rpy(
    rpy: np.ndarray, quat_wxyz: np.ndarray, lines: np.ndarray, where: str, tolerance_deg: float
) -> None:
    """Refuse rows whose roll/pitch/yaw and quaternion describe different rotations."""
    from scipy.spatial.transform import Rotation

    from_rpy = Rotation.from_euler("xyz", rpy)  # extrinsic x-y-z: ROS's RPY convention
    from_quat = Rotation.from_quat(quat_wxyz[:, [1, 2, 3, 0]])
    angle_deg = np.degrees((from_rpy.inv() * from_quat).magnitude())
    if np.any(angle_deg > tolerance_deg):
        k = int(np.argmax(angle_deg > tolerance_deg))
        raise DemonstrationError(
            f"{where}: columns 'roll', 'pitch', 'yaw', line {lines[k]}: the RPY angles differ "
            f"from the quaternion by {angle_deg[k]:.2f} deg (tolerance {tolerance_deg:g} deg; "
            "ROS convention R = Rz(yaw) Ry(pitch) Rx(roll)); pass check_rpy=False to ignore them"
        )
