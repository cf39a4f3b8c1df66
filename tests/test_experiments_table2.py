"""Table II: the Wilson interval, the targets, the summary, resuming, the command line.

Everything but the one test marked slow runs without the simulator: ``run_table2`` takes its
per-demonstration executor as a parameter, and these tests give it a cheap fake.
"""

from __future__ import annotations

import functools
import json
import math

import pytest
import scipy.stats
from hypothesis import given
from hypothesis import strategies as st

from segdmp import sim
from segdmp.cli import main
from segdmp.experiments import (
    COMPLIANT_GRASP_FORCE_LIMIT_N,
    CONDITIONS,
    MAX_GRASP_TILT_DEG,
    METHODS,
    PAPER_CONDITIONS,
    PAPER_TABLE2,
    Table2FileError,
    demonstration_seeds,
    draw_grasp_tilt_deg,
    draw_targets,
    format_table2,
    run_table2,
    summarize_table2,
    wilson_interval,
)
from segdmp.experiments._table2 import MAX_OFFSET_MM, MAX_YAW_DEG
from segdmp.sim import FAILURES


# -- the Wilson interval -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("k", "n", "expected"),
    # Wilson 95 % intervals as tabulated for these counts (e.g. Brown, Cai & DasGupta 2001;
    # the closed forms at 0 and n: z^2 / (n + z^2) and its complement).
    [(0, 10, (0.0, 0.2775)), (10, 10, (0.7225, 1.0)), (5, 10, (0.2366, 0.7634))],
)
def test_wilson_known_values(k, n, expected):
    assert wilson_interval(k, n) == pytest.approx(expected, abs=1e-4)


@pytest.mark.parametrize(("k", "n"), [(0, 1), (1, 3), (7, 20), (19, 20), (27, 27), (55, 58)])
def test_wilson_matches_scipy(k, n):
    ref = scipy.stats.binomtest(k, n).proportion_ci(0.95, method="wilson")
    z = scipy.stats.norm.ppf(0.975)
    assert wilson_interval(k, n, z) == pytest.approx((ref.low, ref.high), abs=1e-12)


def test_wilson_is_monotonic_in_successes_and_narrows_with_trials():
    bounds = [wilson_interval(k, 20) for k in range(21)]
    lows, highs = zip(*bounds, strict=True)
    assert all(a < b for a, b in zip(lows[1:], lows[2:], strict=False))
    assert all(a < b for a, b in zip(highs, highs[1:-1], strict=False))
    assert lows[0] == 0.0 and highs[-1] == 1.0
    width = [h - lo for lo, h in (wilson_interval(n // 2, n) for n in (10, 40, 160))]
    assert width[0] > width[1] > width[2]


def test_wilson_refuses_impossible_counts():
    assert wilson_interval(0, 0) == (0.0, 1.0)
    for k, n in ((-1, 3), (4, 3), (1.5, 3)):
        with pytest.raises(ValueError):
            wilson_interval(k, n)
    with pytest.raises(ValueError):
        wilson_interval(1, 3, z=0.0)


@given(st.integers(1, 2000).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))))
def test_wilson_invariants(counts):
    k, n = counts
    low, high = wilson_interval(k, n)
    assert 0.0 <= low <= k / n <= high <= 1.0
    # Swapping successes and failures mirrors the interval.
    mirrored = wilson_interval(n - k, n)
    assert (1 - mirrored[1], 1 - mirrored[0]) == pytest.approx((low, high), abs=1e-12)
    # A wider confidence gives a wider interval.
    wide = wilson_interval(k, n, z=2.58)
    assert wide[0] <= low + 1e-15 and wide[1] >= high - 1e-15


# -- seeds and targets ---------------------------------------------------------------------------
def test_demonstrator_seeds_are_deterministic_distinct_and_per_task():
    usb = demonstration_seeds(0, "usb", 20)
    assert usb == demonstration_seeds(0, "usb", 20)
    assert demonstration_seeds(0, "usb", 5) == usb[:5]
    assert len(set(usb)) == 20 and all(0 <= s < 2**31 for s in usb)
    assert set(usb).isdisjoint(demonstration_seeds(0, "pipe", 20))
    assert set(usb).isdisjoint(demonstration_seeds(1, "usb", 20))


