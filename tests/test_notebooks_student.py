"""Student notebooks run top to bottom: every exercise reports "NOT DONE", every other cell runs.

nbval checks the solutions' stored outputs (see the Makefile); this runs the generated student
versions, which have no stored outputs to compare.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from segdmp._course import build_course, exercise_cells

REPO_ROOT = Path(__file__).resolve().parent.parent
STUDENT_NOTEBOOKS = sorted((REPO_ROOT / "notebooks").glob("*.ipynb"))


def run_student_notebook(path: Path) -> nbformat.NotebookNode:
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        allow_errors=False,
        resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()
    return notebook


def assert_exercises_not_done(notebook: nbformat.NotebookNode, solution_path: Path) -> None:
    solution = nbformat.read(solution_path, as_version=4)
    exercises = exercise_cells(solution)
    assert exercises, f"{solution_path.name} has no exercise"
    for exercise in exercises:
        outputs = notebook.cells[exercise.check_index].outputs
        text = "".join(
            out.get("text", "") + out.get("data", {}).get("text/plain", "") for out in outputs
        )
        assert "NOT DONE" in text, (
            f"{solution_path.name}: the check cell {exercise.check_index} should report the stub "
            f"as NOT DONE, printed {text!r}"
        )


def test_fixture_student_notebook_runs(tmp_path):
    solutions = REPO_ROOT / "tests/fixtures/course/solutions"
    shutil.copy(solutions / "fixture_checks.py", tmp_path)
    (path,) = build_course(solutions, tmp_path)
    notebook = run_student_notebook(path)
    assert_exercises_not_done(notebook, solutions / path.name)


@pytest.mark.parametrize("path", STUDENT_NOTEBOOKS, ids=[p.name for p in STUDENT_NOTEBOOKS])
def test_student_notebook_runs(path):
    notebook = run_student_notebook(path)
    solution = REPO_ROOT / "solutions" / path.name
    if any(exercise_cells(nbformat.read(solution, as_version=4))):
        assert_exercises_not_done(notebook, solution)
