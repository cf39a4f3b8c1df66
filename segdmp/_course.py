"""The course build: student notebooks generated from the instructor solutions.

``solutions/NN_name.ipynb`` is the source of every notebook. Exercises sit between
``### BEGIN SOLUTION`` and ``### END SOLUTION``; the student version in ``notebooks/`` has those
regions replaced by ``raise NotImplementedError()`` (indentation kept) and all outputs cleared,
using nbgrader's preprocessors through nbconvert, without a course database.

Conventions the build checks (:func:`check_conventions`):

- the file name is ``NN_name.ipynb`` (two digits, lower-case words joined by ``_``);
- an exercise cell defines a function (the solution region is indented inside it), so the student
  version defines a stub instead of failing at import time;
- the code cell right after an exercise cell is its check cell and calls a ``check_...(...)``
  function from :mod:`segdmp.checks`, which reports a stub as "NOT DONE" instead of raising.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import nbformat

from segdmp._atomic import atomic_write_text

__all__ = [
    "BEGIN_SOLUTION",
    "END_SOLUTION",
    "CourseError",
    "student_version",
    "execute_solution",
    "build_course",
    "stale_notebooks",
    "check_conventions",
    "exercise_cells",
]

BEGIN_SOLUTION = "### BEGIN SOLUTION"
END_SOLUTION = "### END SOLUTION"
_NAME = re.compile(r"^\d\d_[a-z0-9]+(_[a-z0-9]+)*\.ipynb$")
_CHECK_CALL = re.compile(r"\bcheck_\w+\(")
_PREPROCESSORS = (
    "nbgrader.preprocessors.ClearSolutions",
    "nbgrader.preprocessors.ClearHiddenTests",
    "nbgrader.preprocessors.ClearMarkScheme",
    "nbgrader.preprocessors.ClearOutput",
)


class CourseError(ValueError):
    """A solution notebook breaks the course conventions; the message names file and cell."""


@dataclass(frozen=True)
class ExerciseCell:
    """An exercise cell and the check cell after it (indices into ``nb.cells``)."""

    index: int
    check_index: int | None


def _exporter():
    # nbgrader pulls in a database layer at import: import it only when building.
    from nbconvert.exporters import NotebookExporter
    from traitlets.config import Config

    config = Config()
    config.NotebookExporter.preprocessors = list(_PREPROCESSORS)
    for name in ("ClearSolutions", "ClearHiddenTests", "ClearMarkScheme"):
        config[name].enforce_metadata = False
    return NotebookExporter(config=config)


def student_version(solution_path: str | Path) -> str:
    """The student notebook (JSON text) generated from one solution notebook."""
    solution_path = Path(solution_path)
    check_conventions(solution_path)
    body, _ = _exporter().from_filename(str(solution_path))
    # Re-serialise through nbformat so the text is canonical whatever nbconvert's writer did.
    notebook = nbformat.reads(body, as_version=4)
    _strip_run_metadata(notebook)
    return nbformat.writes(notebook) + "\n"


def _strip_run_metadata(notebook: nbformat.NotebookNode) -> None:
    # Execution timings and widget state change on every run and mean nothing to a reader.
    notebook.metadata.pop("widgets", None)
    for cell in notebook.cells:
        cell.metadata.pop("execution", None)


def execute_solution(solution_path: str | Path, timeout_s: int = 300) -> None:
    """Run a solution notebook top to bottom and store its outputs in place (atomically).

    The kernel starts in the notebook's folder, as nbval and JupyterLab start it. Timings are
    not recorded, so re-running an unchanged notebook changes only what its cells print.
    """
    from nbclient import NotebookClient

    solution_path = Path(solution_path)
    notebook = check_conventions(solution_path)
    client = NotebookClient(
        notebook,
        timeout=timeout_s,
        kernel_name="python3",
        record_timing=False,
        resources={"metadata": {"path": str(solution_path.parent)}},
    )
    client.execute()
    _strip_run_metadata(notebook)
    atomic_write_text(solution_path, nbformat.writes(notebook) + "\n")


def build_course(solutions_dir: str | Path, notebooks_dir: str | Path) -> list[Path]:
    """Write ``notebooks_dir/NN_name.ipynb`` for every solution; remove orphaned student files.

    Returns the paths written. Each file is written atomically.
    """
    solutions_dir, notebooks_dir = Path(solutions_dir), Path(notebooks_dir)
    written = []
    sources = sorted(solutions_dir.glob("*.ipynb"))
    for source in sources:
        target = notebooks_dir / source.name
        atomic_write_text(target, student_version(source))
        written.append(target)
    names = {s.name for s in sources}
    for orphan in sorted(notebooks_dir.glob("*.ipynb")):
        if orphan.name not in names:
            orphan.unlink()
    return written


def stale_notebooks(solutions_dir: str | Path, notebooks_dir: str | Path) -> list[str]:
    """Names of student notebooks that are missing, orphaned or differ from a fresh build."""
    solutions_dir, notebooks_dir = Path(solutions_dir), Path(notebooks_dir)
    stale = []
    sources = sorted(solutions_dir.glob("*.ipynb"))
    for source in sources:
        target = notebooks_dir / source.name
        if not target.is_file():
            stale.append(f"{target.name} (missing)")
        elif _canonical(target.read_text(encoding="utf-8")) != _canonical(student_version(source)):
            stale.append(f"{target.name} (differs from solutions/{source.name})")
    names = {s.name for s in sources}
    stale += [
        f"{p.name} (no solution)"
        for p in sorted(notebooks_dir.glob("*.ipynb"))
        if p.name not in names
    ]
    return stale


def _canonical(text: str) -> str:
    return json.dumps(json.loads(text), sort_keys=True)


def exercise_cells(notebook: nbformat.NotebookNode) -> list[ExerciseCell]:
    """Exercise cells (holding a solution region) and the code cell that follows each."""
    found = []
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type == "code" and BEGIN_SOLUTION in cell.source:
            following = [
                j
                for j in range(index + 1, len(notebook.cells))
                if notebook.cells[j].cell_type == "code"
            ]
            found.append(ExerciseCell(index, following[0] if following else None))
    return found


def check_conventions(solution_path: str | Path) -> nbformat.NotebookNode:
    """Read a solution notebook and raise :class:`CourseError` where it breaks a convention."""
    solution_path = Path(solution_path)
    if not _NAME.match(solution_path.name):
        raise CourseError(f"{solution_path}: name must look like 'NN_lower_case_words.ipynb'")
    notebook = nbformat.read(solution_path, as_version=4)
    for exercise in exercise_cells(notebook):
        where = f"{solution_path}: cell {exercise.index}"
        source = notebook.cells[exercise.index].source
        if source.count(BEGIN_SOLUTION) != source.count(END_SOLUTION):
            raise CourseError(f"{where}: unbalanced {BEGIN_SOLUTION} / {END_SOLUTION}")
        for line in source.splitlines():
            if line.strip() == BEGIN_SOLUTION and not line.startswith((" ", "\t")):
                raise CourseError(
                    f"{where}: the solution region must sit inside a function, so the student "
                    "version defines a stub instead of raising when the cell runs"
                )
        if exercise.check_index is None:
            raise CourseError(f"{where}: an exercise must be followed by a check cell")
        check = notebook.cells[exercise.check_index].source
        if not _CHECK_CALL.search(check):
            raise CourseError(
                f"{solution_path}: cell {exercise.check_index} must call a segdmp.checks "
                f"checker (check_...) for the exercise in cell {exercise.index}"
            )
    return notebook