@given(st.integers(0, 2**31 - 1))
def test_targets_lie_within_the_bounds_and_follow_the_seed(seed):
    targets = draw_targets(seed)
    assert set(targets) == set(CONDITIONS)
    assert targets["original"] == ((0.0, 0.0), 0.0)
    assert targets["position"][1] == 0.0
    # the grasp conditions meet (III)'s target: the grasp is the only difference
    assert targets["compliant-grasp"] == targets["position+rotation"]
    assert targets["tilted-grasp"] == targets["position+rotation"]
    assert abs(draw_grasp_tilt_deg(seed)) <= MAX_GRASP_TILT_DEG
    for condition in ("position", "position+rotation"):
        (dx, dy), yaw = targets[condition]
        assert math.hypot(dx, dy) <= MAX_OFFSET_MM
        assert abs(yaw) <= MAX_YAW_DEG
    assert draw_targets(seed) == targets


def test_targets_spread_over_the_disc_and_the_yaw_range():
    drawn = [draw_targets(s) for s in range(400)]
    radii = [math.hypot(*t["position"][0]) for t in drawn]
    yaws = [t["position+rotation"][1] for t in drawn]
    assert max(radii) > 0.95 * MAX_OFFSET_MM and min(radii) < 0.2 * MAX_OFFSET_MM
    assert min(yaws) < -0.9 * MAX_YAW_DEG and max(yaws) > 0.9 * MAX_YAW_DEG
    # Uniform over the disc: about a quarter of the draws inside half the radius.
    inner = sum(r < MAX_OFFSET_MM / 2 for r in radii) / len(radii)
    assert 0.18 < inner < 0.32
    tilts = [draw_grasp_tilt_deg(s) for s in range(400)]
    assert min(tilts) < -0.9 * MAX_GRASP_TILT_DEG and max(tilts) > 0.9 * MAX_GRASP_TILT_DEG


# -- the summary ---------------------------------------------------------------------------------
def _record(task, seed, condition, method, success, failure=None):
    return {
        "task": task,
        "demo_seed": seed,
        "condition": condition,
        "method": method,
        "offset_mm": [0.0, 0.0],
        "yaw_deg": 0.0,
        "success": success,
        "failure": None if success else failure,
        "peak_force_N": 10.0,
        "time_to_insert_s": 1.0 if success else None,
    }


def _demo(task, seed, outcomes=None, taught=True):
    """A demonstration dict; ``outcomes[(method, condition)]`` is a failure kind or None."""
    outcomes = outcomes or {}
    records = [
        _record(task, seed, c, m, outcomes.get((m, c)) is None, outcomes.get((m, c)))
        for m in ("regular", "segmented")
        for c in CONDITIONS
    ]
    return {
        "task": task,
        "demo_seed": seed,
        "teaching": {"success": taught, "failure": None if taught else "jammed"},
        "records": records if taught else [],
    }


def _row(summary, task, condition, method):
    (row,) = [
        r
        for r in summary["rows"]
        if (r["task"], r["condition"], r["method"]) == (task, condition, method)
    ]
    return row


def test_summary_counts_rates_intervals_and_failures():
    demos = [
        _demo("usb", 1, {("regular", "position"): "collision"}),
        _demo("usb", 2, {("regular", "position"): "jammed", ("segmented", "position"): "jammed"}),
        _demo("usb", 3),
        _demo("usb", 4, taught=False),
        _demo("pipe", 5, {("segmented", "position+rotation"): "stuck_on_rim"}),
    ]
    summary = summarize_table2(demos)
    assert summary["demonstrations"] == {"usb": 4, "pipe": 1}
    assert summary["teaching_failures"] == {"usb": 1, "pipe": 0}
    row = _row(summary, "usb", "position", "regular")
    assert (row["successes"], row["n"]) == (1, 3)  # the failed teaching is left out
    assert row["rate"] == pytest.approx(1 / 3)
    assert row["wilson_95"] == list(wilson_interval(1, 3))
    assert set(row["failures"]) == set(FAILURES)
    assert row["failures"]["collision"] == 1 and row["failures"]["jammed"] == 1
    assert sum(row["failures"].values()) == row["n"] - row["successes"]
    assert row["paper_rate"] is None  # the paper reports the segmented method only
    segmented = _row(summary, "usb", "position", "segmented")
    assert (segmented["successes"], segmented["n"]) == (2, 3)
    assert segmented["paper_rate"] == PAPER_TABLE2["usb"]["position"]
    pooled = _row(summary, "all", "position+rotation", "segmented")
    assert (pooled["successes"], pooled["n"]) == (3, 4)
    assert pooled["failures"]["stuck_on_rim"] == 1
    assert pooled["paper_rate"] == PAPER_TABLE2["all"]["position+rotation"]
    assert len(summary["rows"]) == 3 * len(CONDITIONS) * 2
    text = format_table2(summary)
    assert "1/3" in text and "teaching failed (left out): usb 1" in text


