"""A corpus of bad input, run against the API and the command line.

Every case asserts a clear error (the message names the file, field or option and the problem),
a bounded time (``pytest.mark.timeout``: a hang fails the case), bounded memory where the input
is huge, and that nothing already on disk is lost or half-written. The classes: units,
encodings, truncation, pickles, NaN, huge sizes, unwritable paths, overwrites, interrupted
runs, orphaned workers, library inputs, metadata, and the command line's top-level handler.
"""

from __future__ import annotations

import gzip
import io
import json
import os
import signal
import subprocess
import sys
import time
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest

from segdmp.cli import EXIT_INTERNAL, main
from segdmp.data import Demonstration, DemonstrationError

pytestmark = pytest.mark.timeout(120)

RATE_HZ = 125.0


def _demo(duration_s: float = 2.0, scale_t: float = 1.0, offset_t: float = 0.0) -> Demonstration:
    t = np.arange(0.0, duration_s, 1.0 / RATE_HZ)
    position = np.c_[0.3 + 0.05 * np.sin(t), 0.2 + 0.05 * np.cos(t), 0.1 + 0.0 * t]
    quaternion = np.tile([1.0, 0.0, 0.0, 0.0], (t.size, 1))
    return Demonstration(
        t_s=t * scale_t + offset_t, position_m=position, quaternion_wxyz=quaternion
    )


def _pose_log_text(stamps) -> str:
    rows = ["timestamp,x,y,z,qx,qy,qz,qw"]
    for k, stamp in enumerate(stamps):
        rows.append(f"{stamp},{0.3 + 1e-4 * k:.6f},0.2,0.1,0,0,0,1")
    return "\n".join(rows) + "\n"


_T = np.arange(0.0, 12.5, 1.0 / RATE_HZ)
_EPOCH_S = 1_768_425_137


def _refused_at_parse_time(argv, capsys) -> str:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.strip().splitlines()[-1]


def _one_line_error(argv, capsys, status: int = 2) -> str:
    assert main(argv) == status
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


# -- units ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("stamps", "kind"),
    [
        ([_EPOCH_S * 10**9 + int(round(t * 1e9)) for t in _T], "epoch_ns"),
        ([_EPOCH_S * 1000 + int(round(t * 1e3)) for t in _T], "epoch_ms"),
        ([f"{_EPOCH_S + t:.3f}" for t in _T], "epoch_s"),
    ],
)
def test_units_epoch_stamps_are_converted_to_seconds(stamps, kind, tmp_path):
    from segdmp.io import read_pose_log

    path = tmp_path / "log.csv"
    path.write_text(_pose_log_text(stamps))
    demo = read_pose_log(path)
    assert demo.metadata["timestamp_kind"] == kind
    assert abs(demo.duration_s - _T[-1]) < 1e-3  # 12.5 s, not 1.2e10 s or 12 475 s


@pytest.mark.parametrize(("scale", "unit"), [(1e3, "ms"), (1e6, "us"), (1e9, "ns")])
def test_units_stamps_in_another_unit_are_refused_with_the_unit_named(scale, unit, tmp_path):
    from segdmp.io import read_pose_log

    path = tmp_path / "log.csv"
    path.write_text(_pose_log_text([int(round(t * scale)) for t in _T]))
    with pytest.raises(DemonstrationError, match=rf"log.csv: column 'timestamp'.*look like {unit}"):
        read_pose_log(path)


@pytest.mark.parametrize(
    ("scale", "offset", "hint"),
    [
        (1e3, 0.0, "look like ms"),
        (1e9, 0.0, "look like ns"),
        (1e3, 1.768e12, "look like ms"),  # epoch milliseconds
        (1e-4, 0.0, "multiply by 60"),  # 1.25 MHz: minutes read as seconds
    ],
)
def test_units_demonstration_and_dmp_times_on_a_demonstration_time_scale(scale, offset, hint):
    from segdmp.dmp import DMP, DMPInputError

    t = np.arange(0.0, 2.0, 1.0 / RATE_HZ) * scale + offset
    with pytest.raises(DemonstrationError, match=rf"field 't_s'.*time scale.*{hint}"):
        _demo(scale_t=scale, offset_t=offset)
    tracemalloc.start()
    try:
        with pytest.raises(DMPInputError, match=rf"t_s: .*time scale.*{hint}"):
            DMP.fit(t, np.c_[np.sin(t), np.cos(t)])  # ns once tried to allocate 1.46 TiB
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 10e6


