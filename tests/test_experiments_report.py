"""The stored Experiment 2 report: its format, and how live records are compared with it."""

from __future__ import annotations

import json
import os
import sys

import pytest

from segdmp._environment import provenance
from segdmp.experiments import (
    PATH_ERROR_TOLERANCE_MM,
    compare_with_report,
    format_records,
    generalization_report,
    read_generalization_report,
)


def _row(method="segmented", offset=10.0, success=True, error=0.3, force=20.0):
    return {
        "axis": "x",
        "offset_mm": offset,
        "method": method,
        "success": success,
        "failure": None if success else "stuck_on_rim",
        "insertion_path_error_mm": error,
        "peak_force_N": force,
    }


def _report(rows, environment=None):
    report = generalization_report(rows, task="usb", seed=0, force_control=True)
    if environment is not None:
        report["provenance"] = environment
    return report


def test_a_report_round_trips_and_records_its_environment(tmp_path):
    path = tmp_path / "sweep.json"
    path.write_text(json.dumps(_report([_row(), _row("regular", success=False)])))
    report = read_generalization_report(path)
    assert report["provenance"] == provenance()
    assert len(report["records"]) == 2


def test_in_the_same_environment_every_field_must_agree():
    report = _report([_row(force=20.0)])
    assert compare_with_report([_row(force=20.0)], report) == ([], [])
    differences, _ = compare_with_report([_row(force=20.001)], report)
    assert differences == ["segmented x +10 mm: peak_force_N 20.001 live, 20.0 stored"]


def test_elsewhere_outcomes_and_path_errors_agree_within_tolerance():
    other = dict(provenance(), packages=dict(provenance()["packages"], numpy="0.0"))
    report = _report([_row(force=20.0, error=0.30)], environment=other)
    near = _row(force=35.0, error=0.30 + 0.9 * PATH_ERROR_TOLERANCE_MM)
    differences, environment = compare_with_report([near], report)
    assert differences == [] and any("numpy" in line for line in environment)
    far = _row(error=0.30 + 2 * PATH_ERROR_TOLERANCE_MM)
    assert "insertion_path_error_mm" in compare_with_report([far], report)[0][0]
    flipped = _row(success=False)
    assert "success False live, True stored" in compare_with_report([flipped], report)[0][0]


def test_a_report_of_another_cell_is_not_compared_row_by_row(tmp_path):
    from segdmp import sim

    report = _report([_row(force=20.0)])
    assert (
        report["contact_breaking_threshold_m"] == sim.CellConfig("usb").contact_breaking_threshold_m
    )
    # a report without the key was made with Bullet's own threshold: another cell
    legacy = {key: value for key, value in report.items() if key != "contact_breaking_threshold_m"}
    path = tmp_path / "legacy.json"
    path.write_text(json.dumps(legacy))
    read = read_generalization_report(path)
    assert read["contact_breaking_threshold_m"] == sim.BULLET_CONTACT_BREAKING_THRESHOLD_M
    differences, environment = compare_with_report([_row(force=20.0)], read)
    assert environment == [] and len(differences) == 1
    assert "contact breaking threshold of 0.02 m, the cell's is 0.001 m" in differences[0]
    path.write_text(json.dumps(dict(report, contact_breaking_threshold_m="1 mm")))
    with pytest.raises(ValueError, match=r"legacy.json: contact_breaking_threshold_m = '1 mm'"):
        read_generalization_report(path)