def test_summary_of_a_task_whose_every_teaching_failed():
    summary = summarize_table2([_demo("ring", 1, taught=False), _demo("usb", 2)])
    row = _row(summary, "ring", "original", "segmented")
    assert (row["successes"], row["n"], row["rate"]) == (0, 0, None)
    assert row["wilson_95"] == [0.0, 1.0]
    assert row["paper_rate"] == 1.0


def test_the_paper_table_is_transcribed_consistently():
    # Each of the paper's rates is a count out of 9 replays at the original goal and 27 (or 26)
    # at each new goal (Sec. V-C.3), four times that for "all", and "Total" pools the counts:
    # a mistyped figure breaks that arithmetic.
    for task, rates in PAPER_TABLE2.items():
        pieces = 4 if task == "all" else 1
        found = []
        for n3 in range(24 * pieces, 27 * pieces + 1):
            n = (9 * pieces, 27 * pieces, n3)
            k = [round(rates[c] * m) for c, m in zip(PAPER_CONDITIONS, n, strict=True)]
            if (
                all(
                    abs(rates[c] - kc / m) < 6e-5
                    for c, kc, m in zip(PAPER_CONDITIONS, k, n, strict=True)
                )
                and abs(rates["total"] - sum(k) / sum(n)) < 6e-5
            ):
                found.append(n3)
        assert found, task


# -- resuming ------------------------------------------------------------------------------------
CALLS: list[tuple[str, int]] = []


def _fake_executor(task, demo_seed, methods, n_kernels, force_control, conditions=CONDITIONS):
    """What ``run_demonstration`` returns, made up from the seed, without the simulator."""
    CALLS.append((task, demo_seed))
    if demo_seed % 5 == 0:
        return {"teaching": {"success": False, "failure": "jammed"}, "records": []}
    records = [
        _record(task, demo_seed, c, m.name, (demo_seed + k) % 3 != 0, "jammed")
        for k, (m, c) in enumerate((m, c) for m in methods for c in conditions)
    ]
    return {"teaching": {"success": True, "failure": None}, "records": records}


def _interrupting_executor(task, demo_seed, methods, n_kernels, force_control, conditions):
    if len(CALLS) == 2:
        raise KeyboardInterrupt
    return _fake_executor(task, demo_seed, methods, n_kernels, force_control, conditions)


@pytest.fixture
def calls():
    CALLS.clear()
    yield CALLS
    CALLS.clear()


def test_a_rerun_reuses_every_file_and_does_no_work(tmp_path, calls):
    first = run_table2(["usb", "pipe"], 2, seed=3, out_dir=tmp_path, executor=_fake_executor)
    assert len(calls) == 4
    files = sorted(p.name for p in (tmp_path / "demonstrations").iterdir())
    assert files == ["pipe-000.json", "pipe-001.json", "usb-000.json", "usb-001.json"]
    assert [(d["task"], d["index"]) for d in first] == [
        ("usb", 0),
        ("usb", 1),
        ("pipe", 0),
        ("pipe", 1),
    ]
    calls.clear()
    again = run_table2(["usb", "pipe"], 2, seed=3, out_dir=tmp_path, executor=_fake_executor)
    assert calls == [] and again == first
    # One file missing: only that demonstration runs.
    (tmp_path / "demonstrations" / "pipe-001.json").unlink()
    third = run_table2(["usb", "pipe"], 2, seed=3, out_dir=tmp_path, executor=_fake_executor)
    assert calls == [("pipe", demonstration_seeds(3, "pipe", 2)[1])] and third == first
    # More demonstrators later: only the new ones run.
    calls.clear()
    run_table2(["usb", "pipe"], 3, seed=3, out_dir=tmp_path, executor=_fake_executor)
    assert len(calls) == 2
    # resume=False recomputes them all.
    calls.clear()
    run_table2(["usb"], 2, seed=3, out_dir=tmp_path, executor=_fake_executor, resume=False)
    assert len(calls) == 2