def test_units_epoch_seconds_are_fine_for_the_api():
    assert abs(_demo(offset_t=1.768e9).duration_s - 2.0) < 0.01


@pytest.mark.parametrize(("value", "message"), [(2.7, "whole number"), (10**6, r"\[2, 1000\]")])
def test_units_kernel_counts_are_refused_not_truncated(value, message):
    from segdmp.dmp import DMP, DMPInputError

    t = np.arange(0.0, 2.0, 1.0 / RATE_HZ)
    with pytest.raises(DMPInputError, match=message):
        DMP.fit(t, np.sin(t), n_kernels=value)


def test_units_the_command_line_kernel_range_is_the_dmps(capsys):
    from segdmp.dmp._kernels import MAX_KERNELS

    for value in ("1", str(MAX_KERNELS + 1)):
        line = _refused_at_parse_time(["compare", "x", "--dmp-kernels", value], capsys)
        assert f"[2, {MAX_KERNELS}]" in line


def test_units_millimetre_positions_are_refused():
    t = np.arange(0.0, 1.0, 1.0 / RATE_HZ)
    with pytest.raises(DemonstrationError, match="were millimetres given"):
        Demonstration(
            t_s=t,
            position_m=np.full((t.size, 3), 300.0),
            quaternion_wxyz=np.tile([1.0, 0, 0, 0], (t.size, 1)),
        )


@pytest.mark.parametrize(
    "argv",
    [
        ["teach", "--task", "usb", "--out", "x.npz", "--goal-offset-mm", "1e9", "0", "0"],
        ["teach", "--task", "usb", "--out", "x.npz", "--goal-yaw-deg", "1e6"],
        ["replay", "x.npz", "--goal-offset-mm", "0", "250", "0"],
        ["pipeline", "--offset-mm", "1e9", "0"],
        ["pipeline", "--yaw-deg", "90"],
        ["experiment", "generalization", "--offsets-mm", "60"],
        ["render", "x.npz", "--fps", "1e9"],
    ],
)
def test_units_out_of_range_options_name_the_range_and_the_unit(argv, capsys):
    line = _refused_at_parse_time(argv, capsys)
    assert "must be a finite number in [" in line
    assert any(unit in line for unit in (" mm,", " degrees,", " frames/s,"))


def test_units_the_command_line_goal_range_is_the_cells(capsys):
    from segdmp.sim._config import MAX_GOAL_OFFSET_M

    limit = f"{1000 * MAX_GOAL_OFFSET_M:g}"
    line = _refused_at_parse_time(
        ["teach", "--task", "usb", "--goal-offset-mm", "1e9", "0", "0"], capsys
    )
    assert f"[-{limit}, {limit}] mm" in line


def test_units_a_compare_folder_of_millisecond_logs_fails_in_one_line(tmp_path, capsys):
    for name in ("a", "b"):
        (tmp_path / f"{name}.csv").write_text(_pose_log_text([int(t * 1e3) for t in _T]))
    line = _one_line_error(["compare", str(tmp_path), "--no-progress"], capsys)
    assert "a.csv" in line and "look like ms" in line


# -- encodings -----------------------------------------------------------------------------------
_TEXT = _pose_log_text([f"{t:.3f}" for t in _T[:50]])


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (_TEXT.encode("utf-16"), "UTF-16 text .*not a UTF-8 text CSV"),
        (_TEXT.encode("utf-16-le"), "UTF-16 text .*not a UTF-8 text CSV"),
        (_TEXT.encode("utf-32"), "UTF-32 text"),
        (gzip.compress(_TEXT.encode()), "gzip-compressed, not a UTF-8 text CSV"),
        (_demo().to_bytes(), "a zip archive, not a UTF-8 text CSV"),
        (_TEXT.replace("0.2,", "0.2\xe9,", 1).encode("latin-1"), "not UTF-8 text: byte 0xe9"),
        (b"", "empty"),
    ],
)
def test_encodings_a_pose_log_that_is_not_utf8_text_is_named(data, message, tmp_path, capsys):
    from segdmp.io import read_pose_log, read_wrench_log

    path = tmp_path / "log.csv"
    path.write_bytes(data)
    with pytest.raises(DemonstrationError, match=rf"log.csv: .*{message}"):
        read_pose_log(path)
    with pytest.raises(DemonstrationError, match=rf"log.csv: .*{message}"):
        read_wrench_log(path)
    (tmp_path / "other.csv").write_text(_TEXT)
    line = _one_line_error(["compare", str(tmp_path), "--no-progress"], capsys)
    assert "log.csv" in line


