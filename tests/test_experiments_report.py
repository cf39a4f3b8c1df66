"""The stored Experiment 2 report: its format, and how live records are compared with it."""

from __future__ import annotations

import json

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