def test_a_file_of_other_settings_or_damaged_is_refused(tmp_path, calls):
    run_table2(["usb"], 1, seed=3, out_dir=tmp_path, executor=_fake_executor)
    calls.clear()
    with pytest.raises(Table2FileError, match="usb-000.json: demo_seed"):
        run_table2(["usb"], 1, seed=4, out_dir=tmp_path, executor=_fake_executor)
    with pytest.raises(Table2FileError, match="methods"):
        run_table2(["usb"], 1, seed=3, methods=["segmented"], out_dir=tmp_path)
    path = tmp_path / "demonstrations" / "usb-000.json"
    stored = json.loads(path.read_text())
    # a file without the contact breaking threshold was made in Bullet's own contact model
    assert stored["contact_breaking_threshold_m"] == sim.CONTACT_BREAKING_THRESHOLD_M
    legacy = {k: v for k, v in stored.items() if k != "contact_breaking_threshold_m"}
    path.write_text(json.dumps(legacy))
    with pytest.raises(
        Table2FileError, match="contact_breaking_threshold_m is 0.02, this run needs 0.001"
    ):
        run_table2(["usb"], 1, seed=3, out_dir=tmp_path, executor=_fake_executor)
    path.write_text(json.dumps(stored))
    if stored["teaching"]["success"]:
        stored["records"] = stored["records"][:-1]
        path.write_text(json.dumps(stored))
        with pytest.raises(Table2FileError, match="every method and condition"):
            run_table2(["usb"], 1, seed=3, out_dir=tmp_path, executor=_fake_executor)
    path.write_text('{"format": "segdmp-table2-demon')
    with pytest.raises(Table2FileError, match="not a demonstration file"):
        run_table2(["usb"], 1, seed=3, out_dir=tmp_path, executor=_fake_executor)
    assert calls == []


def test_an_interrupted_run_leaves_complete_files_and_resumes(tmp_path, calls):
    with pytest.raises(KeyboardInterrupt):
        run_table2(["usb"], 4, seed=3, out_dir=tmp_path, executor=_interrupting_executor)
    folder = tmp_path / "demonstrations"
    assert sorted(p.name for p in folder.iterdir()) == ["usb-000.json", "usb-001.json"]
    for path in folder.iterdir():
        assert json.loads(path.read_text())["index"] in (0, 1)
    calls.clear()
    run_table2(["usb"], 4, seed=3, out_dir=tmp_path, executor=_fake_executor)
    assert [seed for _, seed in calls] == demonstration_seeds(3, "usb", 4)[2:]


def test_a_failed_teaching_is_kept_and_counted(tmp_path, calls):
    seeds = demonstration_seeds(3, "usb", 40)
    n = next(k for k, s in enumerate(seeds) if s % 5 == 0) + 1  # the first that "fails"
    demos = run_table2(["usb"], n, seed=3, out_dir=tmp_path, executor=_fake_executor)
    assert demos[-1]["teaching"] == {"success": False, "failure": "jammed"}
    assert summarize_table2(demos)["teaching_failures"] == {"usb": 1}


def test_run_table2_refuses_bad_arguments():
    for kwargs, match in (
        ({"tasks": ["pick-place"]}, "not one of"),
        ({"tasks": ["usb", "usb"]}, "twice"),
        ({"n_demonstrations": 0}, ">= 1"),
        ({"n_demonstrations": 1.5}, "integer"),
        ({"methods": ["search"]}, "unknown"),
    ):
        with pytest.raises(ValueError, match=match):
            run_table2(executor=_fake_executor, **kwargs)


def test_methods_travel_to_workers():
    import pickle

    for method in METHODS.values():
        assert pickle.loads(pickle.dumps(method)) == method


def test_a_method_can_be_added_without_changing_the_loop(tmp_path, calls):
    from segdmp.experiments import Method

    third = Method("segmented+search", METHODS["segmented"].learn)
    demos = run_table2(
        ["usb"], 1, seed=3, methods=["regular", third], out_dir=tmp_path, executor=_fake_executor
    )
    if demos[0]["teaching"]["success"]:
        assert {r["method"] for r in demos[0]["records"]} == {"regular", "segmented+search"}


METHOD_CALLS: list[tuple[int, tuple[str, ...]]] = []
CONDITION_CALLS: list[tuple[int, tuple[str, ...], tuple[str, ...]]] = []


def _per_method_executor(task, demo_seed, methods, n_kernels, force_control, conditions):
    """As :func:`_fake_executor`, but each record depends only on its method and condition,
    so that a method or a condition run alone gives the records it gives beside the others."""
    METHOD_CALLS.append((demo_seed, tuple(m.name for m in methods)))
    CONDITION_CALLS.append((demo_seed, tuple(m.name for m in methods), tuple(conditions)))
    if demo_seed % 5 == 0:
        return {"teaching": {"success": False, "failure": "jammed"}, "records": []}
    records = [
        _record(
            task,
            demo_seed,
            c,
            m.name,
            (demo_seed + len(m.name) + CONDITIONS.index(c)) % 3 != 0,
            "jammed",
        )
        for m in methods
        for c in conditions
    ]
    return {"teaching": {"success": True, "failure": None}, "records": records}


