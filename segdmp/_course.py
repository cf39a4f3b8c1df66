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

Every notebook the tooling writes carries the metadata JupyterLab itself writes when it opens
the notebook on the kit's kernel (:func:`lab_metadata`): the lab replaces a kernelspec or a
``language_info`` that differs from its kernel's and marks the notebook modified, so that merely
opening a notebook would otherwise rewrite it at the next autosave. The staleness check
(:func:`stale_notebooks`) compares only what the build determines (cell types, sources, tags,
nbgrader metadata, attachments) and names each difference.
"""

from __future__ import annotations

import difflib
import json
import re
import sys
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
    "lab_metadata",
    "normalise_metadata",
    "notebook_differences",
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
    normalise_metadata(notebook)
    return nbformat.writes(notebook) + "\n"


def lab_metadata() -> dict:
    """The notebook metadata JupyterLab writes for the kit's kernel on this interpreter.

    JupyterLab copies the running kernel's spec (``name``, ``display_name``, ``language``) into
    ``metadata.kernelspec`` and the kernel's ``kernel_info`` reply into
    ``metadata.language_info``. The spec is ipykernel's own; ``language_info`` is what
    ipykernel's kernel replies (the tests compare it with a running kernel's reply), written
    out here because importing ipykernel's kernel module would switch ``tqdm.auto`` to its
    notebook bars for the rest of the process. ``language_info.version`` is this interpreter's
    Python version: on another Python the lab updates it when the notebook opens.
    """
    from ipykernel.kernelspec import KERNEL_NAME, get_kernel_dict

    spec = get_kernel_dict()
    return {
        "kernelspec": {
            "display_name": spec["display_name"],
            "language": spec["language"],
            "name": KERNEL_NAME,
        },
        "language_info": {
            "codemirror_mode": {"name": "ipython", "version": sys.version_info[0]},
            "file_extension": ".py",
            "mimetype": "text/x-python",
            "name": "python",
            "nbconvert_exporter": "python",
            "pygments_lexer": "ipython3",
            "version": sys.version.split()[0],
        },
    }


def normalise_metadata(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Give ``notebook`` (in place) the lab's metadata and drop what changes on every run.

    Sets ``kernelspec`` and ``language_info`` to :func:`lab_metadata`; removes the widget state
    and per-cell execution timings, which change on every run and mean nothing to a reader.
    Other metadata and every cell's content are kept. Returns the notebook.
    """
    notebook.metadata.update(nbformat.from_dict(lab_metadata()))
    notebook.metadata.pop("widgets", None)
    for cell in notebook.cells:
        cell.metadata.pop("execution", None)
    return notebook