def test_a_result_made_with_other_cpu_code_paths_is_another_environment():
    from segdmp._environment import cpu_code_paths, provenance_differences

    here = provenance()
    assert here["cpu"] == cpu_code_paths() and provenance_differences(here) == []
    # numpy without its AVX-512 loops, or OpenBLAS with other kernels, rounds otherwise
    other_simd = dict(here, cpu=dict(here["cpu"], numpy_simd=["X86_V3"]))
    if here["cpu"]["numpy_simd"] != ["X86_V3"]:
        assert [line for line in provenance_differences(other_simd) if "numpy SIMD" in line]
    other_blas = dict(here, cpu=dict(here["cpu"], openblas_core="Prescott"))
    assert provenance_differences(other_blas) == [
        f"OpenBLAS kernels {here['cpu']['openblas_core']} here, Prescott when made"
    ]
    # torch's kernels count for a result made with torch only
    assert here["cpu"]["torch_cpu"] is None or "torch" in sys.modules
    with_torch = dict(here, cpu=dict(here["cpu"], torch_cpu="DEFAULT"))
    torch = pytest.importorskip("torch")
    assert provenance_differences(with_torch) == [
        f"torch CPU kernels {torch.backends.cpu.get_cpu_capability()} here, DEFAULT when made"
    ]
    # a result recorded before the CPU was: it may have been made on any CPU
    unrecorded = {key: value for key, value in here.items() if key != "cpu"}
    assert provenance_differences(unrecorded) == [
        "the CPU code paths (numpy SIMD, OpenBLAS and torch kernels) were not recorded"
    ]
    report = _report([_row(force=20.0, error=0.30)], environment=unrecorded)
    assert compare_with_report([_row(force=21.0, error=0.30)], report)[0] == []


def test_numpy_without_its_avx512_loops_says_so_in_a_new_process():
    import subprocess

    from segdmp._environment import cpu_code_paths

    simd = cpu_code_paths()["numpy_simd"]
    if not simd or "X86_V4" not in simd:
        pytest.skip("this CPU has no AVX-512 loops to turn off")
    code = "from segdmp._environment import cpu_code_paths; print(cpu_code_paths()['numpy_simd'])"
    env = dict(os.environ, NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL AVX512_SPR")
    shown = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    ).stdout
    assert "X86_V4" not in shown and "X86_V3" in shown


def test_a_run_the_report_lacks_is_named():
    differences, _ = compare_with_report([_row(offset=5.0)], _report([_row()]))
    assert differences == ["segmented x +5 mm: not in the report"]


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("[]", "format is 'list'"),
        ('{"format": "other"}', "format is 'other'"),
        ("not json", "not a JSON report"),
    ],
)
def test_a_file_that_is_not_a_report_is_refused_by_name(tmp_path, content, message):
    path = tmp_path / "sweep.json"
    path.write_text(content)
    with pytest.raises(ValueError, match=message) as caught:
        read_generalization_report(path)
    assert str(path) in str(caught.value)


def test_a_record_with_a_bad_field_is_refused(tmp_path):
    report = _report([_row()])
    report["records"][0]["peak_force_N"] = "high"
    path = tmp_path / "sweep.json"
    path.write_text(json.dumps(report))
    with pytest.raises(ValueError, match=r"records\[0\]\.peak_force_N"):
        read_generalization_report(path)


def test_records_print_as_a_table_at_stable_precision():
    table = format_records([_row(force=20.04, error=0.304), _row("regular", success=False)])
    lines = table.splitlines()
    assert lines[0].split() == [
        "axis",
        "offset",
        "mm",
        "method",
        "result",
        "path",
        "error",
        "mm",
        "peak",
        "force",
        "N",
    ]
    assert lines[1].split() == ["x", "10", "segmented", "success", "0.30", "20.0"]
    assert lines[2].split()[3] == "stuck_on_rim"


def test_the_code_paths_read_as_one_line():
    from segdmp._environment import describe_cpu_code_paths

    paths = {"numpy_simd": ["X86_V3", "X86_V4"], "openblas_core": "Haswell", "torch_cpu": None}
    assert describe_cpu_code_paths(paths) == (
        "numpy SIMD X86_V3+X86_V4, OpenBLAS kernels Haswell, torch CPU kernels none"
    )
    assert "torch CPU kernels" in describe_cpu_code_paths()