def test_a_method_added_to_a_finished_run_is_the_only_work_done(tmp_path):
    METHOD_CALLS.clear()
    two = ["regular", "segmented"]
    three = ["regular", "segmented", "segmented+search"]
    run = functools.partial(run_table2, ["usb", "pipe"], 3, seed=3, executor=_per_method_executor)
    run(methods=two, out_dir=tmp_path / "added")
    taught = {seed for seed, _ in METHOD_CALLS if seed % 5 != 0}
    METHOD_CALLS.clear()
    added = run(methods=three, out_dir=tmp_path / "added")
    # only the taught demonstrations run, and only the new method
    assert sorted(METHOD_CALLS) == sorted((seed, ("segmented+search",)) for seed in taught)
    METHOD_CALLS.clear()
    at_once = run(methods=three, out_dir=tmp_path / "at-once")
    assert added == at_once
    for path in sorted((tmp_path / "at-once" / "demonstrations").iterdir()):
        assert (tmp_path / "added" / "demonstrations" / path.name).read_bytes() == path.read_bytes()
    # a finished run of all three is reused as it is; one of fewer methods is refused
    METHOD_CALLS.clear()
    assert run(methods=three, out_dir=tmp_path / "added") == at_once and METHOD_CALLS == []
    with pytest.raises(Table2FileError, match="may lack methods this run adds, not hold others"):
        run(methods=two, out_dir=tmp_path / "added")


def _as_the_paper_conditions_only(folder):
    """Turn a run's files into ones written before the grasp conditions existed."""
    for path in sorted((folder / "demonstrations").iterdir()):
        stored = json.loads(path.read_text())
        del stored["conditions"], stored["compliant_grasp_force_limit_N"]
        del stored["max_grasp_tilt_deg"]
        stored["records"] = [r for r in stored["records"] if r["condition"] in PAPER_CONDITIONS]
        path.write_text(json.dumps(stored, indent=2) + "\n")


def test_a_condition_added_to_a_finished_run_is_the_only_work_done(tmp_path):
    two = ["regular", "segmented"]
    run = functools.partial(
        run_table2, ["usb", "pipe"], 3, seed=3, methods=two, executor=_per_method_executor
    )
    CONDITION_CALLS.clear()
    at_once = run(out_dir=tmp_path / "at-once")
    taught = sorted({seed for seed, _, _ in CONDITION_CALLS if seed % 5 != 0})
    run(out_dir=tmp_path / "added")
    _as_the_paper_conditions_only(tmp_path / "added")
    CONDITION_CALLS.clear()
    added = run(out_dir=tmp_path / "added")
    # every held method, under the new conditions only, for the taught demonstrations only
    added_conditions = CONDITIONS[len(PAPER_CONDITIONS) :]
    assert sorted(CONDITION_CALLS) == [(seed, tuple(two), added_conditions) for seed in taught]
    assert added == at_once
    for path in sorted((tmp_path / "at-once" / "demonstrations").iterdir()):
        assert (tmp_path / "added" / "demonstrations" / path.name).read_bytes() == path.read_bytes()
    # a file that lacks a method and a condition is computed again whole
    _as_the_paper_conditions_only(tmp_path / "added")
    CONDITION_CALLS.clear()
    three = [*two, "segmented+search"]
    run(methods=three, out_dir=tmp_path / "added")
    assert {c for _, m, c in CONDITION_CALLS} == {CONDITIONS}
    assert {m for _, m, _ in CONDITION_CALLS} == {tuple(three)}
    assert sorted(seed for seed, _, _ in CONDITION_CALLS) == taught


def test_a_file_of_another_compliant_grasp_is_refused(tmp_path, calls):
    run_table2(["usb"], 2, seed=3, out_dir=tmp_path, executor=_fake_executor)
    for path in (tmp_path / "demonstrations").iterdir():
        stored = json.loads(path.read_text())
        stored["compliant_grasp_force_limit_N"] = 40.0
        path.write_text(json.dumps(stored))
    with pytest.raises(
        Table2FileError,
        match=f"grasp_force_limit_N is 40.0, this run needs {COMPLIANT_GRASP_FORCE_LIMIT_N}",
    ):
        run_table2(["usb"], 2, seed=3, out_dir=tmp_path, executor=_fake_executor)


