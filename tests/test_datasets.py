"""Dataset recipe, generation (parallel, resumable, deterministic), manifest, verify, load."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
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
    dx, dy, _ = spec.teach["goal_offset_m"]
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
    assert low <= spec.teach["seed"] == spec.record["demonstrator_seed"] < high
    assert ds.goal_cell_split(*_cell(spec)) == split
    assert abs(spec.teach["goal_yaw_rad"]) <= RECIPE.goal_yaw_range_rad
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


def test_every_recipe_implements_the_protocol_as_data():
    for recipe in ds.RECIPES.values():
        assert isinstance(recipe, ds.DatasetRecipe)
        for split, size in recipe.split_sizes.items():
            spec = recipe.spec(split, 0, 0)
            assert spec.dataset == recipe.name and spec.split == split and size >= 1
            assert spec.file_name == spec.files["npz"] and spec.teach["task"] == spec.task
            assert json.loads(json.dumps(spec.to_dict())) == spec.to_dict()
            assert recipe.digest() == recipe.digest()


def _teach_with_an_option(task, tremor_scale=1.0, **kwargs):
    """A teach function with one more generator option, as a later dataset version may add."""
    style = {"tremor_N": 0.3 * tremor_scale}
    return ds.synthetic_teach(task, **dict(kwargs, style=style))


def test_a_new_version_with_another_split_and_option_is_data(tmp_path, monkeypatch):
    """A recipe with a ``test-ood`` split and a new teach option runs through the one
    generator, manifest, verifier, loader and describer, with no code of its own."""
    import dataclasses

    ood = ds.SplitRecipe(
        4,
        (("usb", 1), ("put-down", 1)),
        (5_000_000, 6_000_000),
        goal_cell_codes=(5,),
        teach_options={"tremor_scale": 3.0},
    )
    recipe = dataclasses.replace(
        RECIPE, name="insertion-v2-sketch", splits={**RECIPE.splits, "test-ood": ood}
    )
    monkeypatch.setitem(ds.RECIPES, recipe.name, recipe)
    assert recipe.digest() != RECIPE.digest()
    assert "teach_options" in recipe.to_dict()["splits"]["test-ood"]
    spec = recipe.spec("test-ood", 0, 0)
    assert spec.teach["tremor_scale"] == 3.0 and 5_000_000 <= spec.teach["seed"] < 6_000_000
    dx, dy, _ = spec.teach["goal_offset_m"]
    cell = (int(np.floor(dx / RECIPE.goal_cell_m)), int(np.floor(dy / RECIPE.goal_cell_m)))
    assert (cell[0] + 3 * cell[1]) % 10 == 5
    report = ds.generate(
        recipe.name, "test-ood", out=tmp_path, teach=_teach_with_an_option, generator="synthetic"
    )
    assert report.generated == 4 and report.folder == tmp_path / "test-ood"
    assert ds.verify(report.folder).ok
    demos = ds.load(recipe.name, split="test-ood", data=tmp_path)
    assert [d.metadata["dataset_spec"]["split"] for d in demos] == ["test-ood"] * 4
    assert ds.describe_split(report.folder)["n_demonstrations"] == 4
    assert main(["dataset", "verify", recipe.name, "--data", str(tmp_path)]) == 0
    no_cells = dataclasses.replace(ood, goal_cell_codes=None)
    other = dataclasses.replace(recipe, splits={"test-ood": no_cells})
    with pytest.raises(ValueError, match="'test-ood' needs goal_cell_codes"):
        other.spec("test-ood", 0, 0)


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
        teach=kw.pop("teach", ds.synthetic_teach),
        generator="synthetic",
        progress=False,
        **kw,
    )


def _file_bytes(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if not p.name.startswith(".")}


@pytest.fixture(scope="module")
def cluster():
    """An in-process Dask LocalCluster of 2 worker processes (one thread each, 127.0.0.1)."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        host="127.0.0.1",
        scheduler_kwargs={"dashboard": False},
    ) as local:
        yield local