def execute_solution(solution_path: str | Path, timeout_s: int = 300) -> None:
    """Run a solution notebook top to bottom and store its outputs in place (atomically).

    The kernel starts in the notebook's folder, as nbval and JupyterLab start it. Timings are
    not recorded and the metadata is the lab's (:func:`normalise_metadata`), so re-running an
    unchanged notebook changes only what its cells print, and opening it in the lab changes
    nothing.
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
    normalise_metadata(notebook)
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
    """How ``notebooks_dir`` differs from a fresh build of ``solutions_dir``; empty when current.

    One line per difference, each starting with the student notebook's name: a missing or
    orphaned notebook, one that cannot be read, and the differences
    :func:`notebook_differences` finds. Metadata the build does not determine (kernelspec,
    ``language_info``, cell ids, widget state, collapsed or scrolled outputs) is ignored, so a
    notebook opened and saved in JupyterLab is still current; one saved after a run is reported
    for the outputs it then stores.
    """
    solutions_dir, notebooks_dir = Path(solutions_dir), Path(notebooks_dir)
    stale = []
    sources = sorted(solutions_dir.glob("*.ipynb"))
    for source in sources:
        target = notebooks_dir / source.name
        if not target.is_file():
            stale.append(f"{target.name}: missing")
            continue
        try:
            found = nbformat.read(target, as_version=4)
        except Exception as err:  # nbformat raises several types for a broken file
            stale.append(f"{target.name}: not a readable notebook ({err})")
            continue
        built = nbformat.reads(student_version(source), as_version=4)
        stale += [
            f"{target.name}: {difference}"
            for difference in notebook_differences(built, found, f"solutions/{source.name}")
        ]
    names = {s.name for s in sources}
    stale += [
        f"{p.name}: no solutions/{p.name} to build it from"
        for p in sorted(notebooks_dir.glob("*.ipynb"))
        if p.name not in names
    ]
    return stale


def _cell_content(cell: nbformat.NotebookNode) -> tuple:
    """What the build determines in a cell; everything else is the lab's or the run's."""
    return (
        cell.cell_type,
        cell.source,
        tuple(cell.metadata.get("tags", ())),
        json.dumps(cell.metadata.get("nbgrader"), sort_keys=True),
        json.dumps(cell.get("attachments"), sort_keys=True),
    )


def _quote(text: str, limit: int = 60) -> str:
    return repr(text if len(text) <= limit else text[: limit - 3] + "...")


def _summary(cell: nbformat.NotebookNode) -> str:
    first = next((line for line in cell.source.splitlines() if line.strip()), "")
    return f"{cell.cell_type} {_quote(first.strip())}"


def _cell_difference(index: int, built, found, origin: str) -> list[str]:
    where = f"cell {index}"
    if built.cell_type != found.cell_type:
        return [f"{where} is {found.cell_type}, the build of {origin} has {built.cell_type}"]
    found_diff = []
    if built.source != found.source:
        ours, theirs = found.source.splitlines(), built.source.splitlines()
        line = next(
            (n for n, (a, b) in enumerate(zip(ours, theirs, strict=False)) if a != b),
            min(len(ours), len(theirs)),
        )
        if line >= max(len(ours), len(theirs)):  # the same lines, another line ending
            found_diff.append(
                f"{where} ({found.cell_type}) differs from {origin} in its last newline"
            )
        else:
            here = _quote(ours[line]) if line < len(ours) else "nothing"
            there = _quote(theirs[line]) if line < len(theirs) else "nothing"
            found_diff.append(
                f"{where} ({found.cell_type}) differs from {origin} at line {line + 1}: "
                f"{here} here, {there} in the build"
            )
    for key in ("tags", "nbgrader"):
        ours, theirs = found.metadata.get(key), built.metadata.get(key)
        if json.dumps(ours, sort_keys=True) != json.dumps(theirs, sort_keys=True):
            found_diff.append(f"{where} {key} {ours!r} here, {theirs!r} in the build of {origin}")
    if json.dumps(found.get("attachments"), sort_keys=True) != json.dumps(
        built.get("attachments"), sort_keys=True
    ):
        found_diff.append(f"{where} attachments differ from the build of {origin}")
    return found_diff


def notebook_differences(
    built: nbformat.NotebookNode, found: nbformat.NotebookNode, origin: str = "the solution"
) -> list[str]:
    """The differences that matter between a fresh student build and the notebook on disk.

    Cells are aligned by content (:class:`difflib.SequenceMatcher`), so an inserted cell is
    reported once rather than as every later cell differing. Reported: cells missing on either
    side, a changed cell type, source (with the first differing line), tags, nbgrader metadata
    or attachments, and code cells that store outputs (a student version stores none). Cell
    indices are those of ``found``. ``origin`` names the solution in the messages.
    """
    ours = [_cell_content(cell) for cell in found.cells]
    theirs = [_cell_content(cell) for cell in built.cells]
    differences = []
    matcher = difflib.SequenceMatcher(None, theirs, ours, autojunk=False)
    for tag, i1, i2, j1, j2 in matcher.get_opcodes():
        if tag == "equal":
            continue
        if tag == "replace" and i2 - i1 == j2 - j1:
            for i, j in zip(range(i1, i2), range(j1, j2), strict=True):
                differences += _cell_difference(j, built.cells[i], found.cells[j], origin)
            continue
        place = f"before cell {j1}" if j1 < len(found.cells) else "at the end"
        for i in range(i1, i2):
            differences.append(
                f"the build of {origin} has a cell ({_summary(built.cells[i])}) that is not "
                f"here, {place}"
            )
        for j in range(j1, j2):
            differences.append(f"cell {j} ({_summary(found.cells[j])}) is not in {origin}")
    for j, cell in enumerate(found.cells):
        if cell.cell_type == "code" and (cell.get("outputs") or cell.get("execution_count")):
            differences.append(f"cell {j} stores the outputs of a run (a student version has none)")
    return differences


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