def test_a_teaching_that_changed_since_the_file_was_written_is_refused(tmp_path):
    run = functools.partial(run_table2, ["usb"], 1, seed=4, out_dir=tmp_path)
    (seed,) = demonstration_seeds(4, "usb", 1)
    assert seed % 5 != 0  # taught by the fake executor

    def failing(task, demo_seed, methods, n_kernels, force_control, conditions):
        return {"teaching": {"success": False, "failure": "dropped"}, "records": []}

    run(methods=["regular"], executor=_per_method_executor)
    with pytest.raises(Table2FileError, match="usb-000.json: the teaching gave"):
        run(methods=["regular", "segmented+search"], executor=failing)


def test_the_search_method_executes_the_segmented_primitive_with_a_search():
    from segdmp.experiments import execute_with_search
    from segdmp.experiments._task_primitive import learn_segmented

    method = METHODS["segmented+search"]
    assert method.learn is learn_segmented and method.execute is execute_with_search


def test_the_height_methods_are_the_segmented_ones_with_the_approach_point_by_height():
    from segdmp.experiments import execute_with_search
    from segdmp.experiments._task_primitive import learn_segmented_height

    assert METHODS["segmented-height"].learn is learn_segmented_height
    assert METHODS["segmented-height"].execute is None
    searching = METHODS["segmented-height+search"]
    assert searching.learn is learn_segmented_height and searching.execute is execute_with_search


def test_the_guarded_search_method_runs_the_guarded_spiral_from_the_insertion_approach(
    monkeypatch,
):
    from segdmp.experiments import _generalization, execute_with_guarded_search
    from segdmp.experiments._task_primitive import learn_segmented_height

    method = METHODS["segmented-height+guarded-search"]
    assert method.learn is learn_segmented_height
    assert method.execute is execute_with_guarded_search
    seen = {}
    monkeypatch.setattr(
        _generalization, "execute_primitive", lambda *args, **kwargs: seen.update(kwargs)
    )
    execute_with_guarded_search(None, "usb", (0.0, 0.0, 0.0))
    assert seen["controller"] == "guarded-spiral-search"
    assert seen["force_control_from"] == "insertion_approach"
    execute_with_guarded_search(None, "usb", (0.0, 0.0, 0.0), force_control=False)
    assert seen["controller"] == "track"


# -- the command line ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["--n", "0"], "--n must be in [1, 1000], got 0"),
        (["--n", "two"], "--n must be an integer"),
        (["--seed", "-1"], "--seed must be in"),
        (["--jobs", "0"], "--jobs must be in"),
    ],
)
def test_cli_bad_options_exit_2_at_parse_time(argv, expected, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["experiment", "table2", *argv])
    assert exit_info.value.code == 2
    assert expected in capsys.readouterr().err.strip().splitlines()[-1]


