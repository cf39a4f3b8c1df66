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
    lab_metadata,
    normalise_metadata,
    notebook_differences,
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
    expected = (
        "01_fixture_speed.ipynb: cell 0 (markdown) differs from "
        "solutions/01_fixture_speed.ipynb at line 3: nothing here, "
        "'A sentence added later.' in the build"
    )
    assert stale_notebooks(solutions, notebooks) == [expected]
    # The CLI check fails the same way, names the difference, and passes again after a build.
    cli = [sys.executable, "-m", "segdmp", "course"]
    paths = ["--solutions", str(solutions), "--notebooks", str(notebooks)]
    result = subprocess.run([*cli, "check", *paths], capture_output=True, text=True)
    assert result.returncode == 1 and "run `make notebooks`" in result.stderr
    assert expected in result.stderr
    subprocess.run([*cli, "build", *paths], check=True, capture_output=True)
    assert subprocess.run([*cli, "check", *paths], capture_output=True).returncode == 0

    (notebooks / "01_fixture_speed.ipynb").unlink()
    assert stale_notebooks(solutions, notebooks) == ["01_fixture_speed.ipynb: missing"]
    (notebooks / "01_fixture_speed.ipynb").write_text("{not json")
    (stale,) = stale_notebooks(solutions, notebooks)
    assert stale.startswith("01_fixture_speed.ipynb: not a readable notebook")
    (notebooks / "02_orphan.ipynb").write_text("{}")
    assert stale_notebooks(solutions, notebooks)[-1] == (
        "02_orphan.ipynb: no solutions/02_orphan.ipynb to build it from"
    )


@pytest.fixture
def built_course(repo_root, tmp_path):
    """A solutions/ and a freshly built notebooks/ of the fixture course."""
    solutions, notebooks = tmp_path / "solutions", tmp_path / "notebooks"
    shutil.copytree(repo_root / FIXTURE.rsplit("/", 1)[0], solutions)
    build_course(solutions, notebooks)
    return solutions, notebooks, notebooks / "01_fixture_speed.ipynb"


def test_staleness_ignores_what_the_lab_and_a_run_write(built_course):
    solutions, notebooks, path = built_course
    notebook = nbformat.read(path, as_version=4)
    # What JupyterLab writes on another machine, and what opening, running and saving adds.
    notebook.metadata.kernelspec.display_name = "Python 3"
    notebook.metadata.language_info.version = "3.13.1"
    notebook.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {}}
    for number, cell in enumerate(notebook.cells):
        cell.id = f"lab-{number}"
        cell.metadata["collapsed"] = False
        cell.metadata["jupyter"] = {"source_hidden": False}
        cell.metadata["execution"] = {"iopub.status.busy": "2026-12-18T03:00:00Z"}
    nbformat.write(notebook, path)
    assert stale_notebooks(solutions, notebooks) == []


def test_staleness_names_each_real_difference(built_course):
    solutions, notebooks, path = built_course
    notebook = nbformat.read(path, as_version=4)
    code = [i for i, c in enumerate(notebook.cells) if c.cell_type == "code"]
    notebook.cells[code[0]].outputs = [nbformat.v4.new_output("stream", text="ran\n")]
    notebook.cells[code[0]].execution_count = 1
    notebook.cells[code[1]].metadata["tags"] = ["raises-exception"]
    notebook.cells[2].cell_type = "raw"
    notebook.cells[2].pop("outputs", None)
    notebook.cells[2].pop("execution_count", None)
    # A cell inserted near the top is reported once, not as every later cell differing.
    notebook.cells.insert(1, nbformat.v4.new_markdown_cell("A note of mine."))
    nbformat.write(notebook, path)
    found = {line.split(": ", 1)[1] for line in stale_notebooks(solutions, notebooks)}
    origin = "solutions/01_fixture_speed.ipynb"
    assert found == {
        f"cell 1 (markdown 'A note of mine.') is not in {origin}",
        f"cell 3 is raw, the build of {origin} has markdown",
        f"cell {code[1] + 1} tags ['raises-exception'] here, None in the build of {origin}",
        f"cell {code[0] + 1} stores the outputs of a run (a student version has none)",
    }
    # A removed cell is named by its content.
    notebook = nbformat.read(path, as_version=4)
    del notebook.cells[-1]
    build_course(solutions, notebooks)
    built = nbformat.read(path, as_version=4)
    last = built.cells[-1]
    del built.cells[-1]
    nbformat.write(built, path)
    (line,) = stale_notebooks(solutions, notebooks)
    assert f"the build of {origin} has a cell ({last.cell_type} " in line
    assert line.endswith("that is not here, at the end")


def test_a_difference_in_the_last_newline_is_named():
    built = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("x\ny")])
    found = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("x\ny\n")])
    assert notebook_differences(built, found) == [
        "cell 0 (markdown) differs from the solution in its last newline"
    ]
    assert notebook_differences(built, built) == []


def test_notebooks_carry_the_metadata_a_running_kernel_gives_the_lab(repo_root):
    """The lab copies the kernelspec and the kernel's kernel_info reply into the notebook."""
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import start_new_kernel

    expected = lab_metadata()
    spec = KernelSpecManager().get_kernel_spec(expected["kernelspec"]["name"])
    assert spec.display_name == expected["kernelspec"]["display_name"]
    assert spec.language == expected["kernelspec"]["language"]
    manager, client = start_new_kernel(kernel_name="python3")
    try:
        reply = client.kernel_info(reply=True, timeout=60)
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    assert reply["content"]["language_info"] == expected["language_info"]

    student = nbformat.reads(student_version(repo_root / FIXTURE), as_version=4)
    assert student.metadata.kernelspec == expected["kernelspec"]
    assert student.metadata.language_info == expected["language_info"]
    kernelspec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    stale = nbformat.v4.new_notebook(metadata={"kernelspec": kernelspec, "widgets": {}})
    timing = {"execution": {"shell.execute_reply": "2026-12-18T03:00:00Z"}}
    stale.cells = [nbformat.v4.new_code_cell("1", metadata=timing)]
    normalise_metadata(stale)
    assert stale.metadata == expected and stale.cells[0].metadata == {}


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
