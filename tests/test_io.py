"""Pose-log import: the ROS logger's CSV format, and every way a file can be wrong."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from segdmp.data import Demonstration, DemonstrationError
from segdmp.io import PoseLogWarning, read_pose_log, write_pose_log

# The header of the course report's logger, with columns the kit ignores.
HEADER = (
    "timestamp,x,y,z,qx,qy,qz,qw,roll,pitch,yaw,gripper_cmd_0to1,gripper_activated,"
    "gripper_last_action,logging_active"
)


def _rows(n: int = 6, start_ms: int = 933, step_ms: int = 50) -> list[list[str]]:
    """Rows in the logger's format: wall-clock stamps, metres, xyzw quaternion, RPY."""
    rows = []
    for k in range(n):
        ms = start_ms + k * step_ms
        stamp = f"2026-01-14 21:12:{17 + ms // 1000:02d}.{ms % 1000:03d}"
        rot = Rotation.from_euler("xyz", [2.9 + 0.01 * k, 0.06, 2.93])
        qx, qy, qz, qw = rot.as_quat()
        roll, pitch, yaw = rot.as_euler("xyz")
        pos = [0.28 + 0.001 * k, 0.90 - 0.008 * k, 0.15 - 0.008 * k]
        rows.append(
            [stamp, *(repr(float(v)) for v in (*pos, qx, qy, qz, qw, roll, pitch, yaw))]
            + ["1.0", "0", "init", "1"]
        )
    return rows


def _write(path: Path, rows: list[list[str]], header: str = HEADER) -> Path:
    path.write_text(header + "\n" + "\n".join(",".join(r) for r in rows) + "\n")
    return path


def test_reads_the_ros_logger_format(tmp_path):
    rows = _rows()
    demo = read_pose_log(_write(tmp_path / "demo1.csv", rows))
    assert isinstance(demo, Demonstration)
    np.testing.assert_allclose(demo.t_s, np.arange(6) * 0.05, atol=1e-12)
    assert demo.t_s[0] == 0.0
    np.testing.assert_array_equal(demo.position_m[:, 0], [float(r[1]) for r in rows])
    qx, qy, qz, qw = (float(v) for v in rows[0][4:8])
    np.testing.assert_allclose(demo.quaternion_wxyz[0], [qw, qx, qy, qz], atol=1e-15)
    assert demo.metadata["timestamp_kind"] == "wall_clock"
    assert demo.metadata["start_time"] == "2026-01-14 21:12:17.933"
    assert demo.metadata["rpy"] == "cross-checked"
    assert demo.metadata["ignored_columns"] == [
        "gripper_cmd_0to1",
        "gripper_activated",
        "gripper_last_action",
    ]
    assert demo.gripper_command is None
    assert "demo1.csv" in demo.source


