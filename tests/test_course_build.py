"""The course build: student versions from solutions, conventions, and the staleness check."""

from __future__ import annotations

import shutil
import subprocess
import sys

import nbformat
import pytest

from segdmp._course import (
    BEGIN_SOLUTION,
    CourseError,
    build_course,
    check_conventions,
    stale_notebooks,
    student_version,
)

FIXTURE = "tests/fixtures/course/solutions/01_fixture_speed.ipynb"


def test_student_version_replaces_solutions_and_clears_outputs(repo_root):
    student = nbformat.reads(student_version(repo_root / FIXTURE), as_version=4)
    code = [c for c in student.cells if c.cell_type == "code"]
    exercise = next(c for c in code if "def mean_speed" in c.source)
    assert BEGIN_SOLUTION not in exercise.source
    assert "    raise NotImplementedError()" in exercise.source.splitlines()
    assert "np.linalg.norm" not in exercise.source
    assert all(not c.outputs and c.execution_count is None for c in code)
    assert all("execution" not in c.metadata for c in student.cells)
    # Everything outside the solution region is kept as written.
    solution = nbformat.read(repo_root / FIXTURE, as_version=4)
    assert [c.source for c in student.cells if "def mean_speed" not in c.source] == [
        c.source for c in solution.cells if "def mean_speed" not in c.source
    ]


def test_build_is_deterministic_and_removes_orphans(repo_root, tmp_path):
    out = tmp_path / "notebooks"
    out.mkdir()
    (out / "77_orphan.ipynb").write_text("{}")
    written = build_course(repo_root / FIXTURE.rsplit("/", 1)[0], out)
    assert [p.name for p in written] == ["01_fixture_speed.ipynb"]
    assert not (out / "77_orphan.ipynb").exists()
    first = (out / "01_fixture_speed.ipynb").read_bytes()
    build_course(repo_root / FIXTURE.rsplit("/", 1)[0], out)
    assert (out / "01_fixture_speed.ipynb").read_bytes() == first


def test_staleness_is_detected_when_a_solution_changes(repo_root, tmp_path):
    solutions, notebooks = tmp_path / "solutions", tmp_path / "notebooks"
    shutil.copytree(repo_root / FIXTURE.rsplit("/", 1)[0], solutions)
    build_course(solutions, notebooks)
    assert stale_notebooks(solutions, notebooks) == []

    # An instructor edits the solution but forgets `make notebooks`.
    notebook = nbformat.read(solutions / "01_fixture_speed.ipynb", as_version=4)
    notebook.cells[0].source += "\nA sentence added later."
    nbformat.write(notebook, solutions / "01_fixture_speed.ipynb")
    assert stale_notebooks(solutions, notebooks) == [
        "01_fixture_speed.ipynb (differs from solutions/01_fixture_speed.ipynb)"
    ]
    # The CLI check fails the same way, and passes again after a build.
    cli = [sys.executable, "-m", "segdmp", "course"]
    paths = ["--solutions", str(solutions), "--notebooks", str(notebooks)]
    result = subprocess.run([*cli, "check", *paths], capture_output=True, text=True)
    assert result.returncode == 1 and "run `make notebooks`" in result.stderr
    subprocess.run([*cli, "build", *paths], check=True, capture_output=True)
    assert subprocess.run([*cli, "check", *paths], capture_output=True).returncode == 0

    (notebooks / "01_fixture_speed.ipynb").unlink()
    assert stale_notebooks(solutions, notebooks) == ["01_fixture_speed.ipynb (missing)"]


def test_repository_notebooks_are_current(repo_root):
    stale = stale_notebooks(repo_root / "solutions", repo_root / "notebooks")
    assert stale == [], f"notebooks/ is stale, run `make notebooks`: {stale}"


def _write(path, cells):
    notebook = nbformat.v4.new_notebook()
    notebook.cells = cells
    nbformat.write(notebook, path)
    return path


def test_conventions_are_enforced(tmp_path):
    code = nbformat.v4.new_code_cell
    top_level = f"{BEGIN_SOLUTION}\nx = 1\n### END SOLUTION"
    in_function = f"def f():\n    {BEGIN_SOLUTION}\n    return 1\n    ### END SOLUTION"
    with pytest.raises(CourseError, match="name must look like"):
        check_conventions(_write(tmp_path / "Notebook.ipynb", []))
    with pytest.raises(CourseError, match="must sit inside a function"):
        check_conventions(
            _write(tmp_path / "01_a.ipynb", [code(top_level), code("checks.check_x(x)")])
        )
    with pytest.raises(CourseError, match="followed by a check cell"):
        check_conventions(_write(tmp_path / "02_b.ipynb", [code(in_function)]))
    with pytest.raises(CourseError, match="must call a segdmp.checks"):
        check_conventions(_write(tmp_path / "03_c.ipynb", [code(in_function), code("f()")]))
    with pytest.raises(CourseError, match="unbalanced"):
        check_conventions(
            _write(tmp_path / "04_d.ipynb", [code(f"def f():\n    {BEGIN_SOLUTION}")])
        )
    check_conventions(
        _write(tmp_path / "05_e.ipynb", [code(in_function), code("checks.check_f(f)")])
    )


def test_every_solution_follows_the_conventions(repo_root):
    for path in sorted((repo_root / "solutions").glob("*.ipynb")):
        check_conventions(path)


def test_execute_names_an_unknown_notebook(tmp_path, capsys):
    from segdmp.cli import main

    assert main(["course", "execute", "--solutions", str(tmp_path), "07_missing.ipynb"]) == 2
    assert "no notebook '07_missing.ipynb'" in capsys.readouterr().err