def test_encodings_a_utf8_byte_order_mark_is_accepted(tmp_path):
    from segdmp.io import read_pose_log

    path = tmp_path / "log.csv"
    path.write_bytes(b"\xef\xbb\xbf" + _TEXT.encode())
    assert read_pose_log(path).n_samples == 50


# -- truncation ----------------------------------------------------------------------------------
@pytest.mark.parametrize("keep", [0.0, 0.1, 0.5, 0.95])
def test_truncation_a_cut_demonstration_file_is_refused_by_name(keep, tmp_path, capsys):
    data = _demo().to_bytes()
    path = tmp_path / "cut.npz"
    path.write_bytes(data[: int(len(data) * keep)])
    with pytest.raises(DemonstrationError, match="cut.npz: "):
        Demonstration.load(path)
    line = _one_line_error(["render", str(path), "--out", str(tmp_path / "p.html")], capsys)
    assert "cut.npz" in line and not (tmp_path / "p.html").exists()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (_TEXT[: len(_TEXT) // 2].rsplit(",", 2)[0], "has .* fields, the header has 8"),
        (_TEXT.split("\n", 1)[0] + "\n", "at least 2 logged rows"),
        (_TEXT.replace(",0.1,", ",,", 1), "column 'z', line 2: empty cell"),
    ],
)
def test_truncation_a_cut_pose_log_names_the_line(text, message, tmp_path):
    from segdmp.io import read_pose_log

    path = tmp_path / "log.csv"
    path.write_text(text)
    with pytest.raises(DemonstrationError, match=rf"log.csv: .*{message}"):
        read_pose_log(path)


# -- pickles -------------------------------------------------------------------------------------
def test_pickles_an_npz_holding_objects_is_refused_unread(tmp_path):
    path = tmp_path / "obj.npz"
    np.savez(path, t_s=np.array([{"a": 1}], dtype=object))
    with pytest.raises(DemonstrationError, match="obj.npz: .*pickled objects, which are refused"):
        Demonstration.load(path)


@pytest.fixture(scope="module")
def weights_copy(tmp_path_factory):
    import shutil

    from segdmp.cnn import default_weights_path

    folder = tmp_path_factory.mktemp("weights")
    source = default_weights_path()
    shutil.copy(source, folder / "w.pt")
    shutil.copy(source.with_suffix(".json"), folder / "w.json")
    return folder / "w.pt"


def _rewrite_weights(weights_copy: Path, target: Path, data: bytes, meta_change=None) -> Path:
    import hashlib

    target.write_bytes(data)
    meta = json.loads(weights_copy.with_suffix(".json").read_text())
    meta["weights_sha256"] = hashlib.sha256(data).hexdigest()  # a checksum made to fit
    if meta_change:
        meta_change(meta)
    target.with_suffix(".json").write_text(json.dumps(meta))
    return target


def test_pickles_weights_holding_python_objects_are_refused_without_advice_to_unpickle(
    weights_copy, tmp_path
):
    import torch

    from segdmp.cnn import WeightsError, load_detector

    buffer = io.BytesIO()
    torch.save({"x": Path("/etc/passwd")}, buffer)
    path = _rewrite_weights(weights_copy, tmp_path / "p.pt", buffer.getvalue())
    with pytest.raises(WeightsError) as info:
        load_detector(path)
    message = str(info.value)
    assert "p.pt" in message and "never unpickles" in message
    assert "weights_only=False" not in message


