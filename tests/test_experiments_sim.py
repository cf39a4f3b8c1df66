"""The paper's method in the cell: the pipeline command and a reduced Experiment 2."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from segdmp.experiments import run_generalization


@pytest.fixture(scope="module")
def generalization():
    return run_generalization(task="usb", seed=0, offsets_mm=(0.0, 10.0), axes=("x",))


def test_generalization_records(generalization):
    _, records = generalization
    rows = [r.to_dict() for r in records]
    assert {(r["method"], r["offset_mm"]) for r in rows} == {
        ("regular", 0.0),
        ("regular", 10.0),
        ("segmented", 0.0),
        ("segmented", 10.0),
    }
    assert set(rows[0]) >= {
        "axis",
        "offset_mm",
        "method",
        "success",
        "insertion_path_error_mm",
        "peak_force_N",
    }
    json.dumps(rows)  # JSON-friendly


def test_segmented_keeps_the_insertion_where_regular_does_not(generalization):
    _, records = generalization
    by = {(r.method, r.offset_mm): r for r in records}
    for offset in (0.0, 10.0):
        assert by[("segmented", offset)].success
        assert by[("segmented", offset)].insertion_path_error_mm < 1.0
    # The regular DMP reaches the moved insertion end through its ramped goal, so during the
    # insertion it strays further from the moved demonstration than the rigidly moved segment.
    assert (
        by[("regular", 10.0)].insertion_path_error_mm
        > by[("segmented", 10.0)].insertion_path_error_mm
    )


def test_regular_baseline_aims_at_the_insertion_end(generalization):
    import numpy as np

    from segdmp.experiments import learn_regular
    from segdmp.segment import segment_task

    demo, _ = generalization
    segmentation = segment_task(demo)
    regular = learn_regular(demo, segmentation)
    # Its first segment ends where the demonstrator released the part in the socket...
    release = segmentation.release_index
    assert segmentation.phases["insertion"][1] == release
    np.testing.assert_allclose(regular.dmp.goals[0], demo.pose[release], atol=1e-9)
    # ...moved with the target, and the retraction starts from there.
    offset = np.array([0.01, -0.005, 0.0])
    moved = regular.generalized(offset)
    np.testing.assert_allclose(moved.dmp.goals[0, :3], demo.position_m[release] + offset)
    np.testing.assert_allclose(moved.dmp.system.starts[1], moved.dmp.system.goals[0])
    rollout = moved.rollout()
    end_s = moved.phase_windows_s()["insertion"][1]
    at_end = int(np.argmin(np.abs(rollout.t - end_s)))
    np.testing.assert_allclose(
        rollout.positions[at_end], demo.position_m[release] + offset, atol=2e-3
    )


def test_shipped_sweep_is_what_the_code_computes(generalization):
    # notebook 05 loads the shipped Experiment 2 sweep: in the environment that made it (the
    # lock, this platform) its rows at the offsets run here are exactly what the code gives;
    # elsewhere the outcomes and path errors agree within the stated tolerance
    from segdmp._paths import assets_dir
    from segdmp.experiments import compare_with_report, read_generalization_report

    report = read_generalization_report(assets_dir() / "results" / "generalization-usb.json")
    assert report["task"] == "usb" and report["seed"] == 0 and report["force_control"]
    assert set(report["provenance"]["packages"]) >= {"numpy", "pybullet"}
    _, records = generalization
    differences, environment = compare_with_report(records, report)
    assert differences == [], (differences, environment)


@pytest.mark.slow
def test_pipeline_command_prints_a_summary(tmp_path):
    out = tmp_path / "pipeline"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "segdmp",
            "pipeline",
            "--task",
            "usb",
            "--offset-mm",
            "10",
            "0",
            "--out",
            str(out),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    summary = json.loads(result.stdout)
    assert summary["success"] is True and summary["failure"] is None
    assert summary["detector"] == "cnn"  # the shipped weights found the insertion
    assert list(summary["phases"]) == [
        "initial_approach",
        "pickup",
        "insertion_approach",
        "insertion",
        "retraction",
    ]
    assert summary["peak_force_N"] > 0
    for name in ("summary.json", "phases.png", "paths.png", "execution.html"):
        assert (out / name).is_file(), name
    # The execution page: a title, a caption and the path coloured by the primitive's phases.
    page = (out / "execution.html").read_text()
    overlay = page[page.index('<div id="segdmp-overlay"') :]
    assert "Segmented DMP executed: usb" in overlay and 'id="segdmp-caption"' in overlay
    for phase in ("initial approach", "pickup", "insertion approach", "insertion", "retraction"):
        assert f"</span>{phase}</li>" in overlay, phase
    assert json.loads((out / "summary.json").read_text())["phases"] == summary["phases"]


def test_pipeline_refuses_a_task_without_insertion(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "segdmp",
            "pipeline",
            "--task",
            "pick-place",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2 and "has no insertion" in result.stderr


def test_pipeline_with_the_approach_point_by_height():
    from segdmp.experiments import run_pipeline

    result = run_pipeline(
        "usb", detector="ground-truth", render=False, approach_rule="height", offset_m=(0.005, 0, 0)
    )
    summary = result.summary()
    assert summary["approach_rule"] == "height"
    z = result.demo.position_m[:, 2]
    start, end = result.segmentation.phases["insertion"]
    assert summary["approach_point_index"] == start
    assert z[start] - z[end] >= 0.05 > z[start + 1] - z[end]
    assert summary["success"], summary["execution"]


@pytest.fixture(scope="module")
def usb_height_primitive():
    from segdmp import sim
    from segdmp.experiments import learn_segmented_height
    from segdmp.segment import segment_task

    demo = sim.teach("usb", seed=0)
    return learn_segmented_height(demo, segment_task(demo))


@pytest.fixture(scope="module")
def usb_height_at_its_goal(usb_height_primitive):
    import numpy as np

    from segdmp.experiments import execute_primitive

    return execute_primitive(usb_height_primitive, "usb", np.zeros(3), seed=0)[0]


def test_a_rigidly_moved_insertion_replays_its_contact(
    usb_height_primitive, usb_height_at_its_goal
):
    # Notebook 07: with the insertion moved rigidly, condition (II) repeats (I) in this cell,
    # because the simulated contact does not change when part and socket move together.
    import numpy as np

    from segdmp.experiments import execute_primitive

    here = usb_height_at_its_goal
    moved, _, _ = execute_primitive(
        usb_height_primitive, "usb", np.array([0.012, -0.007, 0.0]), seed=0
    )
    assert here.success and moved.success
    # the part in the fixture's frame, tick by tick from the first contact (measured: 14 um)
    path_here, path_moved = np.asarray(here.insertion_path_m), np.asarray(moved.insertion_path_m)
    assert len(path_here) == len(path_moved)
    assert np.abs(path_here - path_moved).max() < 1e-4
    assert abs(here.peak_force_N - moved.peak_force_N) < 1.0


def test_an_execution_with_a_compliant_grasp_records_it(
    usb_height_primitive, usb_height_at_its_goal
):
    import numpy as np

    from segdmp import sim
    from segdmp.experiments import execute_primitive

    compliant, _, _ = execute_primitive(
        usb_height_primitive, "usb", np.zeros(3), seed=0, grasp=sim.GraspModel(20.0)
    )
    assert usb_height_at_its_goal.recording.metadata["grasp"] == {"force_limit_N": None}
    assert compliant.recording.metadata["grasp"] == {"force_limit_N": 20.0}
    tilted = sim.GraspModel(20.0, tilt_rad=0.05)
    assert sim.CellConfig("usb", grasp=tilted).to_dict()["grasp"] == {
        "force_limit_N": 20.0,
        "tilt_rad": 0.05,
    }
