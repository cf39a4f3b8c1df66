"""The shipped ``pick-place-v1`` set: checksums, regeneration, pose logs, gaps, the CLI."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from _cli_outputs import COMPARE_KEYS
from hypothesis import given, settings
from hypothesis import strategies as st

import segdmp.datasets as ds
from segdmp._paths import datasets_dir
from segdmp.data import Demonstration, DemonstrationError
from segdmp.datasets import PICK_PLACE_V1, DatasetError
from segdmp.datasets._pick_place import gripper_logging_gaps, pose_log_of
from segdmp.io import read_pose_log

FOLDER = datasets_dir() / "pick-place-v1"
NAMES = [f"demo{k:02d}" for k in range(1, 12)]
KEYS = COMPARE_KEYS


@pytest.fixture(scope="module")
def demos():
    return [Demonstration.load(FOLDER / "npz" / f"{name}.npz") for name in NAMES]


@pytest.fixture(scope="module")
def logs():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the shipped logs need no correction
        return [read_pose_log(FOLDER / "csv" / f"{name}.csv") for name in NAMES]


def test_manifest_lists_every_file_and_they_match():
    manifest = ds.read_manifest(FOLDER)
    assert manifest["dataset"] == "pick-place-v1" and manifest["seed"] == 0
    assert manifest["recipe_digest"] == PICK_PLACE_V1.digest()
    listed = sorted(entry["file"] for entry in manifest["files"])
    on_disk = sorted(
        f"{p.parent.name}/{p.name}" for p in FOLDER.glob("*/*") if p.suffix in (".npz", ".csv")
    )
    assert listed == on_disk and len(listed) == 22
    assert ds.verify(FOLDER).ok
    total = sum(entry["bytes"] for entry in manifest["files"])
    assert total < 6_000_000  # the shipped folder stays small


def test_a_changed_file_or_manifest_is_detected(tmp_path):
    copy = tmp_path / "pp"
    shutil.copytree(FOLDER, copy)
    with open(copy / "csv" / "demo05.csv", "a") as handle:
        handle.write("\n")
    report = ds.verify(copy)
    (check,) = [c for c in report.checks if c.status != ds.SAME_BYTES]
    assert check.name == "npz/demo05.npz" and check.status == ds.DIFFERENT
    assert check.reasons == (
        "csv/demo05.csv: other bytes, though its demonstration has the same bytes",
    )
    manifest = json.loads((copy / "manifest.json").read_text())
    manifest["files"][0]["sha256"] = "0" * 64
    (copy / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(DatasetError, match="digest"):
        ds.read_manifest(copy)


def test_eleven_distinct_successful_demonstrators(demos):
    styles = [tuple(d.metadata["dataset_spec"]["style"].values()) for d in demos]
    assert len(set(styles)) == 11
    assert len({d.metadata["dataset_spec"]["teach_seed"] for d in demos}) == 11
    for demo in demos:
        assert demo.metadata["task"] == "pick-place"
        assert demo.metadata["outcome"]["success"]
        assert demo.duration_s <= PICK_PLACE_V1.max_duration_s
        assert demo.gripper_command is not None and demo.phase is not None
        assert np.count_nonzero(np.diff(demo.gripper_command.astype(int))) == 2


def test_regenerating_reproduces_the_shipped_bytes_and_resumes(tmp_path):
    copy = tmp_path / "pp"
    shutil.copytree(FOLDER, copy)
    shipped = (FOLDER / "manifest.json").read_bytes()
    # an interrupted run: one demonstration truncated, one pose log missing, a stale temp file
    path = copy / "npz" / "demo03.npz"
    path.write_bytes(path.read_bytes()[:1000])
    (copy / "csv" / "demo07.csv").unlink()
    (copy / "npz" / ".demo04.npz.abc.tmp").write_bytes(b"partial")
    report = ds.generate("pick-place-v1", "all", out=copy, seed=0)
    assert (report.generated, report.skipped) == (2, 9)  # demo03 and demo07 are made again
    assert report.differ_from_published == ()  # every sha256 as shipped
    assert (copy / "manifest.json").read_bytes() == shipped
    assert ds.verify(copy).ok
    assert not list((copy / "npz").glob(".*"))


def test_another_seed_is_refused_in_the_same_folder(tmp_path):
    copy = tmp_path / "pp"
    copy.mkdir()
    shutil.copy(FOLDER / "manifest.json", copy / "manifest.json")
    with pytest.raises(DatasetError, match="seed=0"):
        ds.generate("pick-place-v1", "all", out=copy, seed=1)
    with pytest.raises(ValueError, match="jobs"):
        ds.generate("pick-place-v1", "all", out=copy, seed=0, jobs=0)


def test_pose_logs_load_as_a_ros_logger_writes_them(logs, demos):
    for log, demo in zip(logs, demos, strict=True):
        assert log.metadata["timestamp_kind"] == "wall_clock"
        assert log.metadata["start_time"].startswith("2026-01-14 ")
        assert log.metadata["rpy"] == "cross-checked"
        assert log.gripper_command is None  # the report's logs had no gripper channel
        assert log.t_s[0] == 0.0
        dt = np.diff(log.t_s)
        steady = dt[dt < 0.1]
        assert 0.020 <= np.median(steady) <= 0.028  # about 41.7 Hz
        assert np.std(steady) > 0.001  # irregular, as a real logger
        assert np.allclose(log.t_s * 1000, np.round(log.t_s * 1000), atol=1e-6)  # whole ms
        assert abs(log.duration_s - demo.duration_s) < 0.025  # stride 3 + latency
        # every logged pose is a pose of the 125 Hz recording
        nearest = np.searchsorted(demo.t_s, log.t_s - 0.005)
        gaps = np.linalg.norm(demo.position_m[nearest] - log.position_m, axis=1)
        assert np.min(gaps) == 0.0 and np.median(gaps) < 1e-3


def test_logging_gaps_are_exactly_where_the_gripper_actuates(logs, demos):
    for log, demo in zip(logs, demos, strict=True):
        dt = np.diff(log.t_s)
        gaps = np.flatnonzero(dt > 0.1)
        presses = demo.t_s[np.flatnonzero(np.diff(demo.gripper_command.astype(int))) + 1]
        assert len(gaps) == len(presses) == 2, demo.source
        for k, press in zip(gaps, presses, strict=True):
            start, stop = log.t_s[k], log.t_s[k + 1]
            assert start - 0.005 <= press <= stop + 0.005
            assert stop - start > 0.5  # long enough for the report's pause rule ...
            moved = np.linalg.norm(log.position_m[k + 1] - log.position_m[k])
            assert moved < 0.015  # ... and still enough
            # the fingers moved inside the gap and nowhere near the logged samples around it
            inside = (demo.t_s > start + 0.005) & (demo.t_s < stop - 0.005)
            assert np.ptp(demo.gripper_width_m[inside]) > 0.01


def test_gaps_need_a_gripper_channel(demos):
    demo = demos[0].replace(gripper_command=None)
    with pytest.raises(DemonstrationError, match="gripper_command"):
        gripper_logging_gaps(demo, np.random.default_rng(0))


def test_compare_cli_runs_on_the_shipped_pose_logs():
    csv_dir = Path(FOLDER / "csv")
    result = subprocess.run(
        [sys.executable, "-m", "segdmp", "compare", str(csv_dir), "--json"],
        capture_output=True,
        text=True,
        timeout=60,
        env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"},
        check=False,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    out = json.loads(result.stdout)
    assert KEYS <= set(out)
    assert out["n_demos"] == 11 and out["segmentation"] == "pauses"
    assert out["segments"] == {name: 1 for name in NAMES}
    similarity = np.array(out["dtw_similarity"])
    assert similarity.shape == (11, 11)
    assert out["dtw_most_similar"][0] in NAMES and out["dtw_most_similar"][1] in NAMES
    assert 0.0 < out["dmp_error_mm"] < 5.0


def test_loader_verifies_and_names_the_demonstrations(tmp_path):
    logs = ds.load("pick-place-v1", kind="csv")
    assert [Path(log.source).stem for log in logs] == NAMES
    assert all(log.gripper_command is None for log in logs)
    assert ds.SplitFiles(FOLDER, kind="csv").names == NAMES
    demos = ds.load("pick-place-v1")
    assert all(d.gripper_command is not None for d in demos)
    copy = tmp_path / "pp"
    shutil.copytree(FOLDER, copy)
    (copy / "npz" / "demo02.npz").write_bytes(b"PK")
    with pytest.raises(DatasetError, match="demo02.npz: sha256 differs"):
        ds.load("pick-place-v1", data=copy)
    with pytest.raises(DatasetError, match="no 'json' files"):
        ds.load("pick-place-v1", kind="json")


@settings(deadline=None, max_examples=15)
@given(st.integers(0, 2**32 - 1), st.integers(0, 10))
def test_any_logger_draw_keeps_the_logger_invariants(seed, which):
    # whatever the logger's random draws, it logs real samples, in order, never while the
    # fingers move, stamped with whole milliseconds 0-4 ms after the sample time
    demo = Demonstration.load(FOLDER / "npz" / f"{NAMES[which]}.npz")
    log, kept = pose_log_of(demo, np.random.default_rng(seed))
    assert kept[0] == 0 and np.all(np.diff(kept) > 0) and np.all(kept % 3 == 0)
    np.testing.assert_array_equal(log.position_m, demo.position_m[kept])
    latency_ms = log.t_s * 1000 - demo.t_s[kept] * 1000
    assert np.all(latency_ms > -0.5 - 1e-6) and np.all(latency_ms < 4.5 + 1e-6)
    assert np.all(np.diff(log.t_s) > 0)
    moving = np.flatnonzero(np.abs(np.diff(demo.gripper_width_m)) > 1e-6)
    run_starts = moving[np.r_[True, np.diff(moving) > 1]]  # the last still sample of each run
    inside = np.setdiff1d(moving, run_starts)
    assert inside.size > 0 and not np.isin(kept, inside).any()  # none while the fingers move