class _RunsCode:
    """A pickle payload that would create a file when unpickled."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (self.marker,))


@pytest.mark.parametrize("payload", ["code", "module"])
def test_pickles_weights_that_would_run_code_or_hold_a_module_are_refused(
    payload, weights_copy, tmp_path
):
    import torch

    from segdmp.cnn import WeightsError, load_detector

    marker = tmp_path / "ran"
    buffer = io.BytesIO()
    if payload == "code":
        torch.save({"trunk.0.weight": _RunsCode(marker)}, buffer)
    else:
        model, _ = load_detector(weights_copy)
        torch.save(model, buffer)  # the whole module, not a state dict
    path = _rewrite_weights(weights_copy, tmp_path / "p.pt", buffer.getvalue())
    with pytest.raises(WeightsError, match="p.pt: holds Python objects besides tensors"):
        load_detector(path)
    assert not marker.exists()


def test_pickles_a_pickle_renamed_npz_is_refused_unread(tmp_path):
    import pickle

    marker = tmp_path / "ran"
    path = tmp_path / "demo.npz"
    path.write_bytes(pickle.dumps(_RunsCode(marker)))
    with pytest.raises(DemonstrationError, match="demo.npz: not a readable .npz file"):
        Demonstration.load(path)
    assert not marker.exists()


# -- NaN -----------------------------------------------------------------------------------------
_NAN_OPTIONS = [
    ["teach", "--task", "usb", "--goal-offset-mm", "nan", "0", "0"],
    ["teach", "--task", "usb", "--goal-yaw-deg", "inf"],
    ["replay", "x.npz", "--goal-offset-mm", "nan", "0", "0"],
    ["pipeline", "--offset-mm", "nan", "0"],
    ["pipeline", "--yaw-deg=-inf"],
    ["experiment", "generalization", "--offsets-mm", "nan"],
    ["render", "x.npz", "--fps", "nan"],
    ["cnn", "train", "--out", "x.pt", "--max-minutes", "nan"],
    ["cnn", "detect", "x.csv", "--threshold", "nan"],
]


@pytest.mark.parametrize("argv", _NAN_OPTIONS, ids=lambda a: " ".join(a[:2]))
def test_nan_options_are_refused_at_parse_time(argv, capsys):
    line = _refused_at_parse_time(argv, capsys)
    assert "finite number" in line


@pytest.mark.parametrize("field", ["t_s", "position_m", "quaternion_wxyz"])
def test_nan_in_a_demonstration_names_the_field_and_sample(field):
    demo = _demo()
    values = np.array(getattr(demo, field))
    values[3] = np.nan
    with pytest.raises(DemonstrationError, match=rf"field '{field}' has NaN or inf at sample 3"):
        demo.replace(**{field: values})


def test_nan_in_a_pose_log_names_the_column_and_line(tmp_path):
    from segdmp.io import read_pose_log

    path = tmp_path / "log.csv"
    path.write_text(_TEXT.replace(",0.2,", ",nan,", 1))
    with pytest.raises(DemonstrationError, match=r"column 'y', line 2: 'nan' \(NaN or infinity\)"):
        read_pose_log(path)


def test_nan_weights_are_refused_on_load_and_on_save(weights_copy, tmp_path):
    import torch

    from segdmp.cnn import WeightsError, load_detector, save_detector

    state = torch.load(weights_copy, weights_only=True)
    name = next(k for k, v in state.items() if v.is_floating_point())
    state[name] = state[name].clone()
    state[name].view(-1)[0] = float("nan")
    buffer = io.BytesIO()
    torch.save(state, buffer)
    path = _rewrite_weights(weights_copy, tmp_path / "nan.pt", buffer.getvalue())
    with pytest.raises(WeightsError, match=rf"nan.pt: tensor '{name}' holds NaN or infinity"):
        load_detector(path)
    model, meta = load_detector(weights_copy)
    with torch.no_grad():
        next(model.parameters()).view(-1)[0] = float("nan")
    with pytest.raises(WeightsError, match="NaN or infinity"):
        save_detector(tmp_path / "out.pt", model, info={})
    assert not (tmp_path / "out.pt").exists() and not (tmp_path / "out.json").exists()


def test_nan_and_damaged_weights_end_a_command_in_one_line(
    weights_copy, tmp_path, capsys, no_teaching
):
    data = bytearray(weights_copy.read_bytes())
    data[len(data) // 2 : len(data) // 2 + 64] = b"\x7f" * 64
    path = _rewrite_weights(weights_copy, tmp_path / "bad.pt", bytes(data))
    demo = _demo().save(tmp_path / "d.npz")
    line = _one_line_error(["cnn", "detect", str(demo), "--weights", str(path)], capsys)
    assert "bad.pt" in line
    out = tmp_path / "report"
    argv = ["pipeline", "--weights", str(path), "--out", str(out), "--no-progress"]
    line = _one_line_error(argv, capsys)  # before teaching (no_teaching), nothing written
    assert "bad.pt" in line and not out.exists()


def test_nan_weights_json_with_an_extra_key_is_refused(weights_copy, tmp_path):
    from segdmp.cnn import WeightsError, load_detector

    path = _rewrite_weights(
        weights_copy,
        tmp_path / "extra.pt",
        weights_copy.read_bytes(),
        lambda meta: meta.__setitem__("baseline", {"on_N": 3.0}),
    )
    with pytest.raises(WeightsError, match=r"extra.json: unknown key\(s\) \['baseline'\]"):
        load_detector(path)


# -- huge sizes ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "argv",
    [
        ["dataset", "generate", "insertion-v1", "--out", "x", "--n", "100000000"],
        ["compare", "x", "--dmp-kernels", "100000"],
        ["compare", "x", "--seed", "-1"],
        ["compare", "x", "--k-max", "100000"],
        ["cnn", "evaluate", "--threads", "0"],
        ["cnn", "evaluate", "--threads", "100000000"],  # torch once crashed the process
        ["cnn", "train", "--out", "x.pt", "--max-epochs", "100000000000000000000"],
        ["cnn", "train", "--out", "x.pt", "--seed", "-5"],
        ["teach", "--task", "usb", "--seed", "99999999999999999999"],
        ["pipeline", "--seed", "-1"],
    ],
    ids=lambda a: " ".join(a[:2] + a[-2:-1]),
)
def test_huge_and_negative_counts_are_refused_at_once(argv, capsys):
    line = _refused_at_parse_time(argv, capsys)  # by argparse: before any work or memory
    assert "must be in [" in line


def test_huge_a_small_npz_with_a_huge_member_is_refused_from_its_header(tmp_path):
    path = tmp_path / "bomb.npz"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        with archive.open("t_s.npy", "w", force_zip64=True) as member:
            header = {"descr": "<f8", "fortran_order": False, "shape": (50_000_000,)}
            np.lib.format.write_array_header_1_0(member, header)
            chunk = b"\0" * (1 << 22)
            for _ in range(100):  # 400 MB of zeros in a file of about 0.4 MB
                member.write(chunk)
    assert path.stat().st_size < 2_000_000
    tracemalloc.start()
    try:
        with pytest.raises(DemonstrationError, match="member 't_s.npy' unpacks to .* refused"):
            Demonstration.load(path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 50e6


def test_huge_a_pose_log_over_the_size_limit_is_refused_unread(tmp_path):
    from segdmp.io import read_pose_log
    from segdmp.io._text import MAX_LOG_BYTES

    path = tmp_path / "big.csv"
    with open(path, "wb") as handle:  # a sparse file: no disk used
        handle.truncate(MAX_LOG_BYTES + 1)
    with pytest.raises(DemonstrationError, match="big.csv: .* MB is over the"):
        read_pose_log(path)


# -- unwritable paths ----------------------------------------------------------------------------
def _write_pose_log(demo: Demonstration, path: Path) -> None:
    from segdmp.io import write_pose_log

    write_pose_log(path, demo)


@pytest.mark.parametrize(
    ("write", "name"),
    [(Demonstration.save, "x.npz"), (_write_pose_log, "x.csv")],
    ids=["Demonstration.save", "write_pose_log"],
)
def test_unwritable_api_writes_name_the_file_asked_for(write, name):
    with pytest.raises(OSError) as info:
        write(_demo(), Path("/proc/segdmp-none") / name)
    assert f"cannot write /proc/segdmp-none/{name}" in str(info.value)
    assert ".tmp" not in str(info.value)


def test_unwritable_api_write_into_a_file_as_folder(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(OSError, match="cannot write .*file/x.npz"):
        _demo().save(tmp_path / "file" / "x.npz")


@pytest.fixture
def no_teaching(monkeypatch):
    from segdmp import sim

    def never(*args, **kwargs):
        raise AssertionError("taught before the output was checked")

    monkeypatch.setattr(sim, "teach", never)


@pytest.mark.parametrize(
    "argv",
    [
        ["teach", "--task", "usb", "--out", "/proc/x.npz"],
        ["render", "DEMO", "--out", "/proc/x.html"],
        ["dataset", "generate", "insertion-v1", "--split", "test", "--n", "1", "--out", "/proc/x"],
        ["pipeline", "--out", "/proc/x", "--no-progress"],
        ["experiment", "generalization", "--out", "/proc/x", "--no-progress"],
        ["experiment", "table2", "--out", "/proc/x", "--no-progress"],
        ["cnn", "detect", "DEMO", "--plot", "/proc/x.png"],
        ["teach", "--task", "usb", "--out", "FILE/x.npz"],
    ],
    ids=lambda a: " ".join(a[:2]),
)
def test_unwritable_outputs_are_refused_before_the_work(argv, tmp_path, capsys, no_teaching):
    demo = _demo().save(tmp_path / "d.npz")
    (tmp_path / "file").write_text("x")
    argv = [str(demo) if a == "DEMO" else a.replace("FILE", str(tmp_path / "file")) for a in argv]
    line = _one_line_error(argv, capsys)
    assert "cannot write" in line and ".tmp" not in line


# -- overwrites ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("argv", "existing"),
    [
        (["teach", "--task", "usb", "--out", "OUT/demo.npz"], "demo.npz"),
        (["render", "OUT/d.npz", "--out", "OUT/page.html"], "page.html"),
        (["render", "OUT/d.npz"], "d.html"),
        (["cnn", "train", "--out", "OUT/w.pt"], "w.json"),
        (["cnn", "detect", "OUT/d.npz", "--plot", "OUT/p.png"], "p.png"),
        (["pipeline", "--out", "OUT"], "summary.json"),
        (["experiment", "generalization", "--out", "OUT"], "fig7.png"),
        (["experiment", "table2", "--out", "OUT", "--no-progress"], "table2.json"),
    ],
    ids=lambda a: " ".join(a[:2]) if isinstance(a, list) else a,
)
def test_overwrites_need_force_everywhere(argv, existing, tmp_path, capsys, no_teaching):
    _demo().save(tmp_path / "d.npz")
    (tmp_path / existing).write_text("keep me")
    argv = [a.replace("OUT", str(tmp_path)) for a in argv]
    line = _one_line_error(argv, capsys)
    assert existing in line and "--force" in line
    assert (tmp_path / existing).read_text() == "keep me"


def test_overwrites_every_writing_command_documents_force(capsys):
    for argv in (
        ["teach"],
        ["render"],
        ["cnn", "train"],
        ["cnn", "detect"],
        ["pipeline"],
        ["experiment", "generalization"],
        ["experiment", "table2"],
    ):
        with pytest.raises(SystemExit):
            main([*argv, "--help"])
        assert "--force" in capsys.readouterr().out, argv


def test_overwrites_a_default_output_never_lands_in_the_kit(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SEGDMP_HOME", str(tmp_path))
    demo = _demo().save(tmp_path / "datasets" / "x" / "d.npz")
    line = _one_line_error(["render", str(demo)], capsys)
    assert "inside the kit's own datasets/" in line and "--out" in line
    assert not (tmp_path / "datasets" / "x" / "d.html").exists()


# -- interrupted runs ----------------------------------------------------------------------------
def test_interrupted_an_atomic_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    from segdmp._atomic import atomic_write

    path = tmp_path / "d.npz"
    old = _demo().save(path).read_bytes()
    with pytest.raises(KeyboardInterrupt):
        with atomic_write(path) as handle:
            handle.write(b"half a file")
            raise KeyboardInterrupt
    assert path.read_bytes() == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.npz"]


def test_interrupted_generation_resumes_and_rechecks_unlisted_files(tmp_path):
    import segdmp.datasets as ds

    calls = {"n": 0}

    def interrupted_teach(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return ds.synthetic_teach(*args, **kwargs)

    kwargs = dict(n=4, out=tmp_path, generator="synthetic", progress=False)
    with pytest.raises(KeyboardInterrupt):
        ds.generate("insertion-v1", "test", teach=interrupted_teach, **kwargs)
    folder = tmp_path / "test"
    done = sorted(folder.glob("*.npz"))
    assert len(done) == 2 and not list(folder.glob(".*.tmp"))
    assert not (folder / "manifest.json").exists()
    edited = done[0].read_bytes()
    done[0].write_bytes(edited[:-10] + b"0123456789")  # edited before any manifest exists
    report = ds.generate("insertion-v1", "test", teach=ds.synthetic_teach, **kwargs)
    assert report.generated + report.skipped == 4 and report.generated >= 2
    assert done[0].read_bytes() == edited  # made again, not recorded as it was
    assert ds.verify(folder).verdict == ds.SAME_BYTES


def test_interrupted_a_killed_writers_temporary_file_is_cleared_on_resume(tmp_path):
    import segdmp.datasets as ds

    kwargs = dict(n=2, out=tmp_path, generator="synthetic", progress=False)
    ds.generate("insertion-v1", "test", teach=ds.synthetic_teach, **kwargs)
    stale = tmp_path / "test" / ".00001.npz.x1y2.tmp"
    stale.write_bytes(b"half a file")
    report = ds.generate("insertion-v1", "test", teach=ds.synthetic_teach, **kwargs)
    assert report.skipped == 2 and not stale.exists()


def test_interrupted_ctrl_c_in_a_command_is_one_line_and_status_130(monkeypatch, capsys):
    from segdmp.cli import build_parser

    def interrupted(args):
        raise KeyboardInterrupt

    parser = _with_func(build_parser(), "compare", interrupted)
    monkeypatch.setattr("segdmp.cli.build_parser", lambda: parser)
    line = _one_line_error(["compare", "x"], capsys, status=130)
    assert "interrupted; files already written are complete" in line


# -- orphaned workers ----------------------------------------------------------------------------
def _nap(k: int) -> int:
    time.sleep(60)
    return k


def _nap_on_two_workers() -> None:
    from segdmp._parallel import WorkPool

    with WorkPool(jobs=2) as pool:
        for _ in pool.map_unordered(_nap, [(k,) for k in range(4)]):
            pass


def _default_signal_dispositions() -> None:
    for sig in (signal.SIGTERM, signal.SIGHUP, signal.SIGINT):
        signal.signal(sig, signal.SIG_DFL)


@pytest.mark.parametrize(
    "sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT], ids=lambda s: s.name
)
def test_orphaned_workers_end_when_their_parent_gets_a_signal(sig):
    psutil = pytest.importorskip("psutil")
    code = (
        f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
        "import test_bad_input; test_bad_input._nap_on_two_workers()"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code],
        stderr=subprocess.DEVNULL,
        # An ignored disposition is inherited: a shell's background job ignores SIGINT and
        # `nohup` ignores SIGHUP. The test is about a parent that the signal ends.
        preexec_fn=_default_signal_dispositions,
    )
    deadline = time.monotonic() + 60
    workers: list[int] = []
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.3)
        workers = [p.pid for p in psutil.Process(child.pid).children(recursive=True)]
    assert len(workers) >= 2
    child.send_signal(sig)
    child.wait(timeout=30)

    def alive() -> list[int]:
        found = []
        for pid in workers:
            try:
                if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                    found.append(pid)
            except psutil.NoSuchProcess:
                pass
        return found

    deadline = time.monotonic() + 30
    while alive() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not alive()


# -- library inputs ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("a", "b", "message"),
    [
        ("abc", "abd", "must hold numbers"),
        (np.array(["a", "b"]), np.zeros(2), "must hold numbers"),
        ([[0.0], [np.nan]], [[0.0], [1.0]], "NaN or inf at point 1"),
        (np.zeros((2, 3)), np.zeros((2, 2)), "dimension"),
        (np.zeros((0, 3)), np.zeros((2, 3)), ""),
    ],
)
def test_library_dtw_refuses_what_is_not_a_trajectory(a, b, message):
    from segdmp.compare import dtw

    with pytest.raises(ValueError, match=rf"dtw: .*{message}"):
        dtw(a, b)


def test_library_gmr_with_a_singular_covariance_says_why():
    from segdmp.compare import GMR

    means = np.array([[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="component 0 is singular .*reg_covar"):
        GMR(weights=np.array([0.5, 0.5]), means=means, covariances=np.zeros((2, 2, 2)))


# -- metadata ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda c: c.__setitem__("physics_hz", 25_000_000), "'physics_hz' = 25000000 Hz"),
        (lambda c: c.__setitem__("physics_hz", float("nan")), "physics_hz"),
        (lambda c: c.__setitem__("goal_offset_m", [1e9, 0, 0]), "metres, not millimetres"),
        (lambda c: c.__setitem__("goal_offset_m", [0.0, 0.0]), "goal_offset_m"),
        (lambda c: c.__setitem__("bogus", 1), "bogus"),
    ],
)
def test_metadata_cell_values_are_range_checked(change, message):
    from segdmp.sim import CellConfig
    from segdmp.sim._config import CellConfigError

    cell = CellConfig(task="usb").to_dict()
    change(cell)
    with pytest.raises(CellConfigError, match=message):
        CellConfig.from_metadata({"cell": cell})


@pytest.mark.parametrize("urdf", ["/etc/passwd", "../../../../etc/passwd", "workpieces/none.urdf"])
def test_metadata_urdf_paths_stay_inside_the_kit_assets(urdf, tmp_path, capsys):
    scene = [{"urdf": urdf, "position_m": [0.4, 0.1, 0.0], "quaternion_wxyz": [1, 0, 0, 0]}]
    demo = _demo().replace(metadata={"scene": scene}).save(tmp_path / "d.npz")
    line = _one_line_error(["render", str(demo), "--out", str(tmp_path / "p.html")], capsys)
    assert urdf in line
    assert not (tmp_path / "p.html").exists()


# -- the command line's handler ------------------------------------------------------------------
def test_handler_an_unexpected_exception_is_short_and_points_to_debug(monkeypatch, capsys):
    from segdmp.cli import build_parser

    def broken(args):
        return np.zeros(2) + np.zeros(3)  # numpy's ValueError: not one the kit raised

    monkeypatch.setattr(
        "segdmp.cli.build_parser",
        lambda: _with_func(build_parser(), "compare", broken),
    )
    line = _one_line_error(["compare", "x"], capsys, status=EXIT_INTERNAL)
    assert "unexpected error (ValueError" in line and "segdmp --debug compare x" in line
    with pytest.raises(ValueError, match="broadcast"):
        main(["--debug", "compare", "x"])


def _with_func(parser, command, func):
    for action in parser._actions:
        if getattr(action, "choices", None) and command in action.choices:
            action.choices[command].set_defaults(func=func)
    return parser


def test_handler_the_kits_own_errors_and_os_errors_are_one_line(monkeypatch, capsys):
    from segdmp.cli import build_parser

    def kit_error(args):
        from segdmp.dmp import DMP

        DMP.fit([0.0, 1.0], [0.0])

    def os_error(args):
        open("/proc/segdmp-none/x")

    for func, status, text in ((kit_error, 2, "y: must have shape"), (os_error, 2, "/proc")):
        parser = _with_func(build_parser(), "compare", func)
        monkeypatch.setattr("segdmp.cli.build_parser", lambda parser=parser: parser)
        line = _one_line_error(["compare", "x"], capsys, status=status)
        assert line.startswith("segdmp compare: ") and text in line


def test_handler_a_missing_or_directory_input_is_one_line(tmp_path, capsys):
    for argv in (
        ["render", str(tmp_path / "none.npz")],
        ["replay", str(tmp_path)],
        ["compare", str(tmp_path / "none")],
        ["cnn", "detect", str(tmp_path / "none.csv")],
    ):
        line = _one_line_error(argv, capsys)
        assert str(tmp_path) in line


def test_handler_a_plugin_that_is_not_python_is_named(tmp_path, capsys):
    plugin = tmp_path / "plugin.txt"
    plugin.write_text("not python")
    line = _one_line_error(["replay", "--plugin", str(plugin), "--list-controllers"], capsys)
    assert "plugin.txt: not a Python file" in line


@pytest.mark.parametrize("value", ["", "ab", "\n"])
def test_handler_a_delimiter_is_one_character(value, capsys):
    line = _refused_at_parse_time(["cnn", "detect", "x.csv", "--delimiter", value], capsys)
    assert "a delimiter is one character" in line


@pytest.mark.parametrize("argv", [["teach", "--out", "x.npz"], ["compare"], ["cnn"]])
def test_handler_missing_arguments_are_usage_errors(argv, capsys):
    try:
        status = main(argv)
    except SystemExit as exit_info:
        status = exit_info.code
    assert status == 2
    err = capsys.readouterr().err
    assert "required" in err and "Traceback" not in err


def test_handler_runs_as_a_process_without_a_traceback(tmp_path):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"PK\x03\x04 not really")
    run = subprocess.run(
        [sys.executable, "-m", "segdmp", "render", str(bad)],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip().startswith("segdmp render: ") and "bad.npz" in run.stderr