def test_a_local_cluster_of_two_workers_gives_the_bytes_of_jobs_1(tmp_path, cluster):
    one = _generate(tmp_path / "one", jobs=1)
    two = _generate(tmp_path / "two", scheduler=cluster.scheduler_address)
    assert one.generated == two.generated == 6
    assert one.where == "this process" and cluster.scheduler_address in two.where
    assert _file_bytes(one.folder) == _file_bytes(two.folder)  # the manifest too
    assert one.digest == two.digest
    assert _generate(tmp_path / "three", seed=1).digest != one.digest


def _teach_killing_its_worker_once(task, marker_folder, **kwargs):
    """Kills the worker process the first time it runs for each demonstrator seed."""
    marker = Path(marker_folder) / f"{kwargs['seed']}.died"
    if not marker.exists():
        marker.write_text("x")
        os._exit(3)  # as a segfault in the physics engine would
    return ds.synthetic_teach(task, **kwargs)


def test_a_worker_that_dies_is_replaced_and_no_file_is_lost_or_doubled(tmp_path, cluster):
    import functools

    markers = tmp_path / "markers"
    markers.mkdir()
    teach = functools.partial(_teach_killing_its_worker_once, marker_folder=str(markers))
    report = ds.generate(
        "insertion-v1",
        "test",
        n=3,
        out=tmp_path / "killed",
        teach=teach,
        generator="synthetic",
        scheduler=cluster.scheduler_address,
    )
    assert report.generated == 3 and len(list(markers.iterdir())) == 3  # each died once
    reference = _generate(tmp_path / "clean", n=3)
    assert _file_bytes(report.folder) == _file_bytes(reference.folder)
    assert ds.verify(report.folder).ok


def test_a_scheduler_address_with_nothing_listening_fails_at_once(tmp_path, capsys):
    import socket

    from segdmp._parallel import CONNECT_TIMEOUT_S, ClusterError

    with socket.socket() as probe:  # a free port, closed again: nothing listens there
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    start = time.monotonic()
    with pytest.raises(ClusterError, match=f"no Dask scheduler answers at .*:{port}"):
        _generate(tmp_path, n=2, scheduler=f"tcp://127.0.0.1:{port}")
    assert time.monotonic() - start < CONNECT_TIMEOUT_S + 10
    args = ["dataset", "generate", "insertion-v1", "--split", "test", "--n", "2"]
    args += ["--out", str(tmp_path), "--generator", "synthetic"]
    assert main(args + ["--scheduler", f"tcp://127.0.0.1:{port}"]) == 2
    assert "no Dask scheduler answers" in capsys.readouterr().err
    assert not list((tmp_path / "test").glob("*.npz"))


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
    (folder / ".00001.npz.abc.tmp").write_bytes(b"half a file")  # a killed writer's leftover
    repaired = _generate(tmp_path)
    assert (repaired.generated, repaired.skipped) == (2, 4)
    assert _file_bytes(folder) == reference
    assert not list(folder.glob(".*"))  # no temporary file, no journal once the manifest is
    # growing the split keeps the first files and lists the new ones
    grown = _generate(tmp_path, n=8)
    assert (grown.generated, grown.skipped) == (2, 6)
    assert [e["index"] for e in ds.read_manifest(folder)["demonstrations"]] == list(range(8))


def test_resume_before_a_manifest_rechecks_files_it_did_not_record(tmp_path):
    reference = _file_bytes(_generate(tmp_path / "clean", n=3).folder)
    folder = tmp_path / "test"
    folder.mkdir()
    # an edited demonstration of the right spec, copied in before any manifest or journal
    demo = Demonstration.load(tmp_path / "clean" / "test" / "00001.npz")
    edited = demo.replace(force_N=demo.force_N * 2.0)
    edited.save(folder / "00001.npz")
    report = _generate(tmp_path, n=3)
    assert (report.generated, report.skipped) == (3, 0)  # made again, not trusted
    assert _file_bytes(folder) == reference


