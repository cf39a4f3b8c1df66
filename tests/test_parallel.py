"""``segdmp._parallel.WorkPool``: the one way the kit spreads work (in process, local, remote)."""

from __future__ import annotations

import os
import socket
import time

import numpy as np
import pytest

from segdmp._parallel import CONNECT_TIMEOUT_S, ClusterError, WorkPool
from segdmp.cli import main


def _square_and_pid(x: int) -> tuple[int, int]:
    return x * x, os.getpid()


def _fails_on_three(x: int) -> int:
    if x == 3:
        raise ValueError("three is refused")
    time.sleep(0.05)
    return x


def _dead_address() -> str:
    with socket.socket() as probe:  # a free port, closed again: nothing listens there
        probe.bind(("127.0.0.1", 0))
        return f"tcp://127.0.0.1:{probe.getsockname()[1]}"


def test_in_process_and_on_two_workers_give_the_same_results():
    arguments = [(k,) for k in range(12)]
    with WorkPool(jobs=1) as pool:
        assert pool.in_process and pool.describe() == "this process"
        serial = dict(pool.map_unordered(_square_and_pid, arguments))
    assert {pid for _, pid in serial.values()} == {os.getpid()}
    with WorkPool(jobs=2) as pool:
        assert pool.describe() == "a local Dask cluster of 2 worker processes"
        spread = dict(pool.map_unordered(_square_and_pid, arguments))
    assert {k: v for k, (v, _) in spread.items()} == {k: v for k, (v, _) in serial.items()}
    assert os.getpid() not in {pid for _, pid in spread.values()}  # worker processes


def test_a_local_cluster_listens_on_127_0_0_1_only():
    psutil = pytest.importorskip("psutil")
    with WorkPool(jobs=2) as pool:
        pool_processes = [psutil.Process(), *psutil.Process().children(recursive=True)]
        listening = [
            connection.laddr
            for process in pool_processes
            for connection in process.net_connections(kind="inet")
            if connection.status == psutil.CONN_LISTEN
        ]
        assert pool.describe() == "a local Dask cluster of 2 worker processes"
    assert listening, "the cluster listens on no port"
    assert {address.ip for address in listening} == {"127.0.0.1"}, listening


def test_a_failing_task_raises_in_the_client():
    with WorkPool(jobs=2) as pool, pytest.raises(ValueError, match="three is refused"):
        list(pool.map_unordered(_fails_on_three, [(k,) for k in range(8)]))
    with WorkPool(jobs=1) as pool, pytest.raises(ValueError, match="three is refused"):
        list(pool.map_unordered(_fails_on_three, [(k,) for k in range(8)]))


def test_bad_jobs_and_dead_schedulers_are_clear_errors(monkeypatch):
    for jobs in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="jobs must be an integer >= 1"):
            WorkPool(jobs=jobs)
    address = _dead_address()
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)  # Dask's own variable is honoured
    start = time.monotonic()
    with pytest.raises(ClusterError, match=f"no Dask scheduler answers at '{address}'"):
        with WorkPool(jobs=2):
            pass
    assert time.monotonic() - start < CONNECT_TIMEOUT_S + 10


def test_experiment_with_a_dead_scheduler_fails_before_teaching(capsys):
    start = time.monotonic()
    args = ["experiment", "generalization", "--offsets-mm", "0", "--scheduler", _dead_address()]
    assert main(args + ["--out", "/tmp/segdmp-unused-generalization"]) == 2
    assert "no Dask scheduler answers" in capsys.readouterr().err
    assert time.monotonic() - start < CONNECT_TIMEOUT_S + 10  # teaching takes longer


def test_table2_with_a_dead_scheduler_fails_before_teaching(capsys, tmp_path):
    start = time.monotonic()
    args = ["experiment", "table2", "--tasks", "usb", "--n", "1", "--scheduler", _dead_address()]
    assert main([*args, "--out", str(tmp_path), "--no-progress"]) == 2
    assert "no Dask scheduler answers" in capsys.readouterr().err
    assert not (tmp_path / "table2.json").exists()
    assert time.monotonic() - start < CONNECT_TIMEOUT_S + 10  # teaching takes longer


def test_experiment_options_are_checked_at_parse_time(capsys, tmp_path):
    for bad in (["--offsets-mm", "nan"], ["--offsets-mm", "1e9"], ["--jobs", "0"]):
        with pytest.raises(SystemExit):
            main(["experiment", "generalization", *bad])
        assert "must be" in capsys.readouterr().err
    assert main(["experiment", "generalization", "--out", "/proc/segdmp-x"]) == 2
    assert "cannot write there" in capsys.readouterr().err


@pytest.mark.slow
def test_experiment_replays_on_two_workers_equal_those_in_process():
    from segdmp import sim
    from segdmp.experiments import run_generalization

    demo = sim.teach("usb", seed=0)
    kwargs = dict(demo=demo, offsets_mm=(0.0, 10.0), axes=("x",), methods=("segmented",))
    _, here = run_generalization(**kwargs)
    _, spread = run_generalization(**kwargs, jobs=2)
    assert [r.to_dict() for r in spread] == [r.to_dict() for r in here]
    for a, b in zip(here, spread, strict=True):
        np.testing.assert_array_equal(a.executed_path_m, b.executed_path_m)


def _always_dies(x: int) -> int:
    os._exit(3)


def test_a_task_that_kills_every_worker_is_a_clear_error():
    with WorkPool(jobs=2) as pool, pytest.raises(ClusterError, match="killed every worker"):
        list(pool.map_unordered(_always_dies, [(1,)]))


def _nap(k: int) -> int:
    time.sleep(60)
    return k


def _nap_on_two_workers() -> None:
    """Run in a child process by the SIGKILL test."""
    with WorkPool(jobs=2) as pool:
        for _ in pool.map_unordered(_nap, [(k,) for k in range(4)]):
            pass


def test_local_workers_end_when_their_parent_is_killed():
    import signal
    import subprocess
    import sys
    from pathlib import Path

    import psutil

    code = (
        f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
        "import test_parallel; test_parallel._nap_on_two_workers()"
    )
    child = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    workers: list[int] = []
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.5)
        workers = [p.pid for p in psutil.Process(child.pid).children(recursive=True)]
    child.send_signal(signal.SIGKILL)  # no handler, no cleanup: the workers must notice
    child.wait(timeout=30)
    deadline = time.monotonic() + 30

    def alive() -> list[int]:
        found = []
        for pid in workers:
            try:
                if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                    found.append(pid)
            except psutil.NoSuchProcess:
                pass
        return found

    while alive() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert workers and not alive()
