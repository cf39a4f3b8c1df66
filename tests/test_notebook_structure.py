"""Every solution notebook is a lesson a student can follow on its own and from one to the next.

Read from the notebook files (nothing is executed): a notebook opens with its objectives and what
it assumes, ends with a summary and a link to the next notebook of the course (the last one says
that the course ends), and has at least two exercises (the welcome notebook one), each followed by
a check cell that calls a checker of :mod:`segdmp.checks`. The solutions are exactly the
notebooks of the course.
"""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from segdmp._course import exercise_cells

REPO_ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = REPO_ROOT / "solutions"

# The course in reading order.
COURSE = (
    "00_welcome",
    "01_kinesthetic_demonstrations",
    "02_dmp_basics",
    "03_orientation_and_joining",
    "04_cnn_insertion_detection",
    "05_segmented_dmps",
    "06_force_control",
    "07_generalization_failures",
    "08_comparing_demonstrations",
    "09_obstacle_avoidance",
)
MIN_EXERCISES = {"00_welcome": 1}
_LINK = re.compile(r"\[[^\]]+\]\(([^)\s]+\.ipynb)\)")
_CHECKER_CALL = re.compile(r"\b[a-z_]+\.check_\w+\(|\bcheck_\w+\(")


def _notebook(name: str) -> nbformat.NotebookNode:
    path = SOLUTIONS / f"{name}.ipynb"
    if not path.exists():
        pytest.skip(f"{path.name} is not in solutions/ yet")
    return nbformat.read(path, as_version=4)


def _markdown(notebook) -> list[str]:
    return [cell.source for cell in notebook.cells if cell.cell_type == "markdown"]


def test_the_course_lists_every_solution_notebook():
    present = sorted(path.stem for path in SOLUTIONS.glob("[0-9][0-9]_*.ipynb"))
    assert set(present) == set(COURSE), (
        f"not in the course order: {set(present) - set(COURSE)}; missing: "
        f"{set(COURSE) - set(present)}"
    )


@pytest.mark.parametrize("name", COURSE)
def test_opens_with_objectives_and_assumptions(name):
    first = _markdown(_notebook(name))[0]
    assert first.lstrip().startswith(f"# {name[:2]} "), f"{name}: the first cell is not its title"
    assert re.search(r"\*\*Objectives\b", first), f"{name}: the first cell states no **Objectives**"
    objectives = first.split("**Objectives", 1)[1].split("**Assumes", 1)[0]
    assert len(re.findall(r"^\s*[-*\d]+[.)]?\s+\S", objectives, re.M)) >= 2, (
        f"{name}: list at least two objectives, one per line"
    )
    assert re.search(r"\*\*Assumes\b", first), (
        f"{name}: the first cell does not say what it **Assumes**"
    )


@pytest.mark.parametrize("name", COURSE)
def test_ends_with_a_summary_and_the_next_notebook(name):
    last = _markdown(_notebook(name))[-1]
    assert re.search(r"^#+ Summary", last, re.M), f"{name}: the last cell is not a ## Summary"
    links = _LINK.findall(last)
    position = COURSE.index(name)
    if position == len(COURSE) - 1:
        assert re.search(r"course ends", last, re.I), (
            f"{name}: the last notebook says the course ends"
        )
        assert not links, f"{name}: the last notebook links on to {links}"
        return
    expected = f"{COURSE[position + 1]}.ipynb"
    assert links, f"{name}: the summary links to no notebook (expected {expected})"
    assert links[-1] == expected, f"{name}: links on to {links[-1]}, expected {expected}"
    for link in links:
        target = SOLUTIONS / link
        assert target.exists(), f"{name}: links to {link}, which does not exist"


@pytest.mark.parametrize("name", COURSE)
def test_has_exercises_each_with_a_check_cell(name):
    notebook = _notebook(name)
    exercises = exercise_cells(notebook)
    wanted = MIN_EXERCISES.get(name, 2)
    assert len(exercises) >= wanted, f"{name}: {len(exercises)} exercises, expected >= {wanted}"
    for exercise in exercises:
        assert exercise.check_index is not None, f"{name}: cell {exercise.index} has no check cell"
        check = notebook.cells[exercise.check_index]
        assert check.cell_type == "code" and _CHECKER_CALL.search(check.source), (
            f"{name}: cell {exercise.check_index} after the exercise calls no checker"
        )
        assert "segdmp.checks" in "".join(
            c.source for c in notebook.cells[: exercise.check_index + 1]
        ), f"{name}: the checker of cell {exercise.check_index} is not imported from segdmp.checks"


@pytest.mark.parametrize("name", COURSE)
def test_every_nbval_marker_is_one_nbval_reads(name):
    # nbval honours a marker only when the whole comment is the marker: a reason after it on
    # the same line silently turns the comparison back on
    from nbval.plugin import comment_markers

    for index, cell in enumerate(_notebook(name).cells):
        if cell.cell_type != "code":
            continue
        for line in cell.source.splitlines():
            comment = line.strip().lstrip("#").strip()
            if line.strip().startswith("#") and comment.startswith("NBVAL"):
                assert comment in comment_markers, (
                    f"{name}: cell {index} has {line.strip()!r}, which nbval ignores; put the "
                    "marker alone on its line and the reason on the next"
                )
