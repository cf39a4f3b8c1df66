"""Dataset recipe, generation (parallel, resumable, deterministic), manifest, verify, load."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import segdmp.datasets as ds
from segdmp.cli import main
from segdmp.data import Demonstration, DemonstrationError, Phase

RECIPE = ds.INSERTION_V1


def _cell(spec: ds.DemonstrationSpec) -> tuple[int, int]:
    dx, dy, _ = spec.goal_offset_m
    return int(np.floor(dx / RECIPE.goal_cell_m)), int(np.floor(dy / RECIPE.goal_cell_m))


# -- recipe --------------------------------------------------------------------------------------


def test_recipe_sizes_follow_the_paper():
    assert RECIPE.split("train").n_demonstrations == 1008
    assert RECIPE.split("test").n_demonstrations == 58
    assert RECIPE.split("val").n_demonstrations > 0
    assert set(RECIPE.insertion_tasks) < set(RECIPE.tasks)
    assert {"pick-place", "put-down"} <= set(RECIPE.tasks)


def test_demonstrator_seed_ranges_are_disjoint():
    ranges = sorted(s.demonstrator_seed_range for s in RECIPE.splits.values())
    for (_, high), (low, _) in zip(ranges, ranges[1:], strict=False):
        assert high <= low


def test_goal_cells_belong_to_exactly_one_split():
    owners = [ds.goal_cell_split(ix, iy) for ix in range(-5, 5) for iy in range(-5, 5)]
    assert set(owners) == {"train", "val", "test"}
    assert owners.count("test") == 10  # 10 % of the 100 cells


@settings(deadline=None, max_examples=60)
@given(
    split=st.sampled_from(["train", "val", "test"]),
    index=st.integers(0, 5000),
    seed=st.integers(0, 2**31),
)
def test_spec_uses_only_its_split_seeds_and_cells(split, index, seed):
    spec = ds.demonstration_spec(RECIPE, split, index, seed)
    low, high = RECIPE.split(split).demonstrator_seed_range
    assert low <= spec.demonstrator_seed < high
    assert ds.goal_cell_split(*_cell(spec)) == split
    assert abs(spec.goal_yaw_rad) <= RECIPE.goal_yaw_range_rad
    assert spec == ds.demonstration_spec(RECIPE, split, index, seed)  # pure function


def test_task_proportions_are_exact_per_cycle():
    split = RECIPE.split("train")
    n = 3 * split.cycle_length
    tasks = [ds.demonstration_spec(RECIPE, "train", i, 7).task for i in range(n)]
    for task, count in split.task_cycle:
        assert tasks.count(task) == 3 * count
    other_seed = [ds.demonstration_spec(RECIPE, "train", i, 8).task for i in range(n)]
    assert tasks != other_seed  # the seed changes the order


def test_unknown_names_give_clear_errors():
    with pytest.raises(ValueError, match="unknown dataset 'nope'"):
        ds.get_recipe("nope")
    with pytest.raises(ValueError, match="no split 'holdout'"):
        ds.demonstration_spec(RECIPE, "holdout", 0, 0)


# -- the synthetic demonstrator ------------------------------------------------------------------


@pytest.mark.parametrize("task", ds.SYNTHETIC_TASKS)
def test_synthetic_teach_labels_and_signature(task):
    demo = ds.synthetic_teach(task, seed=5, goal_offset_m=(0.01, -0.02, 0.0), goal_yaw_rad=0.2)
    assert demo.cnn_signals().shape == (demo.n_samples, 9)
    iv = demo.insertion_intervals
    force = np.linalg.norm(demo.force_N, axis=1)
    if task in RECIPE.insertion_tasks:
        assert iv.shape == (1, 2)
        start, end = iv[0]
        assert np.all(demo.phase[start:end] == Phase.INSERTION)
        # the seating spike is inside the insertion and stands out from the free moves
        assert force[start:end].max() > 2.0 * np.median(force[:start])
        assert demo.linear_velocity_mps[start:end, 2].mean() < 0  # moving down into the hole
    else:
        assert iv.shape == (0, 2)
        assert not np.any(demo.phase == Phase.INSERTION)
    again = ds.synthetic_teach(task, seed=5, goal_offset_m=(0.01, -0.02, 0.0), goal_yaw_rad=0.2)
    assert again.to_bytes() == demo.to_bytes()
    assert ds.synthetic_teach(task, seed=6).to_bytes() != demo.to_bytes()


def test_synthetic_teach_rejects_bad_input():
    with pytest.raises(ValueError, match="unknown task"):
        ds.synthetic_teach("juggle")
    with pytest.raises(ValueError, match="metres"):
        ds.synthetic_teach("usb", goal_offset_m=(30.0, 0.0, 0.0))


# -- generation ----------------------------------------------------------------------------------


def _generate(out, n=6, jobs=1, seed=0, **kw):
    return ds.generate(
        "insertion-v1",
        "test",
        n=n,
        seed=seed,
        out=out,
        jobs=jobs,
        teach=ds.synthetic_teach,
        generator="synthetic",
        progress=False,
        **kw,
    )


def _file_bytes(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_generation_is_byte_identical_whatever_the_job_count(tmp_path):
    one = _generate(tmp_path / "one", jobs=1)
    two = _generate(tmp_path / "two", jobs=2)
    assert one.generated == two.generated == 6
    assert _file_bytes(one.folder) == _file_bytes(two.folder)
    assert one.digest == two.digest
    assert _generate(tmp_path / "three", seed=1).digest != one.digest


def test_generation_resumes_and_repairs(tmp_path):
    first = _generate(tmp_path)
    folder = first.folder
    reference = _file_bytes(folder)
    again = _generate(tmp_path)
    assert (again.generated, again.skipped) == (0, 6)
    (folder / "00002.npz").unlink()
    damaged = bytearray((folder / "00004.npz").read_bytes())
    damaged[-100] ^= 0xFF
    (folder / "00004.npz").write_bytes(bytes(damaged))
    (folder / ".00001.npz.abc.tmp").write_bytes(b"half a file")  # a killed worker's leftover
    repaired = _generate(tmp_path)
    assert (repaired.generated, repaired.skipped) == (2, 4)
    assert _file_bytes(folder) == reference
    # without the manifest, files are verified from their own metadata
    (folder / "manifest.json").unlink()
    rebuilt = _generate(tmp_path)
    assert (rebuilt.generated, rebuilt.skipped) == (0, 6)
    assert _file_bytes(folder) == reference
    # growing the split keeps the first files
    grown = _generate(tmp_path, n=8)
    assert (grown.generated, grown.skipped) == (2, 6)


def test_regenerated_files_must_match_the_published_manifest(tmp_path):
    from segdmp.datasets._manifest import write_manifest

    folder = _generate(tmp_path, n=4).folder
    published = ds.read_manifest(folder)
    # the published record says 00001.npz had other bytes (as after a change to the simulator)
    published["files"][1]["sha256"] = "0" * 64
    write_manifest(folder, published)
    before = (folder / "manifest.json").read_bytes()
    (folder / "00001.npz").unlink()
    with pytest.raises(ds.DatasetError, match=r"1 regenerated file\(s\) differ .*00001\.npz"):
        _generate(tmp_path, n=4)
    assert (folder / "manifest.json").read_bytes() == before  # the published record stays


def test_regenerating_part_of_a_split_keeps_its_published_entries(tmp_path):
    folder = _generate(tmp_path, n=4).folder
    before = (folder / "manifest.json").read_bytes()
    for name in ("00000.npz", "00002.npz", "00003.npz"):
        (folder / name).unlink()
    report = _generate(tmp_path, n=2)  # only the first two files
    assert (report.generated, report.skipped) == (1, 1)
    assert (folder / "manifest.json").read_bytes() == before
    assert not ds.verify(folder, progress=False).ok  # 00002 and 00003 are still missing


def test_verify_data_compares_with_the_published_split(tmp_path, monkeypatch, capsys):
    import shutil

    from segdmp import _paths
    from segdmp.cli import main

    published_root = tmp_path / "datasets"
    _generate(published_root / "insertion-v1", n=2)
    monkeypatch.setattr(_paths, "datasets_dir", lambda: published_root)
    same = tmp_path / "same"
    shutil.copytree(published_root / "insertion-v1" / "test", same / "test")
    assert main(["dataset", "verify", "insertion-v1", "--data", str(same)]) == 0
    assert "same as the published split" in capsys.readouterr().out
    # the same split regenerated with other bytes (consistent with its own manifest)
    from segdmp.datasets._manifest import write_manifest

    changed = ds.read_manifest(same / "test")
    data = (same / "test" / "00000.npz").read_bytes() + b"\0"
    (same / "test" / "00000.npz").write_bytes(data)
    changed["files"][0]["sha256"] = ds.file_sha256(same / "test" / "00000.npz")
    changed["files"][0]["bytes"] = len(data)
    write_manifest(same / "test", changed)
    assert main(["dataset", "verify", "insertion-v1", "--data", str(same)]) == 1
    assert "DIFFERS from the published split" in capsys.readouterr().out
    # another seed is another split, not a regeneration: not compared
    _generate(tmp_path / "other", n=2, seed=1)
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path / "other")]) == 0


def test_generation_refuses_to_mix_seeds(tmp_path):
    _generate(tmp_path, seed=0)
    with pytest.raises(ds.DatasetError, match="seed=0"):
        _generate(tmp_path, seed=3)


_CALLS = {"n": 0}


def _teach_interrupted_on_third_call(task, **kwargs):
    _CALLS["n"] += 1
    if _CALLS["n"] == 3:
        raise KeyboardInterrupt
    return ds.synthetic_teach(task, **kwargs)


def test_interrupted_generation_leaves_only_complete_files(tmp_path):
    _CALLS["n"] = 0
    with pytest.raises(KeyboardInterrupt):
        ds.generate(
            "insertion-v1",
            "test",
            n=6,
            out=tmp_path,
            teach=_teach_interrupted_on_third_call,
            generator="synthetic",
            progress=False,
        )
    folder = tmp_path / "test"
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["00000.npz", "00001.npz"]  # no manifest, no temporary file
    for name in names:
        Demonstration.load(folder / name)
    resumed = _generate(tmp_path)
    assert (resumed.generated, resumed.skipped) == (4, 2)
    assert _file_bytes(folder) == _file_bytes(_generate(tmp_path / "clean").folder)


def _teach_crashing_on_usb(task, **kwargs):
    if task == "usb":
        os._exit(3)  # a worker process dying, as a segfault in the physics engine would
    return ds.synthetic_teach(task, **kwargs)


def test_a_dying_worker_fails_the_run_instead_of_hanging(tmp_path):
    with pytest.raises(BrokenProcessPool):
        ds.generate(
            "insertion-v1",
            "test",
            n=4,
            out=tmp_path,
            jobs=2,
            teach=_teach_crashing_on_usb,
            generator="synthetic",
            progress=False,
        )
    folder = tmp_path / "test"
    assert not (folder / "manifest.json").exists()
    for path in folder.iterdir():  # whatever was written is complete
        assert path.suffix == ".npz"
        Demonstration.load(path)


def _slow_teach(task, **kwargs):
    time.sleep(0.4)
    return ds.synthetic_teach(task, **kwargs)


def _slow_generation(out: str) -> None:
    """Run in a child process by the Ctrl-C test."""
    ds.generate(
        "insertion-v1", "test", n=40, out=out, jobs=2, teach=_slow_teach, generator="synthetic"
    )


def test_ctrl_c_stops_parallel_generation_promptly_and_cleanly(tmp_path):
    code = (
        f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
        f"import test_datasets; test_datasets._slow_generation({str(tmp_path)!r})"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code],
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    folder = tmp_path / "test"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list(folder.glob("*.npz"))) < 2:
        time.sleep(0.1)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=30)
    assert child.returncode != 0 and "KeyboardInterrupt" in err
    names = sorted(p.name for p in folder.iterdir())
    assert 2 <= len(names) < 40 and all(n.endswith(".npz") for n in names)  # no tmp, no manifest
    resumed = _generate(tmp_path, n=40)
    assert resumed.skipped == len(names) and resumed.generated == 40 - len(names)


def test_generate_checks_its_arguments(tmp_path):
    with pytest.raises(ValueError, match="n must be >= 1"):
        _generate(tmp_path, n=0)
    with pytest.raises(ValueError, match="cannot be sent to worker"):
        ds.generate("insertion-v1", "test", n=2, out=tmp_path, jobs=2, teach=lambda t, **k: None)


def test_teach_without_labels_is_refused(tmp_path):
    with pytest.raises(DemonstrationError, match="insertion_intervals"):
        ds.generate(
            "insertion-v1", "test", n=1, out=tmp_path, teach=_teach_without_labels, progress=False
        )


def _teach_without_labels(task, **kwargs):
    return ds.synthetic_teach(task, **kwargs).replace(insertion_intervals=None)


@pytest.mark.slow
def test_generation_with_the_simulated_cell(tmp_path):
    from segdmp import sim

    assert set(RECIPE.tasks) <= set(sim.TASKS)
    report = ds.generate("insertion-v1", "test", n=1, out=tmp_path, progress=False)
    assert report.generated == 1 and ds.verify(report.folder).ok
    assert ds.read_manifest(report.folder)["generator"] == "segdmp.sim"
    (demo,) = ds.load(data=tmp_path, split="test")
    spec = ds.demonstration_spec(RECIPE, "test", 0, 0)
    assert demo.metadata["dataset_spec"] == spec.to_dict()
    assert demo.metadata["task"] == spec.task
    assert len(demo.insertion_intervals) == (1 if spec.task in RECIPE.insertion_tasks else 0)
    assert demo.cnn_signals().shape == (demo.n_samples, 9)


# -- manifest, verify, load ----------------------------------------------------------------------


@pytest.fixture()
def split_folder(tmp_path):
    return _generate(tmp_path).folder


def test_manifest_content(split_folder):
    manifest = ds.read_manifest(split_folder)
    assert manifest["dataset"] == "insertion-v1" and manifest["split"] == "test"
    assert manifest["generator"] == "synthetic"
    assert manifest["recipe_digest"] == RECIPE.digest()
    assert [e["file"] for e in manifest["files"]] == [f"{i:05d}.npz" for i in range(6)]
    for entry in manifest["files"]:
        assert entry["sha256"] == ds.file_sha256(split_folder / entry["file"])
        expected = 1 if entry["task"] in RECIPE.insertion_tasks else 0
        assert entry["n_insertions"] == expected


def test_verify_names_missing_and_mismatched_files(split_folder):
    assert ds.verify(split_folder).ok
    (split_folder / "00001.npz").unlink()
    with open(split_folder / "00003.npz", "ab") as handle:
        handle.write(b"x")
    (split_folder / "99999.npz").write_bytes(b"")
    report = ds.verify(split_folder)
    assert not report.ok
    assert report.missing == ["00001.npz"]
    assert report.mismatched == ["00003.npz"]
    assert report.unlisted == ["99999.npz"]
    assert "mismatched: 00003.npz" in report.summary()


def test_tampered_manifest_is_refused(split_folder):
    path = split_folder / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["files"][0]["sha256"] = "0" * 64
    path.write_text(json.dumps(manifest))
    with pytest.raises(ds.DatasetError, match="digest"):
        ds.read_manifest(split_folder)


def test_load_returns_demonstrations_and_names_bad_files(split_folder):
    demos = ds.load(data=split_folder.parent, split="test")
    assert len(demos) == 6 and all(isinstance(d, Demonstration) for d in demos)
    assert demos[0].metadata["dataset_spec"]["index"] == 0
    for name in RECIPE.dropped_fields:  # simulator internals are left out of the files
        assert getattr(demos[0], name) is None
    assert demos[0].force_N is not None and demos[0].phase is not None
    assert ds.load(data=split_folder)[3].equals(demos[3])
    (split_folder / "00002.npz").write_bytes(b"not a zip")
    with pytest.raises(ds.DatasetError, match="00002.npz: sha256 differs"):
        ds.load(data=split_folder)
    with pytest.raises(DemonstrationError, match="00002.npz: not a readable"):
        ds.load(data=split_folder, verify=False)
    (split_folder / "00002.npz").unlink()
    with pytest.raises(ds.DatasetError, match="00002.npz: listed in the manifest but missing"):
        ds.load(data=split_folder)
    with pytest.raises(ds.DatasetError, match="no manifest"):
        ds.load_folder(split_folder.parent / "nowhere")


# -- command line --------------------------------------------------------------------------------


def test_cli_generate_and_verify(tmp_path, capsys):
    args = ["dataset", "generate", "insertion-v1", "--split", "val", "--n", "3"]
    args += ["--out", str(tmp_path), "--generator", "synthetic", "--no-progress", "--jobs", "2"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "generated 3" in out and "full train split (1008) would take" in out
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path)]) == 0
    assert "OK" in capsys.readouterr().out
    (tmp_path / "val" / "00000.npz").write_bytes(b"changed")
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path)]) == 1
    assert "mismatched: 00000.npz" in capsys.readouterr().out


def test_cli_errors_are_one_line(tmp_path, capsys):
    args = ["dataset", "generate", "insertion-v1", "--split", "test", "--generator", "synthetic"]
    assert main(args) == 2
    assert "needs --out" in capsys.readouterr().err
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path)]) == 2
    assert "nothing to verify" in capsys.readouterr().err
    assert main(["dataset", "verify", "no-such-set"]) == 2


def test_cli_verifies_the_shipped_pick_place_set(tmp_path, capsys):
    import shutil

    from segdmp._paths import datasets_dir

    shipped = datasets_dir() / "pick-place-v1"
    if not (shipped / "manifest.json").is_file():
        pytest.skip("pick-place-v1 is not in this checkout")
    assert main(["dataset", "verify", "pick-place-v1"]) == 0
    copy = tmp_path / "pick-place-v1"
    shutil.copytree(shipped, copy)
    damaged = sorted((copy / "npz").glob("*.npz"))[0]
    damaged.write_bytes(damaged.read_bytes() + b"\0")
    capsys.readouterr()
    assert main(["dataset", "verify", "pick-place-v1", "--data", str(copy)]) == 1
    assert f"npz/{damaged.name}: sha256 differs" in capsys.readouterr().out
