"""``segdmp cnn detect``: the shipped CNN on a demonstration file and on a wrench-log CSV."""

from __future__ import annotations

import json

from test_io_wrench_log import _write

from segdmp._paths import datasets_dir
from segdmp.cli import main
from segdmp.data import Demonstration


def test_detect_command_on_a_recording_and_a_demonstration(tmp_path, capsys):
    demo_path = datasets_dir() / "insertion-v1" / "test" / "00000.npz"
    assert main(["cnn", "detect", str(demo_path), "--json", "--plot", str(tmp_path / "d.png")]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["recording"]["task"] == "square-peg"
    assert len(report["insertions"]) == 1
    found = report["insertions"][0]
    assert 0.95 < found["confidence"] <= 1.0 and found["windows"] >= 3
    assert found["end_s"] > found["start_s"]
    assert (tmp_path / "d.png").read_bytes()[:4] == b"\x89PNG"

    demo = Demonstration.load(demo_path)
    t = demo.t_s - demo.t_s[0]
    cols = {"time_ms": 1000 * t}
    for k, axis in enumerate("xyz"):
        cols[f"f{axis}"] = demo.force_N[:, k]
        cols[f"t{axis}"] = demo.torque_Nm[:, k]
        cols[f"v{axis}"] = demo.linear_velocity_mps[:, k]
    csv = _write(tmp_path / "log.csv", cols)
    assert main(["cnn", "detect", str(csv)]) == 0
    printed = capsys.readouterr().out
    assert "1 insertion(s) found" in printed and "confidence" in printed
    assert main(["cnn", "detect", str(csv), "--json", "--threshold", "0.99"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["threshold"] == 0.99 and again["recording"]["timestamp_kind"] == "milliseconds"
    assert abs(again["insertions"][0]["end_s"] - found["end_s"]) < 0.2

    short = _write(tmp_path / "short.csv", {k: v[:500] for k, v in cols.items()})
    assert main(["cnn", "detect", str(short)]) == 2
    assert "shorter than the detector's 8 s window" in capsys.readouterr().err
    assert main(["cnn", "detect", str(csv), "--plot", "/proc/x.png"]) == 2
    assert "cannot write there" in capsys.readouterr().err


def test_detect_maps_columns_and_units_from_the_command_line(tmp_path, capsys):
    demo = Demonstration.load(datasets_dir() / "insertion-v1" / "test" / "00002.npz")
    t = demo.t_s - demo.t_s[0]
    cols = {"Zeit": t}
    names = {}
    for k, axis in enumerate("xyz"):
        cols[f"Kraft {axis}"] = demo.force_N[:, k] / 1000.0  # kN
        cols[f"Moment {axis}"] = demo.torque_Nm[:, k]
        cols[f"Geschw {axis}"] = demo.linear_velocity_mps[:, k]
        names |= {f"f{axis}": f"Kraft {axis}", f"t{axis}": f"Moment {axis}"}
        names[f"v{axis}"] = f"Geschw {axis}"
    path = _write(tmp_path / "mapped.csv", cols, delimiter=";")
    argv = ["cnn", "detect", str(path), "--json", "--column", "t=Zeit", "--unit", "force=kN"]
    for signal, column in names.items():
        argv += ["--column", f"{signal}={column}"]
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["recording"]["force_unit"] == "kn"
    expected = [list(map(int, row)) for row in demo.insertion_intervals]
    assert len(report["insertions"]) == len(expected)
    assert main(argv[:-2]) == 2  # without the last mapping: vz is missing
    assert "without ['vz']" in capsys.readouterr().err
