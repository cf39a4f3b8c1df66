"""What committed notebooks may hold: outputs in solutions, none in notebooks, no machine paths."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = sorted((REPO_ROOT / "solutions").glob("*.ipynb")) + [
    REPO_ROOT / "tests/fixtures/course/solutions/01_fixture_speed.ipynb"
]
MACHINE = re.compile(r"(/root/|/tmp/|/home/[^/]+/|site-packages/|/work/)")
ADDRESS = re.compile(r" at 0x[0-9a-fA-F]{6,}>")


def _texts(cell):
    for out in cell.get("outputs", []):
        yield (
            out.get("output_type", ""),
            out.get("text", "") + out.get("data", {}).get("text/plain", ""),
        )


@pytest.mark.parametrize("path", SOLUTIONS, ids=[p.name for p in SOLUTIONS])
def test_solution_outputs_are_clean(path):
    notebook = nbformat.read(path, as_version=4)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert any(c.outputs for c in code), f"{path.name}: no stored outputs for nbval to compare"
    for index, cell in enumerate(notebook.cells):
        assert "execution" not in cell.metadata, f"{path.name}: cell {index} stores run timings"
        for kind, text in _texts(cell):
            assert kind != "error", f"{path.name}: cell {index} stores an error"
            assert not MACHINE.search(text), f"{path.name}: cell {index} prints a machine path"
            assert not ADDRESS.search(text), f"{path.name}: cell {index} prints a memory address"


def test_student_notebooks_have_no_outputs():
    for path in sorted((REPO_ROOT / "notebooks").glob("*.ipynb")):
        notebook = nbformat.read(path, as_version=4)
        assert all(not c.get("outputs") for c in notebook.cells), path.name


COMMITTED = SOLUTIONS + sorted((REPO_ROOT / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize(
    "path", COMMITTED, ids=[p.relative_to(REPO_ROOT).as_posix() for p in COMMITTED]
)
def test_committed_notebooks_carry_the_lab_metadata(path):
    """Opening a notebook in JupyterLab rewrites a kernelspec or language_info that differs
    from its kernel's (and autosaves it); committed notebooks carry the lab's already. The
    Python version is this machine's, so it is not compared."""
    from segdmp._course import lab_metadata

    expected = lab_metadata()
    metadata = nbformat.read(path, as_version=4).metadata
    assert metadata.get("kernelspec") == expected["kernelspec"], (
        f"{path.name}: kernelspec {metadata.get('kernelspec')}, the lab writes "
        f"{expected['kernelspec']} (make solutions / make notebooks write it)"
    )
    language = dict(metadata.get("language_info", {}))
    assert language.pop("version", None), f"{path.name}: language_info has no version"
    del expected["language_info"]["version"]
    assert language == expected["language_info"], f"{path.name}: language_info {language}"
    assert "widgets" not in metadata, f"{path.name}: stores widget state"
