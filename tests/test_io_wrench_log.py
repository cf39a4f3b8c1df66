"""Force/torque recordings of a real robot: units, frames, rates, files that cannot be used."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest

from segdmp.data import DemonstrationError
from segdmp.io import (
    MIN_DURATION_S,
    UR_RTDE_COLUMNS,
    WrenchLog,
    read_wrench_log,
    resample_uniform,
)
from segdmp.quaternion import conjugate, exp, rotate


def _signals(t: np.ndarray) -> dict[str, np.ndarray]:
    """Smooth (below 5 Hz) tool-frame wrench, base-frame pose and velocity of a 20 s recording."""
    w = 2 * np.pi
    force = np.column_stack(
        [
            3 * np.sin(w * 0.5 * t),
            2 * np.cos(w * 0.3 * t) + 0.5 * np.sin(w * 4 * t),
            -8 + 4 * np.sin(w * 2 * t),
        ]
    )
    torque = 0.1 * force[:, [1, 2, 0]]
    position = np.column_stack(
        [0.4 + 0.05 * np.sin(w * 0.2 * t), 0.1 * np.cos(w * 0.1 * t), 0.2 - 0.005 * t]
    )
    velocity = np.column_stack(
        [0.05 * w * 0.2 * np.cos(w * 0.2 * t), -0.1 * w * 0.1 * np.sin(w * 0.1 * t), -0.005 + 0 * t]
    )
    rotation_vector = np.column_stack(
        [0.3 * np.sin(w * 0.1 * t), 0.2 + 0 * t, 0.5 * t / t[-1] + 1.0]
    )
    return {
        "force": force,
        "torque": torque,
        "position": position,
        "velocity": velocity,
        "quaternion": exp(rotation_vector),
        "rotation_vector": rotation_vector,
    }


def _write(path: Path, columns: dict[str, np.ndarray], delimiter: str = ",") -> Path:
    names = list(columns)
    table = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    lines = [delimiter.join(names)] + [delimiter.join(repr(float(v)) for v in row) for row in table]
    path.write_text("\n".join(lines) + "\n")
    return path


def _log(path: Path, rate_hz: float = 125.0, duration_s: float = 20.0, **options) -> Path:
    """A recording with the default header convention; options rename, rescale or drop columns."""
    t = np.arange(0, duration_s + 1e-9, 1 / rate_hz)
    s = _signals(t)
    cols = {"t": t}
    for k, axis in enumerate("xyz"):
        cols[f"f{axis}"] = s["force"][:, k]
        cols[f"t{axis}"] = s["torque"][:, k]
    for k, axis in enumerate("xyz"):
        cols[axis] = s["position"][:, k]
    for k, name in enumerate(("qw", "qx", "qy", "qz")):
        cols[name] = s["quaternion"][:, k]
    for k, axis in enumerate("xyz"):
        cols[f"v{axis}"] = s["velocity"][:, k]
    for name in options.get("drop", ()):
        cols.pop(name)
    for old, (new, factor) in options.get("rename", {}).items():
        cols[new] = cols.pop(old) * factor
    return _write(path, cols)


# -- a clean recording ---------------------------------------------------------------------------


def test_a_tool_frame_log_at_125_hz_is_read_as_it_is(tmp_path):
    log = read_wrench_log(_log(tmp_path / "a.csv"))
    assert isinstance(log, WrenchLog)
    t = np.arange(0, 20 + 1e-9, 1 / 125)
    s = _signals(t)
    assert log.n_samples == len(t) and log.t_s[1] == pytest.approx(1 / 125)
    np.testing.assert_allclose(log.force_N, s["force"], atol=1e-12)
    np.testing.assert_allclose(log.linear_velocity_mps, s["velocity"], atol=1e-12)
    assert log.metadata["velocity"] == "logged (base frame)"
    assert log.cnn_signals().shape == (len(t), 9)
    demo = log.demonstration()
    np.testing.assert_allclose(demo.quaternion_wxyz, s["quaternion"], atol=1e-9)
    assert demo.source == log.source


def test_units_by_name_and_by_argument(tmp_path):
    reference = read_wrench_log(_log(tmp_path / "si.csv"))
    rename = {
        "fx": ("fx_kN", 1e-3),
        "fy": ("fy_kN", 1e-3),
        "fz": ("fz_kN", 1e-3),
        "tx": ("Mx [Nmm]", 1e3),
        "ty": ("My [Nmm]", 1e3),
        "tz": ("Mz [Nmm]", 1e3),
        "x": ("x_mm", 1e3),
        "y": ("y_mm", 1e3),
        "z": ("z_mm", 1e3),
        "vx": ("vx (mm/s)", 1e3),
        "vy": ("vy (mm/s)", 1e3),
        "vz": ("vz (mm/s)", 1e3),
        "t": ("t_ms", 1e3),
    }
    named = read_wrench_log(_log(tmp_path / "named.csv", rename=rename))
    for field in ("force_N", "torque_Nm", "position_m", "linear_velocity_mps"):
        np.testing.assert_allclose(getattr(named, field), getattr(reference, field), atol=1e-9)
    assert named.metadata["force_unit"] == "kn"
    plain = {k: (k, f) for k, (_, f) in rename.items() if k.startswith("f")}
    given = read_wrench_log(_log(tmp_path / "given.csv", rename=plain), units={"force": "kN"})
    np.testing.assert_allclose(given.force_N, reference.force_N, atol=1e-9)
    with pytest.raises(DemonstrationError, match="named in 'kn' but units gives 'n'"):
        read_wrench_log(tmp_path / "named.csv", units={"force": "N"})
    with pytest.raises(ValueError, match="not a force unit"):
        read_wrench_log(tmp_path / "si.csv", units={"force": "lbf"})
    with pytest.raises(ValueError, match="unknown quantity"):
        read_wrench_log(tmp_path / "si.csv", units={"mass": "kg"})


@pytest.mark.parametrize(
    ("rename", "pattern"),
    [
        ({"x": ("x", 1e3), "y": ("y", 1e3), "z": ("z", 1e3)}, "is it in mm"),
        ({"vx": ("vx", 1e3), "vy": ("vy", 1e3), "vz": ("vz", 1e3)}, "is it in mm/s"),
        ({"fx": ("fx", 1e-3), "fy": ("fy", 1e-3), "fz": ("fz", 1e-3)}, "is it in kN"),
        ({"fx": ("fx", 1e3), "fy": ("fy", 1e3), "fz": ("fz", 1e3)}, "mN, or not a force"),
        ({"tx": ("tx", 1e4), "ty": ("ty", 1e4), "tz": ("tz", 1e4)}, "N mm"),
    ],
    ids=["mm", "mm/s", "kN", "mN", "Nmm"],
)
def test_values_that_contradict_si_units_are_refused(tmp_path, rename, pattern):
    with pytest.raises(DemonstrationError, match=pattern):
        read_wrench_log(_log(tmp_path / "u.csv", rename=rename))


def test_epoch_nanosecond_stamps_are_converted(tmp_path):
    path = _log(tmp_path / "a.csv")
    lines = path.read_text().splitlines()
    start = 1_768_425_137_933_000_000
    body = [
        ",".join([str(start + k * 8_000_000), *row.split(",")[1:]])
        for k, row in enumerate(lines[1:])
    ]
    path.write_text("\n".join([lines[0].replace("t,", "timestamp,", 1), *body]) + "\n")
    log = read_wrench_log(path)
    assert log.metadata["timestamp_kind"] == "epoch_ns"
    assert log.duration_s == pytest.approx(20.0)


# -- frames --------------------------------------------------------------------------------------


def test_a_base_frame_wrench_with_a_rotating_pose_equals_the_tool_frame_one(tmp_path):
    t = np.arange(0, 20 + 1e-9, 1 / 125)
    s = _signals(t)
    tool = read_wrench_log(_log(tmp_path / "tool.csv"))
    force_base, torque_base = (
        rotate(s["quaternion"], s["force"]),
        rotate(s["quaternion"], s["torque"]),
    )
    assert np.max(np.abs(force_base - s["force"])) > 1.0  # the rotation matters
    path = _log(tmp_path / "base.csv")
    text = path.read_text().splitlines()
    header = text[0].split(",")
    table = np.array([[float(v) for v in row.split(",")] for row in text[1:]])
    for k, axis in enumerate("xyz"):
        table[:, header.index(f"f{axis}")] = force_base[:, k]
        table[:, header.index(f"t{axis}")] = torque_base[:, k]
    _write(path, {name: table[:, i] for i, name in enumerate(header)})
    base = read_wrench_log(path, wrench_frame="base")
    np.testing.assert_allclose(base.force_N, tool.force_N, atol=1e-9)
    np.testing.assert_allclose(base.torque_Nm, tool.torque_Nm, atol=1e-9)
    with pytest.raises(DemonstrationError, match="needs the TCP orientation"):
        read_wrench_log(
            _log(tmp_path / "noq.csv", drop=("qw", "qx", "qy", "qz")), wrench_frame="base"
        )


def test_a_tool_frame_velocity_is_turned_into_the_base_frame(tmp_path):
    t = np.arange(0, 20 + 1e-9, 1 / 125)
    s = _signals(t)
    path = _log(tmp_path / "v.csv")
    text = path.read_text().splitlines()
    header = text[0].split(",")
    table = np.array([[float(v) for v in row.split(",")] for row in text[1:]])
    v_tool = rotate(conjugate(s["quaternion"]), s["velocity"])
    for k, axis in enumerate("xyz"):
        table[:, header.index(f"v{axis}")] = v_tool[:, k]
    _write(path, {name: table[:, i] for i, name in enumerate(header)})
    log = read_wrench_log(path, velocity_frame="tool")
    np.testing.assert_allclose(log.linear_velocity_mps, s["velocity"], atol=1e-9)


def test_velocity_is_the_derivative_of_the_position_when_not_logged(tmp_path):
    log = read_wrench_log(_log(tmp_path / "p.csv", drop=("vx", "vy", "vz")))
    s = _signals(log.t_s)
    assert log.metadata["velocity"] == "derivative of the position"
    np.testing.assert_allclose(log.linear_velocity_mps[1:-1], s["velocity"][1:-1], atol=2e-5)
    bare = read_wrench_log(
        _log(tmp_path / "w.csv", drop=("vx", "vy", "vz", "x", "y", "z", "qw", "qx", "qy", "qz"))
    )
    with pytest.raises(DemonstrationError, match="needs the TCP velocity"):
        bare.cnn_signals()
    with pytest.raises(DemonstrationError, match="needs the TCP pose"):
        bare.demonstration()


def test_a_ur_rtde_recording_with_rotation_vectors_in_the_base_frame(tmp_path):
    t = np.arange(0, 20 + 1e-9, 1 / 500)
    s = _signals(t)
    cols = {"timestamp": 1000.0 + t}
    pose = np.hstack([s["position"], s["rotation_vector"]])
    for k in range(6):
        cols[f"actual_TCP_pose_{k}"] = pose[:, k]
    for k in range(3):
        cols[f"actual_TCP_speed_{k}"] = s["velocity"][:, k]
    for k in range(3, 6):
        cols[f"actual_TCP_speed_{k}"] = 0 * t
    wrench = np.hstack([rotate(s["quaternion"], s["force"]), rotate(s["quaternion"], s["torque"])])
    for k in range(6):
        cols[f"actual_TCP_force_{k}"] = wrench[:, k]
    path = _write(tmp_path / "robot_data.csv", cols, delimiter=" ")
    log = read_wrench_log(path, columns="ur-rtde", wrench_frame="base")
    assert log.metadata["orientation"] == "rotation_vector"
    assert log.metadata["resampling"]["down"] == 4
    expected = _signals(log.t_s)
    inner = slice(125, -125)
    np.testing.assert_allclose(log.force_N[inner], expected["force"][inner], atol=2e-3)
    assert set(UR_RTDE_COLUMNS) >= {"fx", "tz", "rx", "vx", "t"}
    assert log.metadata["ignored_columns"] == [f"actual_TCP_speed_{k}" for k in range(3, 6)]


# -- rates ---------------------------------------------------------------------------------------


def test_a_500_hz_and_a_50_hz_log_give_the_same_125_hz_signal(tmp_path):
    fast = read_wrench_log(_log(tmp_path / "fast.csv", rate_hz=500.0))
    slow = read_wrench_log(_log(tmp_path / "slow.csv", rate_hz=50.0))
    assert fast.metadata["resampling"]["up"] == 1 and fast.metadata["resampling"]["down"] == 4
    assert slow.metadata["resampling"]["up"] == 5 and slow.metadata["resampling"]["down"] == 2
    n = min(fast.n_samples, slow.n_samples)
    inner = slice(125, n - 125)  # a second from each end, where the filters see the padding
    expected = _signals(fast.t_s[:n])
    for log in (fast, slow):
        np.testing.assert_allclose(log.force_N[inner], expected["force"][inner], atol=2e-3)
        np.testing.assert_allclose(log.torque_Nm[inner], expected["torque"][inner], atol=2e-4)
    np.testing.assert_allclose(fast.force_N[inner], slow.force_N[inner], atol=2e-3)
    # over the whole record, edges included, the two agree to a few per cent of the signal
    assert np.max(np.abs(fast.force_N[:n] - slow.force_N[:n])) < 0.3


def test_decimation_filters_what_125_hz_cannot_hold():
    t = np.arange(0, 10, 1 / 1000)
    tone = np.sin(2 * np.pi * 100 * t)  # 100 Hz: above the 62.5 Hz Nyquist of 125 Hz
    t_out, out, info = resample_uniform(t, tone[:, None], 125.0)
    assert info["down"] == 8
    # taking every 8th sample would alias it to 25 Hz at full amplitude; the filter removes it
    assert np.max(np.abs(tone[::8][100:-100])) > 0.9
    assert np.max(np.abs(out[100:-100, 0])) < 0.01
    assert t_out[1] == pytest.approx(1 / 125)


def test_irregular_stamps_are_interpolated(tmp_path):
    rng = np.random.default_rng(0)
    t = np.cumsum(rng.uniform(0.003, 0.005, 5000))
    t = t[t < 18.0]
    path = _log(tmp_path / "jitter.csv")
    s = _signals(t)
    cols = {"t": t}
    for k, axis in enumerate("xyz"):
        cols[f"f{axis}"] = s["force"][:, k]
        cols[f"t{axis}"] = s["torque"][:, k]
        cols[f"v{axis}"] = s["velocity"][:, k]
    log = read_wrench_log(_write(path, cols))
    expected = _signals(log.t_s + t[0])  # the first stamp is t = 0 s
    np.testing.assert_allclose(log.force_N[125:-125], expected["force"][125:-125], atol=5e-3)


# -- recordings that cannot be used --------------------------------------------------------------


def _edit_rows(path: Path, edit) -> Path:
    lines = path.read_text().splitlines()
    lines[1:] = edit(lines[1:])
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize(
    ("make", "pattern"),
    [
        (lambda p: _log(p, duration_s=5.0), r"lasts 5 s, shorter than the detector's 8 s window"),
        (lambda p: _log(p, rate_hz=8.0), r"8 Hz .* at least 10 Hz"),
        (lambda p: _log(p, drop=("fx", "fy", "fz")), r"no force columns"),
        (lambda p: _log(p, drop=("tz",)), r"torque columns \['tx', 'ty'\] without \['tz'\]"),
        (lambda p: _log(p, drop=("t",)), "no time column"),
        (lambda p: _log(p, drop=("qw",)), r"quaternion columns .* without \['qw'\]"),
        (
            lambda p: _edit_rows(_log(p), lambda r: r[:10] + [r[11], r[10]] + r[12:]),
            r"lines 12 and 13: unsorted",
        ),
        (
            lambda p: _edit_rows(_log(p), lambda r: r[:10] + [r[9]] + r[11:]),
            r"lines 11 and 12: repeated",
        ),
        (lambda p: _edit_rows(_log(p), lambda r: r[:100] + r[200:]), r"0.808 s gap .* lines 101"),
        (
            lambda p: p.write_bytes(gzip.compress(_log(p).read_bytes())) and p,
            "gzip-compressed",
        ),
        (
            lambda p: p.write_bytes(_log(p).read_text().encode("utf-16")) and p,
            "UTF-16",
        ),
        (lambda p: _edit_rows(_log(p), lambda r: r[:5] + ["1,2,3"] + r[6:]), "line 7 has 3 fields"),
        (
            lambda p: _edit_rows(_log(p), lambda r: r[:5] + [r[5].replace(",", ",x", 1)] + r[6:]),
            r"line 7: 'x",
        ),
    ],
    ids=[
        "short",
        "slow",
        "no-wrench",
        "partial",
        "no-time",
        "no-qw",
        "unsorted",
        "duplicate",
        "gap",
        "gzip",
        "utf16",
        "ragged",
        "cell",
    ],
)
def test_recordings_that_cannot_be_used_say_why(tmp_path, make, pattern):
    path = make(tmp_path / "bad.csv")
    with pytest.raises(DemonstrationError, match=pattern) as info:
        read_wrench_log(path)
    assert str(path) in str(info.value)


def test_arguments_are_checked(tmp_path):
    path = _log(tmp_path / "a.csv")
    with pytest.raises(ValueError, match="wrench_frame"):
        read_wrench_log(path, wrench_frame="world")
    with pytest.raises(ValueError, match="unknown signal"):
        read_wrench_log(path, columns={"force_x": "fx"})
    with pytest.raises(DemonstrationError, match="'Fx' .* is not in the header"):
        read_wrench_log(path, columns={"fx": "Fx"})
    with pytest.raises(ValueError, match="only preset"):
        read_wrench_log(path, columns="franka")
    assert MIN_DURATION_S == pytest.approx(1000 / 125)


def test_gripper_is_held_not_filtered(tmp_path):
    t = np.arange(0, 12 + 1e-9, 1 / 500)
    s = _signals(t)
    cols = {"t": t, "gripper": (t > 6.001).astype(float)}
    for k, axis in enumerate("xyz"):
        cols[f"f{axis}"] = s["force"][:, k]
        cols[f"t{axis}"] = s["torque"][:, k]
        cols[f"v{axis}"] = s["velocity"][:, k]
    log = read_wrench_log(_write(tmp_path / "g.csv", cols))
    assert set(np.unique(log.gripper_command)) == {0, 1}
    assert log.t_s[np.argmax(log.gripper_command)] == pytest.approx(6.008, abs=1e-9)