def test_regenerating_with_other_bytes_keeps_the_published_manifest(tmp_path, capsys):
    from segdmp.datasets._manifest import write_manifest

    folder = _generate(tmp_path, n=4).folder
    published = ds.read_manifest(folder)
    # the published record says 00001.npz had other bytes (as made in another environment)
    published["files"][1]["sha256"] = "0" * 64
    write_manifest(folder, published)
    before = (folder / "manifest.json").read_bytes()
    (folder / "00001.npz").unlink()
    report = _generate(tmp_path, n=4)
    assert report.differ_from_published == ("00001.npz",)
    assert (folder / "manifest.json").read_bytes() == before  # the published record stays
    again = _generate(tmp_path, n=4)  # the journal keeps what was made: nothing to redo
    assert (again.generated, again.skipped) == (0, 4)
    verified = ds.verify(folder)
    assert verified.verdict.startswith("same demonstrations within tolerance")
    (check,) = [c for c in verified.checks if c.status != ds.SAME_BYTES]
    assert check.name == "00001.npz" and check.status == ds.WITHIN_TOLERANCE
    # the command says so, and its exit status is verify's (3: within tolerance)
    args = ["dataset", "generate", "insertion-v1", "--split", "test", "--n", "2"]
    args += ["--out", str(tmp_path), "--generator", "synthetic"]
    assert main(args) == 3
    out = capsys.readouterr().out
    assert "1 file(s) have other bytes than the published manifest" in out
    assert "00001.npz: other bytes, the same summary: within tolerance" in out
    assert "2 listed demonstrations not compared" in out


def test_regenerating_part_of_a_split_keeps_its_published_entries(tmp_path):
    folder = _generate(tmp_path, n=4).folder
    before = (folder / "manifest.json").read_bytes()
    for name in ("00000.npz", "00002.npz", "00003.npz"):
        (folder / name).unlink()
    report = _generate(tmp_path, n=2)  # only the first two files
    assert (report.generated, report.skipped) == (1, 1)
    assert (folder / "manifest.json").read_bytes() == before
    assert ds.verify(folder).verdict == "missing files"  # 00002 and 00003 are still missing


def test_verify_data_compares_with_the_published_split(tmp_path, monkeypatch, capsys):
    import shutil

    from segdmp import _paths

    published_root = tmp_path / "datasets"
    _generate(published_root / "insertion-v1", n=2)
    monkeypatch.setattr(_paths, "datasets_dir", lambda: published_root)
    same = tmp_path / "same"
    shutil.copytree(published_root / "insertion-v1" / "test", same / "test")
    assert main(["dataset", "verify", "insertion-v1", "--data", str(same)]) == 0
    out = capsys.readouterr().out
    assert "same bytes" in out and "the same as the published one" in out
    # the same split regenerated elsewhere with other bytes (consistent with its own manifest)
    from segdmp.datasets._manifest import write_manifest

    changed = ds.read_manifest(same / "test")
    demo = Demonstration.load(same / "test" / "00000.npz")
    n = demo.n_samples
    demo.slice(0, n - 3).save(same / "test" / "00000.npz")  # 3 samples shorter
    changed["files"][0]["sha256"] = ds.file_sha256(same / "test" / "00000.npz")
    write_manifest(same / "test", changed)
    assert main(["dataset", "verify", "insertion-v1", "--data", str(same)]) == 3
    out = capsys.readouterr().out
    assert f"00000.npz: {n - 3} samples, published {n}: within tolerance" in out
    assert "other than the published one" in out
    # another seed is another split, not a regeneration: checked against its own manifest
    _generate(tmp_path / "other", n=2, seed=1)
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path / "other")]) == 0


def test_verify_names_what_differs_beyond_tolerance(tmp_path, capsys):
    folder = _generate(tmp_path, n=3).folder
    manifest = ds.read_manifest(folder)
    kinds = {e["index"]: e["summary"]["n_insertions"] for e in manifest["demonstrations"]}
    index = next(i for i, k in kinds.items() if k == 1)
    path = folder / f"{index:05d}.npz"
    demo = Demonstration.load(path)
    demo.replace(insertion_intervals=np.zeros((0, 2), dtype=np.int64)).save(path)
    report = ds.verify(folder)
    assert report.verdict == ds.DIFFERENT
    (check,) = [c for c in report.checks if c.status != ds.SAME_BYTES]
    assert "n_insertions 0 vs 1: different" in check.reasons
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert f"{path.name}: n_insertions 0 vs 1: different" in out and "environment:" in out


