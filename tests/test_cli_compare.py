"""``segdmp compare DIR --json`` on small pose logs in the ROS logger's format."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from _cli_outputs import COMPARE_KEYS
from _synthetic_logs import pick_place_log

from segdmp.cli import main
from segdmp.data import Demonstration

KEYS = COMPARE_KEYS


def _log_rows(seed: int):
    """A 20 Hz pick-and-place; the logger stops for 2 s while the gripper actuates.

    At the grasp nothing is written; at the release it writes rows with logging_active = 0
    (both happen with ROS loggers). Returns times, positions, active flags, gripper command.
    """
    log = pick_place_log(
        seed, scatter_m=0.01, leg_speed=(0.9, 1.1), step_jitter_s=0.004, inactive_release_rows=40
    )
    return log.t_s, log.position_m, log.active, log.gripper


def _write_csv(path, seed):
    t, pos, active, _ = _log_rows(seed)
    stamps = pd.Timestamp("2026-01-14 21:12:17.933") + pd.to_timedelta(
        np.round(t * 1000).astype(np.int64), unit="ms"
    )
    frame = pd.DataFrame(
        {
            "timestamp": stamps.strftime("%Y-%m-%d %H:%M:%S.%f").str[:-3],
            "x": pos[:, 0],
            "y": pos[:, 1],
            "z": pos[:, 2],
            "qx": 1.0,
            "qy": 0.0,
            "qz": 0.0,
            "qw": 0.0,
            "roll": np.pi,
            "pitch": 0.0,
            "yaw": 0.0,
            "logging_active": active,
        }
    )
    frame.to_csv(path, index=False)


def _run(capsys, *argv):
    code = main(["compare", *map(str, argv)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture(scope="module")
def log_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("logs")
    for k in range(4):
        _write_csv(folder / f"demo{k + 1}.csv", k)
    return folder


def test_json_has_the_issue_keys_and_sound_values(capsys, log_dir):
    code, out, _ = _run(capsys, log_dir, "--json", "--k-max", "6")
    assert code == 0
    result = json.loads(out)
    assert KEYS <= set(result)
    assert result["n_demos"] == 4
    assert result["demos"] == ["demo1", "demo2", "demo3", "demo4"]
    assert result["segmentation"] == "pauses"
    assert result["segments"] == {f"demo{k}": 1 for k in range(1, 5)}
    sim = np.array(result["dtw_similarity"])
    assert sim.shape == (4, 4)
    np.testing.assert_array_equal(sim, sim.T)
    np.testing.assert_array_equal(np.diag(sim), 1.0)
    a, b = result["dtw_most_similar"]
    i, j = result["demos"].index(a), result["demos"].index(b)
    assert sim[i, j] == 1.0 and i != j
    assert 1 <= result["gmm_k_complete"] <= 6 and len(result["gmm_k_piecewise"]) == 1
    assert result["gmm_samples_complete"] == 800 and result["gmm_samples_piecewise"] == 400
    assert 0 < result["gmr_complete_error_mm"] < 100
    assert 0 < result["gmr_piecewise_error_mm"] < 100
    if result["dmp_error_mm"] is None:
        assert "segdmp.dmp" in result["dmp_error_note"]
    else:
        assert len(result["dmp_error_per_segment_mm"]) == 4
        assert 0 <= result["dmp_error_mm"] < 20


def test_same_command_same_numbers(capsys, log_dir):
    _, first, _ = _run(capsys, log_dir, "--json", "--k-max", "4", "--seed", "3")
    _, second, _ = _run(capsys, log_dir, "--json", "--k-max", "4", "--seed", "3")
    assert first == second


def test_human_readable_summary(capsys, log_dir):
    code, out, _ = _run(capsys, log_dir, "--k-max", "3")
    assert code == 0
    assert "4 demonstrations, segmented by pauses" in out
    assert "DTW most similar pair" in out and "GMR error: complete" in out
    assert "a ranking within this set" in out and "not 'identical'" in out
    # The matrix shows ranks 1..6 of the 6 pairs, not min-max scores: no 1.000 off the diagonal.
    block = out.split("DTW pair ranks, 1 to 6", 1)[1].split("normalised DTW distances", 1)[0]
    assert "1.000" not in block and "0.000" not in block
    rows = [line.split()[1:] for line in block.strip().splitlines()[2:]]
    assert sorted(v for row in rows for v in row if v != "-") == sorted(
        2 * [str(r) for r in range(1, 7)]
    )
    assert "mm (rank 1) to" in out


def test_pair_ranks_order_the_pairs_by_distance(capsys, log_dir):
    code, out, _ = _run(capsys, log_dir, "--json", "--k-max", "3")
    result = json.loads(out)
    rank = np.array(result["dtw_pair_rank"])
    distance = np.array(result["dtw_normalized_distance"])
    np.testing.assert_array_equal(rank, rank.T)
    np.testing.assert_array_equal(np.diag(rank), 0)
    upper = np.triu_indices(4, 1)
    assert sorted(rank[upper]) == list(range(1, 7))  # the test logs have no tied pair
    order = np.argsort(distance[upper])
    np.testing.assert_array_equal(rank[upper][order], np.arange(1, 7))
    a, b = result["dtw_most_similar"]
    assert rank[result["demos"].index(a), result["demos"].index(b)] == 1


def test_the_analysis_is_a_library_function_returning_a_result(log_dir):
    from segdmp.compare import ComparisonAnalysis, analyse_demonstrations, load_demonstration_folder

    demos, names = load_demonstration_folder(log_dir)
    result = analyse_demonstrations(demos, names, k_max=3)
    assert isinstance(result, ComparisonAnalysis)
    assert result.names == names and result.segmentation == "pauses"
    assert result.dtw_similarity.shape == (4, 4)
    assert KEYS <= set(result.to_dict())
    for bad in ({"seed": -1}, {"dmp_kernels": 100_000}, {"k_max": 2.7}, {"segment_by": "x"}):
        with pytest.raises(ValueError):  # a library error, not a command-line one
            analyse_demonstrations(demos, names, **bad)


def test_demonstration_files_with_a_gripper_use_gripper_events(capsys, tmp_path):
    for k in range(3):
        t, pos, active, grip = _log_rows(k)
        keep = active == 1
        Demonstration(
            t_s=t[keep],
            position_m=pos[keep],
            quaternion_wxyz=np.tile([0.0, 1.0, 0.0, 0.0], (int(keep.sum()), 1)),
            gripper_command=grip[keep],
        ).save(tmp_path / f"demo{k + 1}.npz")
    code, out, _ = _run(capsys, tmp_path, "--json", "--k-max", "3")
    assert code == 0
    result = json.loads(out)
    assert result["segmentation"] == "gripper"
    assert result["segments"] == {"demo1": 3, "demo2": 3, "demo3": 3}
    assert len(result["gmm_k_piecewise"]) == 3


def test_errors_are_one_line_naming_the_problem(capsys, tmp_path, log_dir):
    code, _, err = _run(capsys, tmp_path / "missing")
    assert code == 2 and "no such folder" in err
    code, _, err = _run(capsys, tmp_path)
    assert code == 2 and "needs at least 2" in err
    for option, value, message in (
        ("--dtw-max-points", "0", "--dtw-max-points must be in [2, 20000], got 0"),
        ("--seed", "-1", "--seed must be in [0, 4294967295], got -1"),
        ("--dmp-kernels", "100000", "--dmp-kernels must be in [2, 1000], got 100000"),
        ("--k-max", "2.7", "--k-max must be an integer, got '2.7'"),
    ):
        with pytest.raises(SystemExit) as exit_info:  # refused by the parser, before any work
            _run(capsys, log_dir, option, value)
        assert exit_info.value.code == 2 and message in capsys.readouterr().err
    for k in range(2):
        _write_csv(tmp_path / f"d{k}.csv", k)
    text = (tmp_path / "d1.csv").read_text().splitlines()
    cells = text[5].split(",")
    cells[2] = "oops"
    text[5] = ",".join(cells)
    (tmp_path / "d1.csv").write_text("\n".join(text) + "\n")
    code, _, err = _run(capsys, tmp_path)
    assert code == 2
    assert "d1.csv" in err and "column 'y', line 6" in err and "Traceback" not in err
