"""The stored form of an Experiment 2 sweep: records, settings and the environment they came from.

A sweep of the contact simulation is bit-for-bit repeatable only in the environment that made
it (same lock, same platform); elsewhere a last-bit difference moves peak forces freely and, near
a success boundary, flips an outcome (``bench/reproducibility.py`` measures by how much). So a
report keeps its :func:`segdmp._environment.provenance`, and :func:`compare_with_report` compares
exactly in that environment and by outcome and path error otherwise.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path

REPORT_FORMAT = "segdmp-generalization-report/1"
PATH_ERROR_TOLERANCE_MM = 0.1
"""How far an insertion path error may move in another environment (the executed path is
stable to about this much; peak forces are not, and are not compared there)."""

_RECORD_FIELDS = {
    "axis": str,
    "offset_mm": (int, float),
    "method": str,
    "success": bool,
    "failure": (str, type(None)),
    "insertion_path_error_mm": (int, float, type(None)),
    "peak_force_N": (int, float),
}

__all__ = [
    "PATH_ERROR_TOLERANCE_MM",
    "REPORT_FORMAT",
    "compare_with_report",
    "format_records",
    "generalization_report",
    "read_generalization_report",
]


def generalization_report(
    records: Iterable, *, task: str, seed: int, force_control: bool, n_kernels: int = 50
) -> dict:
    """The JSON-ready report of a sweep: settings, :func:`provenance` and the records' dicts.

    The settings include the cell's ``contact_breaking_threshold_m`` (the sweep runs in the
    default :class:`segdmp.sim.CellConfig`); a report without it ran with Bullet's own.
    """
    from segdmp._environment import provenance
    from segdmp.sim import CONTACT_BREAKING_THRESHOLD_M

    return {
        "format": REPORT_FORMAT,
        "task": task,
        "seed": int(seed),
        "force_control": bool(force_control),
        "n_kernels": int(n_kernels),
        "contact_breaking_threshold_m": CONTACT_BREAKING_THRESHOLD_M,
        "provenance": provenance(),
        "records": [r if isinstance(r, dict) else r.to_dict() for r in records],
    }


def read_generalization_report(path: str | Path) -> dict:
    """Read and check a report written by ``segdmp experiment generalization``.

    Raises
    ------
    ValueError
        Naming the file and the field when the file is not such a report.
    """
    path = Path(path)
    try:
        report = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ValueError(f"{path}: not a JSON report ({err})") from err
    if not isinstance(report, dict) or report.get("format") != REPORT_FORMAT:
        found = report.get("format") if isinstance(report, dict) else type(report).__name__
        raise ValueError(f"{path}: format is {found!r}, expected {REPORT_FORMAT!r}")
    for key in ("task", "seed", "force_control", "provenance", "records"):
        if key not in report:
            raise ValueError(f"{path}: no {key!r} field")
    if not isinstance(report["records"], list):
        raise ValueError(f"{path}: 'records' is not a list")
    for n, row in enumerate(report["records"]):
        for field, kind in _RECORD_FIELDS.items():
            if not isinstance(row, dict) or field not in row:
                raise ValueError(f"{path}: records[{n}] has no {field!r}")
            value = row[field]
            if not isinstance(value, kind) or (
                isinstance(value, float) and not math.isfinite(value)
            ):
                raise ValueError(f"{path}: records[{n}].{field} = {value!r} is not valid")
    report["contact_breaking_threshold_m"] = _contact_threshold_m(report, path)
    return report


def _contact_threshold_m(report: dict, path: str | Path) -> float:
    """A report's ``contact_breaking_threshold_m``: Bullet's own when the report has none."""
    from segdmp.sim import recorded_contact_threshold_m

    value = recorded_contact_threshold_m(report)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{path}: contact_breaking_threshold_m = {value!r} is not a number")
    return float(value)


def _cell_difference(report: dict) -> list[str]:
    """Why a report's records cannot be this cell's: another contact breaking threshold."""
    from segdmp.sim import CONTACT_BREAKING_THRESHOLD_M

    stored = _contact_threshold_m(report, "report")
    if stored == CONTACT_BREAKING_THRESHOLD_M:
        return []
    return [
        f"the report was made with a contact breaking threshold of {stored:g} m, the cell's "
        f"is {CONTACT_BREAKING_THRESHOLD_M:g} m: another cell, nothing to compare"
    ]


def compare_with_report(records: Sequence, report: dict) -> tuple[list[str], list[str]]:
    """Compare live records with the report's rows at the same (method, axis, offset).

    In the report's own environment (no :func:`provenance_differences`) every field must be
    equal; elsewhere the outcome must be equal and the insertion path error within
    :data:`PATH_ERROR_TOLERANCE_MM`.

    Returns
    -------
    differences : list of str
        One line per row that disagrees, naming the run and the field (or one line when the
        report was made in another cell: another contact breaking threshold).
    environment : list of str
        How this environment differs from the report's (empty: the same one).
    """
    from segdmp._environment import provenance_differences

    environment = provenance_differences(report.get("provenance"))
    cell = _cell_difference(report)
    if cell:
        return cell, environment
    by_key = {(r["method"], r["axis"], float(r["offset_mm"])): r for r in report["records"]}
    differences = []
    for record in records:
        row = record if isinstance(record, dict) else record.to_dict()
        key = (row["method"], row["axis"], float(row["offset_mm"]))
        name = f"{row['method']} {row['axis']} {row['offset_mm']:+.0f} mm"
        stored = by_key.get(key)
        if stored is None:
            differences.append(f"{name}: not in the report")
            continue
        if not environment:
            fields = [f for f in _RECORD_FIELDS if stored[f] != row[f]]
        else:
            fields = [f for f in ("success", "failure") if stored[f] != row[f]]
            a, b = stored["insertion_path_error_mm"], row["insertion_path_error_mm"]
            if (a is None) != (b is None) or (
                a is not None and abs(a - b) > PATH_ERROR_TOLERANCE_MM
            ):
                fields.append("insertion_path_error_mm")
        if fields:
            detail = ", ".join(f"{f} {row[f]!r} live, {stored[f]!r} stored" for f in fields)
            differences.append(f"{name}: {detail}")
    return differences, environment


def format_records(records: Iterable) -> str:
    """The records as a fixed-width table: axis, offset, method, result, path error, peak force.

    Figures are printed to 0.01 mm and 0.1 N.
    """
    lines = [
        f"{'axis':<5}{'offset mm':>10}  {'method':<10} {'result':<14}"
        f"{'path error mm':>14}{'peak force N':>13}"
    ]
    for record in records:
        r = record if isinstance(record, dict) else record.to_dict()
        result = "success" if r["success"] else r["failure"]
        error = r["insertion_path_error_mm"]
        error = "-" if error is None else f"{error:.2f}"
        lines.append(
            f"{r['axis']:<5}{r['offset_mm']:>10.0f}  {r['method']:<10} {result:<14}"
            f"{error:>14}{r['peak_force_N']:>13.1f}"
        )
    return "\n".join(lines)