def test_summaries_within_and_beyond_tolerance():
    published = {
        "task": "usb",
        "n_samples": 3538,
        "n_insertions": 1,
        "insertion_intervals": [[1200, 1700]],
        "success": True,
        "failure": None,
        "final_depth_mm": 12.01,
        "peak_force_N": 5.302,
    }
    assert ds.compare_summaries(published, published) == (ds.WITHIN_TOLERANCE, [])
    made = dict(published, n_samples=3539, peak_force_N=5.565, insertion_intervals=[[1203, 1701]])
    verdict, reasons = ds.compare_summaries(made, published)
    assert verdict == ds.WITHIN_TOLERANCE
    assert "3539 samples, published 3538: within tolerance" in reasons
    for change in (
        {"success": False},
        {"n_insertions": 0},
        {"final_depth_mm": 4.0},
        {"insertion_intervals": [[1200, 2400]]},
        {"n_samples": 5000},
        {"peak_force_N": 40.0},
    ):
        assert ds.compare_summaries(dict(published, **change), published)[0] == ds.DIFFERENT
    # a first-format manifest records only task, n_samples and n_insertions
    old = {"task": "usb", "n_samples": 3538, "n_insertions": 1}
    assert ds.compare_summaries(made, old) == (
        ds.WITHIN_TOLERANCE,
        ["3539 samples, published 3538: within tolerance"],
    )


def test_the_shipped_first_format_manifests_are_read():
    from segdmp._paths import datasets_dir

    for folder in (datasets_dir() / "insertion-v1" / "test", datasets_dir() / "pick-place-v1"):
        manifest = ds.read_manifest(folder)
        assert manifest["format"] == "segdmp-dataset-manifest/2"
        names = [f["file"] for f in manifest["files"]]
        assert [n for d in manifest["demonstrations"] for n in d["files"]] == names
        assert all(f["kind"] in ("npz", "csv") for f in manifest["files"])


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
        _generate(tmp_path, teach=_teach_interrupted_on_third_call)
    folder = tmp_path / "test"
    names = sorted(p.name for p in folder.iterdir())
    assert names == [".generation-journal.jsonl", "00000.npz", "00001.npz"]  # no manifest
    for name in names[1:]:
        Demonstration.load(folder / name)
    resumed = _generate(tmp_path)
    assert (resumed.generated, resumed.skipped) == (4, 2)
    assert _file_bytes(folder) == _file_bytes(_generate(tmp_path / "clean").folder)


def _slow_teach(task, **kwargs):
    time.sleep(0.4)
    return ds.synthetic_teach(task, **kwargs)


def _slow_generation(out: str) -> None:
    """Run in a child process by the Ctrl-C and SIGTERM tests: a local cluster of 2 workers."""
    _generate(out, n=40, jobs=2, teach=_slow_teach)


def _start_slow_generation(tmp_path):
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
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(folder.glob("*.npz"))) < 2:
        time.sleep(0.1)
    return child, folder


def _descendants(pid: int) -> list[int]:
    import psutil

    return [p.pid for p in psutil.Process(pid).children(recursive=True)]


def _alive(pids: list[int]) -> list[int]:
    import psutil

    alive = []
    for pid in pids:
        try:
            if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                alive.append(pid)
        except psutil.NoSuchProcess:
            pass
    return alive


def _assert_only_whole_files(folder, total):
    names = sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))
    assert 2 <= len(names) < total and all(n.endswith(".npz") for n in names)  # no manifest
    assert not list(folder.glob(".*.tmp"))
    resumed = _generate(folder.parent, n=total)
    assert resumed.skipped == len(names) and resumed.generated == total - len(names)