def test_timestamps_in_seconds_and_minimal_columns(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text(
        "timestamp,x,y,z,qx,qy,qz,qw\n"
        "100.0,0.1,0.2,0.3,0,0,0,1\n"
        "100.25,0.1,0.2,0.31,0,0,0,1\n"
        "101.5,0.1,0.2,0.32,0,0,0,1\n"
    )
    demo = read_pose_log(path)
    np.testing.assert_allclose(demo.t_s, [0.0, 0.25, 1.5])
    np.testing.assert_array_equal(demo.quaternion_wxyz[0], [1, 0, 0, 0])
    assert demo.metadata["timestamp_kind"] == "seconds"
    assert "rpy" not in demo.metadata


def test_logging_inactive_rows_become_a_gap(tmp_path):
    rows = _rows(8)
    for k in (3, 4, 5):
        rows[k][-1] = "0"
    demo = read_pose_log(_write(tmp_path / "gap.csv", rows))
    assert demo.n_samples == 5
    assert demo.metadata["logging_inactive_rows"] == 3
    assert np.diff(demo.t_s).max() == pytest.approx(0.2)


def test_gripper_command_column_is_read(tmp_path):
    path = tmp_path / "g.csv"
    path.write_text(
        "timestamp,x,y,z,qx,qy,qz,qw,gripper_command\n"
        "0.0,0.1,0.2,0.3,0,0,0,1,0\n0.1,0.1,0.2,0.3,0,0,0,1,1\n0.2,0.1,0.2,0.3,0,0,0,1,1\n"
    )
    np.testing.assert_array_equal(read_pose_log(path).gripper_command, [0, 1, 1])
    path.write_text(path.read_text().replace(",1,1\n0.2", ",1,0.5\n0.2"))
    with pytest.raises(DemonstrationError, match=r"'gripper_command', line 3"):
        read_pose_log(path)


def test_sign_flips_are_made_continuous(tmp_path):
    rows = _rows()
    for k in (2, 3):
        rows[k][4:8] = [repr(-float(v)) for v in rows[k][4:8]]
    demo = read_pose_log(_write(tmp_path / "flip.csv", rows))
    dots = np.einsum("ij,ij->i", demo.quaternion_wxyz[1:], demo.quaternion_wxyz[:-1])
    assert np.all(dots > 0)
    assert demo.metadata["quaternion_sign_flips_removed"] == 2


def test_small_norm_deviation_is_normalised_with_a_warning(tmp_path):
    rows = _rows()
    rows[2][4:8] = [repr(float(v) * 1.003) for v in rows[2][4:8]]
    with pytest.warns(PoseLogWarning, match=r"normalised 1 quaternion.*line 4"):
        demo = read_pose_log(_write(tmp_path / "n.csv", rows))
    np.testing.assert_allclose(np.linalg.norm(demo.quaternion_wxyz, axis=1), 1.0, atol=1e-12)
    assert demo.metadata["quaternions_normalised"] == 1


def test_exact_file_reads_without_warning(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_pose_log(_write(tmp_path / "ok.csv", _rows()))


@pytest.mark.parametrize(
    ("edit", "pattern"),
    [
        (
            lambda r: r.__setitem__(2, r[2][:1] + ["0.3a"] + r[2][2:]),
            r"column 'x', line 4: '0.3a' is not a number",
        ),
        (
            lambda r: r.__setitem__(1, r[1][:3] + ["nan"] + r[1][4:]),
            r"column 'z', line 3: 'nan' \(NaN",
        ),
        (
            lambda r: r.__setitem__(3, r[3][:5] + [""] + r[3][6:]),
            r"column 'qy', line 5: empty cell",
        ),
        (lambda r: r.__setitem__(2, [r[1][0]] + r[2][1:]), r"'timestamp', lines 3 and 4: repeated"),
        (lambda r: r.__setitem__(3, [r[1][0]] + r[3][1:]), r"lines 4 and 5: unsorted"),
        (lambda r: r.__setitem__(2, ["yesterday"] + r[2][1:]), r"'timestamp', line 4: 'yesterday'"),
        (
            lambda r: r.__setitem__(4, r[4][:4] + ["0.5", "0.5", "0.5", "0.1"] + r[4][8:]),
            r"line 6: quaternion norm 0\.87",
        ),
        (
            lambda r: r.__setitem__(1, r[1][:8] + ["0.0", "0.0", "0.0"] + r[1][11:]),
            r"'roll', 'pitch', 'yaw', line 3: .* differ",
        ),
        (
            lambda r: r.__setitem__(0, r[0][:14] + ["2"]),
            r"'logging_active', line 2: 2.0 is not 0 or 1",
        ),
    ],
    ids=[
        "non-numeric",
        "nan",
        "empty",
        "repeated",
        "unsorted",
        "bad-time",
        "quat-norm",
        "rpy",
        "active",
    ],
)
def test_bad_cells_name_file_column_and_line(tmp_path, edit, pattern):
    rows = _rows()
    edit(rows)
    path = _write(tmp_path / "bad.csv", rows)
    with pytest.raises(DemonstrationError, match=pattern) as info:
        read_pose_log(path)
    assert str(path) in str(info.value)


def test_rpy_check_can_be_switched_off(tmp_path):
    rows = _rows()
    rows[1][8:11] = ["0.0", "0.0", "0.0"]
    demo = read_pose_log(_write(tmp_path / "rpy.csv", rows), check_rpy=False)
    assert demo.metadata["rpy"] == "ignored"


def test_short_rows_are_reported(tmp_path):
    rows = _rows()
    rows[3] = rows[3][:6]
    with pytest.raises(DemonstrationError, match=r"line 5 has 6 fields, the header has 15"):
        read_pose_log(_write(tmp_path / "short.csv", rows))


def test_missing_columns_are_listed(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("timestamp,x,y,qx,qy,qz,qw\n0,1,2,0,0,0,1\n1,1,2,0,0,0,1\n")
    with pytest.raises(DemonstrationError, match=r"missing column\(s\) \['z'\]"):
        read_pose_log(path)


def test_millimetres_are_refused(tmp_path):
    rows = _rows()
    for r in rows:
        r[1:4] = [repr(float(v) * 1000) for v in r[1:4]]
    with pytest.raises(DemonstrationError, match="millimetres"):
        read_pose_log(_write(tmp_path / "mm.csv", rows))


@pytest.mark.parametrize(
    ("text", "pattern"),
    [("", "empty"), ("timestamp,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n", "at least 2")],
)
def test_empty_and_one_row_files(tmp_path, text, pattern):
    path = tmp_path / "e.csv"
    path.write_text(text)
    with pytest.raises(DemonstrationError, match=pattern):
        read_pose_log(path)


def test_missing_file(tmp_path):
    with pytest.raises(DemonstrationError, match="no such pose log"):
        read_pose_log(tmp_path / "nope.csv")


@pytest.mark.parametrize("start_time", [None, "2026-01-14 21:12:17.933"])
def test_write_then_read_round_trip(tmp_path, start_time):
    rng = np.random.default_rng(1)
    n = 40
    t = np.cumsum(rng.uniform(0.04, 0.06, n)).round(3)
    t[20:] += 2.0  # a logging gap
    rot = Rotation.from_rotvec(rng.normal(scale=0.3, size=(n, 3)))
    q = rot.as_quat()[:, [3, 0, 1, 2]]
    q *= np.where(q[:, :1] < 0, -1, 1)
    demo = Demonstration(
        t_s=t,
        position_m=rng.uniform(-0.5, 0.5, (n, 3)),
        quaternion_wxyz=q,
        gripper_command=(np.arange(n) > 20).astype(np.int8),
    )
    path = write_pose_log(tmp_path / "rt.csv", demo, start_time=start_time)
    back = read_pose_log(path)
    np.testing.assert_allclose(back.t_s, t - t[0], atol=1e-9)
    np.testing.assert_array_equal(back.position_m, demo.position_m)
    dots = np.abs(np.einsum("ij,ij->i", back.quaternion_wxyz, demo.quaternion_wxyz))
    np.testing.assert_allclose(dots, 1.0, atol=1e-12)
    np.testing.assert_array_equal(back.gripper_command, demo.gripper_command)


# -- time stamps and encodings -------------------------------------------------------------------


def _stamped(path: Path, stamps: list[str]) -> Path:
    rows = [f"{s},0.1,0.2,{0.3 + 0.001 * k},0,0,0,1" for k, s in enumerate(stamps)]
    path.write_text("timestamp,x,y,z,qx,qy,qz,qw\n" + "\n".join(rows) + "\n")
    return path


@pytest.mark.parametrize(
    ("scale", "kind"),
    [(1, "epoch_s"), (1_000, "epoch_ms"), (1_000_000, "epoch_us"), (1_000_000_000, "epoch_ns")],
)
def test_epoch_stamps_are_converted(tmp_path, scale, kind):
    # a 12.5 s log at 40 Hz from 2026-01-14 21:12:17 UTC, stamped in s, ms, us or ns
    start_s = 1_768_425_137
    if scale == 1:
        stamps = [f"{start_s + k / 40:.3f}" for k in range(501)]
    else:
        stamps = [str(start_s * scale + k * scale // 40) for k in range(501)]
    demo = read_pose_log(_stamped(tmp_path / "epoch.csv", stamps))
    assert demo.duration_s == pytest.approx(12.5, abs=1e-9)
    assert demo.metadata["timestamp_kind"] == kind
    assert demo.metadata["start_time"] == stamps[0]


def test_float_epoch_milliseconds_are_converted(tmp_path):
    stamps = [f"{1768425137933.0 + 25.0 * k:.1f}" for k in range(501)]
    assert read_pose_log(_stamped(tmp_path / "f.csv", stamps)).duration_s == pytest.approx(12.5)


@pytest.mark.parametrize(
    ("step", "unit"), [(25, "ms"), (25_000, "us"), (25_000_000, "ns")], ids=["ms", "us", "ns"]
)
def test_relative_stamps_in_another_unit_are_refused_with_the_unit_named(tmp_path, step, unit):
    path = _stamped(tmp_path / "rel.csv", [str(k * step) for k in range(501)])
    with pytest.raises(DemonstrationError, match=rf"time_unit='{unit}'") as info:
        read_pose_log(path)
    assert "no demonstration's time scale" in str(info.value)
    demo = read_pose_log(path, time_unit=unit)
    assert demo.duration_s == pytest.approx(12.5)
    assert demo.metadata["timestamp_kind"] != "seconds"


def test_a_day_long_log_is_refused(tmp_path):
    path = _stamped(tmp_path / "long.csv", ["0", "0.5", "100000"])
    with pytest.raises(DemonstrationError, match="at most 24 h"):
        read_pose_log(path)


@pytest.mark.parametrize(
    ("content", "pattern"),
    [
        (lambda text: __import__("gzip").compress(text.encode()), "gzip-compressed"),
        (lambda text: text.encode("utf-16"), "UTF-16"),
        (lambda text: text.encode("utf-16-le"), "UTF-16"),
        (lambda text: text.encode("utf-32"), "UTF-32"),
        (lambda text: b"PK\x03\x04" + bytes(100), "zip archive"),
        (lambda text: text.replace("0.3", "0.3\xe9").encode("latin-1"), r"byte 0xe9 at line 2"),
    ],
    ids=["gzip", "utf16", "utf16-no-bom", "utf32", "zip", "latin1"],
)
def test_files_that_are_not_utf8_text_say_what_they_are(tmp_path, content, pattern):
    text = _stamped(tmp_path / "t.csv", ["0", "0.1", "0.2"]).read_text()
    path = tmp_path / "bad.csv"
    path.write_bytes(content(text))
    with pytest.raises(DemonstrationError, match=pattern) as info:
        read_pose_log(path)
    assert str(path) in str(info.value)


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    path = _stamped(tmp_path / "bom.csv", ["0", "0.1", "0.2"])
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    assert read_pose_log(path).n_samples == 3
