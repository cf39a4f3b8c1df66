"""`segdmp --version`, `segdmp doctor`, and the numeric core importing no torch or pybullet."""

from __future__ import annotations

import pkgutil
import subprocess
import sys

import pytest

import segdmp


def run(*args, env=None):
    return subprocess.run(
        [sys.executable, "-m", "segdmp", *args], capture_output=True, text=True, env=env
    )


def test_version():
    result = run("--version")
    assert result.returncode == 0
    assert result.stdout.strip() == f"segdmp {segdmp.__version__}"


def test_doctor_reports_a_ready_machine():
    result = run("doctor")
    assert result.returncode == 0, result.stderr
    for expected in ("torch", "pybullet headless", "torch GPU", "chromium", "assets folder"):
        assert expected in result.stdout
    assert result.stdout.rstrip().endswith("all good")
    assert "build time" not in result.stdout + result.stderr  # pybullet's banner is silenced


def test_doctor_fails_clearly_when_the_kit_files_are_missing(tmp_path):
    import os

    env = dict(os.environ, SEGDMP_HOME=str(tmp_path))
    result = run("doctor", env=env)
    assert result.returncode == 1
    assert "datasets folder:" in result.stderr and "is missing" in result.stderr


def test_check_environment_reports_findings_as_data(tmp_path, monkeypatch):
    from segdmp.doctor import check_environment

    findings = {f.name: f for f in check_environment()}
    assert findings["numpy"].ok and findings["numpy"].required
    assert findings["pybullet headless"].ok
    monkeypatch.setenv("SEGDMP_HOME", str(tmp_path))
    missing = {f.name: f for f in check_environment()}
    assert not missing["assets folder"].ok and "is missing" in missing["assets folder"].detail


def test_no_command_prints_help():
    result = run()
    assert result.returncode == 2 and "COMMAND" in result.stdout


HEAVY_PACKAGES = (
    "segdmp.cnn",
    "segdmp.sim",
    "segdmp.viz",
    "segdmp.experiments",
    "segdmp.cli",
    "segdmp.datasets",
    "segdmp.checks.cnn_insertion_detection",  # checks against segdmp.cnn, which is torch
)


def _numeric_core_modules():
    names = []
    for info in pkgutil.walk_packages(segdmp.__path__, "segdmp."):
        if info.name.startswith(HEAVY_PACKAGES) or info.name in ("segdmp.__main__",):
            continue
        if info.name.rsplit(".", 1)[-1].startswith("_") and info.name.count(".") > 1:
            continue  # private modules are covered through their package
        names.append(info.name)
    return names


@pytest.mark.parametrize("module", _numeric_core_modules())
def test_numeric_core_imports_no_torch_or_pybullet(module):
    code = (
        f"import sys, {module}; "
        "bad = [m for m in ('torch', 'pybullet', 'meshcat') if m in sys.modules]; "
        "print(','.join(bad))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "", f"{module} imports {result.stdout.strip()}"


def test_version_does_not_import_heavy_libraries():
    code = (
        "import sys; from segdmp.cli import build_parser; build_parser(); "
        "print(','.join(m for m in ('torch', 'pybullet') if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0 and result.stdout.strip() == "", result.stdout + result.stderr