def test_ctrl_c_stops_parallel_generation_promptly_and_cleanly(tmp_path):
    child, folder = _start_slow_generation(tmp_path)
    workers = _descendants(child.pid)
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode != 0 and "KeyboardInterrupt" in err
    deadline = time.monotonic() + 30
    while _alive(workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _alive(workers)
    _assert_only_whole_files(folder, 40)


def test_sigterm_to_the_parent_leaves_no_worker_running(tmp_path):
    child, folder = _start_slow_generation(tmp_path)
    workers = _descendants(child.pid)
    assert workers  # the local cluster's worker processes
    child.send_signal(signal.SIGTERM)
    child.communicate(timeout=60)
    assert child.returncode != 0
    deadline = time.monotonic() + 30
    while _alive(workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _alive(workers)
    written = sorted(p.name for p in folder.glob("*.npz"))
    time.sleep(1.0)
    assert sorted(p.name for p in folder.glob("*.npz")) == written  # nobody writes any more
    _assert_only_whole_files(folder, 40)


def test_generate_checks_its_arguments(tmp_path):
    with pytest.raises(ValueError, match=r"n must be an integer in \[1, 100000\]"):
        _generate(tmp_path, n=0)
    start = time.monotonic()
    with pytest.raises(ValueError, match=r"n must be an integer in \[1, 100000\]"):
        _generate(tmp_path, n=100_000_000)
    with pytest.raises(ValueError, match=r"n must be an integer in \[1, 11\]"):
        ds.generate("pick-place-v1", "all", n=12, out=tmp_path / "pp")
    assert time.monotonic() - start < 1.0  # at once, before any spec is built
    with pytest.raises(ds.DatasetError, match="cannot write the dataset there"):
        _generate("/proc/segdmp-data", n=1)
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    with pytest.raises(ds.DatasetError, match="cannot write the dataset there"):
        _generate(blocker, n=1)


def test_teach_without_labels_is_refused(tmp_path):
    with pytest.raises(DemonstrationError, match="insertion_intervals"):
        _generate(tmp_path, n=1, teach=_teach_without_labels)


def _teach_without_labels(task, **kwargs):
    return ds.synthetic_teach(task, **kwargs).replace(insertion_intervals=None)


@pytest.mark.slow
def test_regenerating_the_published_test_split_under_the_lock_gives_its_bytes(tmp_path):
    import shutil

    from segdmp import sim
    from segdmp._environment import provenance_differences
    from segdmp._paths import datasets_dir

    assert set(RECIPE.tasks) <= set(sim.TASKS)
    published = datasets_dir() / "insertion-v1" / "test"
    (tmp_path / "test").mkdir()
    shutil.copy(published / "manifest.json", tmp_path / "test" / "manifest.json")
    report = ds.generate("insertion-v1", "test", n=2, out=tmp_path, progress=False)
    assert report.generated == 2
    manifest = ds.read_manifest(report.folder)
    assert manifest["generator"] == "segdmp.sim"
    differences = provenance_differences(manifest["environment"])
    if not differences:  # the lock, on the platform that made it: bit for bit
        assert report.differ_from_published == ()
        for name in ("00000.npz", "00001.npz"):
            assert (tmp_path / "test" / name).read_bytes() == (published / name).read_bytes()
    else:  # elsewhere: the same demonstrations within tolerance
        checks = [
            c for c in ds.verify(report.folder).checks if c.name in ("00000.npz", "00001.npz")
        ]
        assert len(checks) == 2
        assert all(c.status in (ds.SAME_BYTES, ds.WITHIN_TOLERANCE) for c in checks), (
            differences,
            [c.reasons for c in checks],
        )
    demo = Demonstration.load(tmp_path / "test" / "00000.npz")
    spec = ds.demonstration_spec(RECIPE, "test", 0, 0)
    assert demo.metadata["dataset_spec"] == spec.to_dict()
    assert demo.metadata["task"] == spec.task
    assert len(demo.insertion_intervals) == (1 if spec.task in RECIPE.insertion_tasks else 0)
    assert demo.cnn_signals().shape == (demo.n_samples, 9)
    if not differences:
        assert manifest["demonstrations"][0]["summary"] == ds.demonstration_summary(demo)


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
    for entry in manifest["demonstrations"]:
        summary = entry["summary"]
        assert summary["n_insertions"] == (1 if summary["task"] in RECIPE.insertion_tasks else 0)
        assert summary == ds.demonstration_summary(ds.load(data=split_folder)[entry["index"]])
    assert set(manifest["environment"]) >= {"python", "platform", "packages"}


def test_verify_names_missing_and_damaged_files(split_folder):
    assert ds.verify(split_folder).ok
    (split_folder / "00001.npz").unlink()
    data = (split_folder / "00003.npz").read_bytes()
    (split_folder / "00003.npz").write_bytes(b"x" + data[1:])  # damaged
    (split_folder / "99999.npz").write_bytes(b"")
    report = ds.verify(split_folder)
    assert not report.ok and report.verdict == ds.DIFFERENT
    assert report.missing == ["00001.npz"]
    assert [c.name for c in report.checks if c.status == ds.DIFFERENT] == ["00003.npz"]
    assert report.unlisted == ["99999.npz"]
    assert "00003.npz: unreadable" in report.summary()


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
    args += ["--out", str(tmp_path), "--generator", "synthetic", "--no-progress"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "generated 3" in out and "the full split (96) would take" in out
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path)]) == 0
    assert "same bytes" in capsys.readouterr().out
    (tmp_path / "val" / "00000.npz").write_bytes(b"changed")
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path)]) == 1
    assert "00000.npz: unreadable" in capsys.readouterr().out