@pytest.mark.parametrize("task", ["nope", "pick-place"])
def test_cli_unknown_task_exits_2_with_one_line(task, capsys, tmp_path):
    code = main(["experiment", "table2", "--tasks", "usb", task, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert f"--tasks: {task!r} is not an insertion task" in err
    assert not (tmp_path / "table2.json").exists()


@pytest.fixture
def fake_run(monkeypatch, calls):
    import functools

    import segdmp.experiments as experiments

    monkeypatch.setattr(
        experiments, "run_table2", functools.partial(run_table2, executor=_fake_executor)
    )
    return calls


def test_cli_writes_a_report_with_provenance_and_resumes(tmp_path, capsys, fake_run):
    argv = ["experiment", "table2", "--tasks", "usb", "--n", "2", "--seed", "3"]
    argv += ["--out", str(tmp_path), "--json", "--no-progress"]
    assert main(argv) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["format"] == "segdmp-table2-report/1"
    assert report["tasks"] == ["usb"] and report["n_demonstrations"] == 2
    assert "lock_sha256" in report["provenance"] or report["provenance"]
    assert report["paper_table2"]["usb"]["position"] == 0.7778
    assert json.loads((tmp_path / "table2.json").read_text())["summary"] == report["summary"]
    assert len(fake_run) == 2
    # the report names the command that makes it, without the folder or the workers
    from segdmp.cli import build_parser

    command = report["command"].split()
    assert command[:3] == ["segdmp", "experiment", "table2"] and str(tmp_path) not in command
    again = build_parser().parse_args(command[1:])
    assert (again.tasks, again.n, again.seed) == (["usb"], 2, 3)
    from segdmp.cli._experiment import TABLE2_METHODS

    assert again.methods == list(TABLE2_METHODS)
    fake_run.clear()
    assert main(argv) == 0  # the same settings: a resume, no work
    assert fake_run == [] and json.loads(capsys.readouterr().out)["summary"] == report["summary"]
    # Other settings would replace table2.json: only with --force.
    other = [a if a != "3" else "4" for a in argv]
    assert main(other) == 2
    err = capsys.readouterr().err
    assert "already holds a table2.json" in err and "--force" in err
    assert json.loads((tmp_path / "table2.json").read_text())["seed"] == 3
    assert main([*other, "--force"]) == 0
    assert json.loads((tmp_path / "table2.json").read_text())["seed"] == 4


def test_cli_prints_the_table_without_json(tmp_path, capsys, fake_run):
    assert main(["experiment", "table2", "--tasks", "usb", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "95 % Wilson" in out and "position+rotation" in out and "table2.json" in out


def test_cli_adds_a_method_to_a_finished_table_and_refuses_an_unknown_one(
    tmp_path, capsys, fake_run
):
    argv = ["experiment", "table2", "--tasks", "usb", "--n", "2", "--seed", "3"]
    argv += ["--out", str(tmp_path), "--json", "--no-progress"]
    assert main([*argv, "--methods", "regular", "segmented"]) == 0
    assert json.loads(capsys.readouterr().out)["methods"] == ["regular", "segmented"]
    assert main(argv) == 0  # the default adds the search and height methods: a resume
    report = json.loads(capsys.readouterr().out)
    assert report["methods"] == [
        "regular",
        "segmented",
        "segmented+search",
        "segmented-height",
        "segmented-height+search",
    ]
    assert {r["method"] for d in report["demonstrations"] for r in d["records"]} == set(
        report["methods"]
    )
    assert main([*argv, "--methods", "segmented", "magic"]) == 2
    err = capsys.readouterr().err
    assert "--methods: 'magic' is unknown" in err and "segmented+search" in err


# -- one run in the cell -------------------------------------------------------------------------
@pytest.mark.slow
def test_the_grasp_conditions_execute_the_third_target_with_soft_and_tilted_pads(monkeypatch):
    from types import SimpleNamespace

    from segdmp.experiments import _generalization, run_demonstration

    executed = []

    def spy(primitive, task, offset_m, yaw_rad, force_control=True, seed=0, grasp=None, **kw):
        executed.append((tuple(offset_m), yaw_rad, grasp))
        outcome = SimpleNamespace(
            success=False, failure="jammed", peak_force_N=1.0, insertion_path_m=[]
        )
        return outcome, None, None

    monkeypatch.setattr(_generalization, "execute_primitive", spy)
    (seed,) = demonstration_seeds(0, "usb", 1)
    conditions = ("position+rotation", "compliant-grasp", "tilted-grasp")
    result = run_demonstration("usb", seed, [METHODS["segmented"]], conditions=conditions)
    assert [r["condition"] for r in result["records"]] == list(conditions)
    (stiff_target, stiff_yaw, stiff), (soft_target, soft_yaw, soft), tilted = executed
    assert stiff is None
    assert soft == sim.GraspModel(COMPLIANT_GRASP_FORCE_LIMIT_N)
    assert (soft_target, soft_yaw) == (stiff_target, stiff_yaw) == tilted[:2]
    tilt_deg = draw_grasp_tilt_deg(seed)
    assert tilted[2] == sim.GraspModel(COMPLIANT_GRASP_FORCE_LIMIT_N, math.radians(tilt_deg))
    assert result["records"][2]["grasp_tilt_deg"] == round(tilt_deg, 3)
    assert "grasp_tilt_deg" not in result["records"][1]


@pytest.mark.slow
def test_a_demonstration_in_the_cell_both_methods_at_the_original_and_a_new_position():
    from segdmp.experiments import run_demonstration

    (seed,) = demonstration_seeds(0, "usb", 1)
    result = run_demonstration(
        "usb", seed, [METHODS["regular"], METHODS["segmented"]], conditions=CONDITIONS[:2]
    )
    assert result["teaching"] == {"success": True, "failure": None}
    records = {(r["method"], r["condition"]): r for r in result["records"]}
    assert set(records) == {(m, c) for m in ("regular", "segmented") for c in CONDITIONS[:2]}
    (dx, dy), _ = draw_targets(seed)["position"]
    for (_, condition), record in records.items():
        assert record["failure"] in (None, *FAILURES)
        assert record["success"] == (record["failure"] is None)
        assert record["peak_force_N"] >= 0.0
        assert (record["time_to_insert_s"] is not None) == record["success"]
        if condition == "position":
            assert record["offset_mm"] == pytest.approx([dx, dy], abs=1e-3)
    # The paper's first column: replayed at the demonstrated goal, both succeed.
    assert records["regular", "original"]["success"]
    assert records["segmented", "original"]["success"]
    assert 0.0 < records["segmented", "original"]["time_to_insert_s"] < 30.0


@pytest.mark.slow
def test_the_search_rescues_a_segmented_primitive_that_meets_the_fixture_in_its_approach():
    """USB, the ninth demonstrator of seed 0, its Table II goal (II) (-9.2, -3.4) mm away.

    The moved insertion approach still converges sideways as it descends and meets the
    fixture before the insertion phase, where the paper's execution is stiff: the cell stops
    at the force limit. With force control from the approach on, the spiral search takes over
    when the part stalls and finds the bore.
    """
    from segdmp import sim
    from segdmp.experiments import execute_primitive, execute_with_search
    from segdmp.experiments._task_primitive import learn_segmented
    from segdmp.segment import segment_task

    seed = demonstration_seeds(0, "usb", 9)[8]
    (dx, dy), _ = draw_targets(seed)["position"]
    offset_m = [dx / 1000.0, dy / 1000.0, 0.0]
    assert math.hypot(dx, dy) > 9.5
    demo = sim.teach("usb", seed=seed)
    primitive = learn_segmented(demo, segment_task(demo), 50)
    with pytest.raises(ValueError, match="force_control_from: 'retraction' is not a phase"):
        execute_primitive(primitive, "usb", offset_m, force_control_from="retraction")
    paper, _, _ = execute_primitive(primitive, "usb", offset_m, seed=seed)
    assert paper.failure == "force_limit"
    windows = primitive.generalized(offset_m).phase_windows_s()
    assert paper.force_limit_time_s < windows["insertion"][0]  # in the approach, stiff
    searched, _, _ = execute_with_search(primitive, "usb", offset_m, seed=seed)
    notes = searched.recording.metadata["controller_notes"]
    assert searched.success, (searched.failure, notes)
    assert notes["search"] == "spiral-search" and notes["state"] == "found"
    assert notes["search_start_s"] < windows["insertion"][0]
    assert searched.peak_force_N < 60.0


def test_the_shipped_table_is_its_own_demonstrations_summarised():
    # assets/results/table2.json: `segdmp experiment table2 --n 20 --jobs 2 --json` under the lock
    from segdmp._paths import assets_dir

    report = json.loads((assets_dir() / "results" / "table2.json").read_text())
    assert report["format"] == "segdmp-table2-report/1"
    assert report["n_demonstrations"] == 20 and report["seed"] == 0
    assert set(report["provenance"]["packages"]) >= {"numpy", "pybullet", "torch"}
    # made in the cell the kit runs today (the default contact breaking threshold)
    assert (
        report["contact_breaking_threshold_m"] == sim.CellConfig("usb").contact_breaking_threshold_m
    )
    assert {d["task"] for d in report["demonstrations"]} == set(report["tasks"])
    again = json.loads(json.dumps(summarize_table2(report["demonstrations"])))
    assert again == report["summary"]
    pooled = [row for row in report["summary"]["rows"] if row["task"] == "all"]
    assert all(row["n"] == 100 for row in pooled), pooled
    # every method of the command's default, each under every condition, for every demonstrator
    from segdmp.cli._experiment import TABLE2_METHODS

    assert report["methods"] == list(TABLE2_METHODS)
    assert report["command"] == " ".join(
        [
            "segdmp experiment table2 --tasks usb usb-b pipe ring square-peg",
            "--n 20 --seed 0 --methods",
            *TABLE2_METHODS,
        ]
    )
    # the grasp conditions, and the grasps they were run with
    assert report["conditions"] == list(CONDITIONS)
    assert report["compliant_grasp_force_limit_N"] == COMPLIANT_GRASP_FORCE_LIMIT_N
    assert report["max_grasp_tilt_deg"] == MAX_GRASP_TILT_DEG
    for demo in report["demonstrations"]:
        cells = sorted((r["method"], r["condition"]) for r in demo["records"])
        assert cells == sorted((m, c) for m in TABLE2_METHODS for c in CONDITIONS), demo["index"]
