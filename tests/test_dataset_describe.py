"""``segdmp.datasets.describe_split`` and ``segdmp dataset describe``, on small synthetic sets.

The shipped datasets are regenerated from time to time, so nothing here reads ``datasets/``:
every split is made in a temporary folder by the synthetic demonstrator.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter

import numpy as np
import pytest

import segdmp.datasets as ds
from segdmp.cli import main
from segdmp.data import SAMPLE_RATE_HZ
from segdmp.datasets._manifest import write_manifest

N_VAL = 8  # one demonstration of every task but one, and a second of the first (val cycle 14)
WINDOW_SAMPLES, STRIDE_SAMPLES = 1000, 10  # paper Sec. IV-A


def _teach_with_outcome(task, seed=0, **kwargs):
    """The synthetic demonstrator plus the teaching outcome and wiggles the simulator records."""
    demo = ds.synthetic_teach(task, seed=seed, **kwargs)
    metadata = dict(demo.metadata, outcome={"success": seed % 3 != 0}, wiggles=seed % 4)
    return demo.replace(metadata=metadata)


def _generate(root, split, n):
    return ds.generate(
        "insertion-v1",
        split,
        n=n,
        out=root,
        teach=_teach_with_outcome,
        generator="synthetic",
        progress=False,
    ).folder


@pytest.fixture()
def dataset_root(tmp_path):
    """``tmp/val`` with N_VAL demonstrations and ``tmp/test`` with 2."""
    _generate(tmp_path, "val", N_VAL)
    _generate(tmp_path, "test", 2)
    return tmp_path


def _eq15_counts_by_hand(n_samples, intervals):
    """Eq. 15 labels of every window of one demonstration, counted with plain Python."""
    length = max(n_samples, WINDOW_SAMPLES)
    while (length - WINDOW_SAMPLES) % STRIDE_SAMPLES:
        length += 1  # the end padding of segdmp.cnn._windows
    counts = Counter()
    for start in range(0, length - WINDOW_SAMPLES + 1, STRIDE_SAMPLES):
        best = 0.0
        for first, end in intervals:
            overlap = min(start + WINDOW_SAMPLES, end) - max(start, first)
            best = max(best, max(overlap, 0) / (end - first))
        counts["positive" if best >= 0.7 else "negative" if best <= 0.3 else "undefined"] += 1
    return counts


def test_facts_equal_an_independent_recomputation(dataset_root):
    folder = dataset_root / "val"
    facts = ds.describe_split(folder)
    demos = ds.load_folder(folder)
    manifest = ds.read_manifest(folder)

    assert facts["dataset"] == "insertion-v1" and facts["split"] == "val"
    assert facts["on_disk"] is True and facts["n_missing"] == 0
    assert facts["n_demonstrations"] == facts["n_files"] == N_VAL
    assert facts["bytes_on_disk"] == sum(p.stat().st_size for p in folder.glob("*.npz"))
    assert facts["bytes_listed"] == facts["bytes_on_disk"]
    assert facts["digest"] == manifest["digest"]
    assert facts["by_task"] == dict(Counter(d.metadata["task"] for d in demos))
    assert sum(facts["by_task"].values()) == N_VAL and len(facts["by_task"]) > 2

    intervals = [
        [] if d.insertion_intervals is None else d.insertion_intervals.tolist() for d in demos
    ]
    assert facts["with_insertion"] == sum(len(iv) > 0 for iv in intervals)
    assert 0 < facts["with_insertion"] < N_VAL  # both kinds of task are present
    assert facts["n_insertions"] == sum(len(iv) for iv in intervals)

    durations_s = [d.t_s[-1] - d.t_s[0] for d in demos]
    assert facts["duration_s"] == {
        "min": round(min(durations_s), 3),
        "median": round(float(np.median(durations_s)), 3),
        "max": round(max(durations_s), 3),
    }
    lengths_s = [(e - s) / SAMPLE_RATE_HZ for iv in intervals for s, e in iv]
    assert facts["insertion_duration_s"] == {
        "min": round(min(lengths_s), 3),
        "median": round(float(np.median(lengths_s)), 3),
        "p90": round(float(np.percentile(lengths_s, 90)), 3),
        "max": round(max(lengths_s), 3),
    }

    seeds = [d.metadata["seed"] for d in demos]
    successes = sum(s % 3 != 0 for s in seeds)
    assert facts["teaching_success_rate"] == round(successes / N_VAL, 4)
    assert facts["wiggles"] == round(float(np.mean([s % 4 for s in seeds])), 3)

    expected = Counter()
    for demo, iv in zip(demos, intervals, strict=True):
        expected += _eq15_counts_by_hand(demo.n_samples, iv)
    assert facts["windows"] == {k: expected[k] for k in ("positive", "negative", "undefined")}
    assert facts["windows"]["positive"] > 0 and facts["windows"]["undefined"] > 0

    json.dumps(facts)  # JSON-friendly
    in_memory = ds.describe_split(demos)
    for key in ("by_task", "duration_s", "insertion_duration_s", "windows", "wiggles"):
        assert in_memory[key] == facts[key]


def test_split_without_its_files_reports_the_manifest(dataset_root):
    folder = dataset_root / "val"
    on_disk = ds.describe_split(folder)
    (folder / "00003.npz").unlink()
    partly = ds.describe_split(folder)
    assert partly["on_disk"] is False and partly["n_missing"] == 1
    assert partly["bytes_on_disk"] < on_disk["bytes_on_disk"]

    for path in folder.glob("*.npz"):  # as a split published as checksums only
        path.unlink()
    facts = ds.describe_split(folder)
    assert facts["on_disk"] is False
    assert facts["n_demonstrations"] == facts["n_missing"] == N_VAL
    assert facts["bytes_on_disk"] == 0 and facts["bytes_listed"] == on_disk["bytes_listed"]
    assert facts["by_task"] == on_disk["by_task"]  # the manifest records each file's task
    assert facts["with_insertion"] == on_disk["with_insertion"]
    for needs_data in ("duration_s", "insertion_duration_s", "windows", "teaching_success_rate"):
        assert needs_data not in facts


def test_changed_file_is_refused(dataset_root):
    path = dataset_root / "val" / "00001.npz"
    path.write_bytes(path.read_bytes() + b"\0")
    with pytest.raises(ds.DatasetError, match="00001.npz: sha256 differs"):
        ds.describe_split(dataset_root / "val")


def test_pick_place_layout_is_one_split(tmp_path):
    """A ``pick-place-v1``-shaped folder (``npz/``, ``csv/``, one manifest) is split "all"."""
    files = []
    for index in range(2):
        demo = _teach_with_outcome("pick-place", seed=index + 1)
        npz, csv = tmp_path / "npz" / f"demo0{index + 1}.npz", tmp_path / "csv" / f"d{index}.csv"
        demo.save(npz)
        csv.parent.mkdir(exist_ok=True)
        csv.write_text("timestamp,x\n0.0,0.1\n")
        for kind, path in (("npz", npz), ("csv", csv)):
            files.append(
                {
                    "file": f"{kind}/{path.name}",
                    "sha256": ds.file_sha256(path),
                    "bytes": path.stat().st_size,
                    "kind": kind,
                    "index": index,
                }
            )
    header = {"dataset": "pick-place-v1", "split": "all", "seed": 0, "recipe_digest": "x"}
    demonstrations = [
        {
            "index": index,
            "spec": None,
            "summary": {"task": "pick-place", "n_insertions": 0},
            "files": [f["file"] for f in files if f["index"] == index],
        }
        for index in range(2)
    ]
    manifest = dict(header, generator="segdmp.sim", files=files, demonstrations=demonstrations)
    write_manifest(tmp_path, manifest)
    facts = ds.describe_split(tmp_path)
    assert facts["split"] == "all" and facts["on_disk"] is True
    assert facts["n_demonstrations"] == 2 and facts["n_files"] == 4
    assert facts["bytes_on_disk"] == sum(e["bytes"] for e in files)
    assert facts["by_task"] == {"pick-place": 2} and facts["with_insertion"] == 0
    assert facts["windows"]["positive"] == facts["windows"]["undefined"] == 0
    assert facts["teaching_success_rate"] == 1.0

    capture = subprocess.run(
        [sys.executable, "-m", "segdmp", "dataset", "describe", "pick-place-v1"]
        + ["--data", str(tmp_path), "--json", "--no-progress"],
        capture_output=True,
        text=True,
    )
    assert capture.returncode == 0, capture.stderr
    (printed,) = json.loads(capture.stdout)
    assert printed["windows"] == facts["windows"]


def test_cli_json_and_table(dataset_root, capsys):
    for path in (dataset_root / "test").glob("*.npz"):
        path.unlink()
    args = ["dataset", "describe", "insertion-v1", "--data", str(dataset_root), "--no-progress"]
    assert main(args + ["--json"]) == 0
    val, test = json.loads(capsys.readouterr().out)
    assert (val["split"], test["split"]) == ("val", "test")
    keys = {
        "split",
        "n_demonstrations",
        "bytes_on_disk",
        "n_missing",
        "duration_s",
        "by_task",
        "with_insertion",
        "insertion_duration_s",
        "teaching_success_rate",
        "wiggles",
        "windows",
    }
    assert keys <= set(val)
    assert val == ds.describe_split(dataset_root / "val")
    assert test["on_disk"] is False and test["n_missing"] == 2 and "windows" not in test

    assert main(args + ["--split", "val"]) == 0
    table = capsys.readouterr().out
    windows = val["windows"]
    assert table.startswith("insertion-v1/val")
    assert f"{windows['positive']} positive, {windows['negative']} negative" in table
    assert f"demonstrations      {N_VAL}" in table and "insertion-v1/test" not in table
    assert main(args[:-1] + ["--data", str(dataset_root / "test")]) == 0  # a split folder
    assert "NOT ON DISK: 2 of 2 files missing" in capsys.readouterr().out


def test_cli_errors_are_one_line(tmp_path, capsys):
    assert main(["dataset", "describe", "no-such-set"]) == 2
    assert "unknown dataset 'no-such-set'" in capsys.readouterr().err
    assert main(["dataset", "describe", "insertion-v1", "--data", str(tmp_path)]) == 2
    assert "nothing to describe" in capsys.readouterr().err
    args = ["dataset", "describe", "insertion-v1", "--data", str(tmp_path), "--split", "val"]
    assert main(args) == 2
    assert "no manifest" in capsys.readouterr().err
    assert main(["dataset", "describe", "pick-place-v1", "--split", "val"]) == 2
    assert "pick-place-v1 has no split 'val'; its splits are ['all']" in capsys.readouterr().err
    assert main(["dataset", "describe", "insertion-v1", "--split", "bogus"]) == 2