def test_cli_verify_says_a_split_published_as_checksums_only_is_absent(tmp_path, capsys):
    _generate(tmp_path, n=2)
    for path in (tmp_path / "test").glob("*.npz"):
        path.unlink()
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "not on disk (published as checksums only, 2 demonstrations)" in out
    assert "segdmp dataset generate insertion-v1 --split test --jobs 2 --into-kit" in out


def test_cli_verify_help_documents_the_exit_status(capsys):
    with pytest.raises(SystemExit):
        main(["dataset", "verify", "--help"])
    text = capsys.readouterr().out
    for line in (
        "0  every split checked is the same bytes",
        "3  same demonstrations within",
        "1  a",
    ):
        assert line in text


def test_cli_errors_are_one_line(tmp_path, capsys):
    args = ["dataset", "generate", "insertion-v1", "--split", "test", "--generator", "synthetic"]
    with pytest.raises(SystemExit):  # neither --out nor --into-kit: refused by the parser
        main(args)
    assert "one of the arguments --out --into-kit is required" in capsys.readouterr().err
    assert main(args + ["--into-kit"]) == 2
    assert "synthetic writes outside the kit's datasets/" in capsys.readouterr().err
    assert main(["dataset", "generate", "insertion-v1", "--out", str(tmp_path)]) == 2
    assert "--split is required" in capsys.readouterr().err
    for bad in (["--n", "100000000"], ["--n", "0"], ["--jobs", "0"], ["--seed", "-1"]):
        with pytest.raises(SystemExit):
            main(args + ["--out", str(tmp_path), *bad])
        assert "must be in [" in capsys.readouterr().err
    assert main(args + ["--out", "/proc/segdmp-x"]) == 2
    assert "cannot write the dataset there" in capsys.readouterr().err
    assert main(["dataset", "verify", "insertion-v1", "--data", str(tmp_path)]) == 2
    assert "nothing to verify" in capsys.readouterr().err
    assert main(["dataset", "verify", "no-such-set"]) == 2
    assert main(["dataset", "verify", "insertion-v1", "--split", "holdout"]) == 2
    assert "no split 'holdout'" in capsys.readouterr().err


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
    damaged.write_bytes(b"x" + damaged.read_bytes()[1:])
    capsys.readouterr()
    assert main(["dataset", "verify", "pick-place-v1", "--data", str(copy)]) == 1
    assert f"npz/{damaged.name}: unreadable" in capsys.readouterr().out
