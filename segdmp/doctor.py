"""Is this machine ready for the course? The checks behind ``segdmp doctor``.

:func:`check_environment` returns the findings as data (the welcome notebook prints them);
``segdmp doctor`` prints them with versions and paths and exits 1 when a requirement is missing.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
import shutil

from segdmp._paths import assets_dir, datasets_dir
from segdmp._quiet import quiet_c_output

__all__ = ["Finding", "check_environment", "find_chromium"]

# (distribution, import name or None, required for the course)
_PACKAGES = (
    ("numpy", "numpy", True),
    ("scipy", "scipy", True),
    ("pandas", "pandas", True),
    ("matplotlib", "matplotlib", True),
    ("torch", "torch", True),
    ("pybullet", "pybullet", True),
    ("example-robot-data", None, True),
    ("meshcat", "meshcat", True),
    ("scikit-learn", "sklearn", True),
    ("tqdm", "tqdm", True),
    ("jupyterlab", "jupyterlab", True),
    ("ipywidgets", "ipywidgets", True),
    ("nbval", "nbval", False),
    ("nbgrader", "nbgrader", False),
    ("hypothesis", "hypothesis", False),
)

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome")


@dataclasses.dataclass(frozen=True)
class Finding:
    """One fact about the machine.

    Attributes
    ----------
    name : str
        What was checked (a package, "pybullet headless", "assets folder", ...).
    ok : bool
    required : bool
        False for what only the kit's own tests need (test tools, chromium).
    detail : str
        A version, a path, or what is wrong and how to fix it.
    """

    name: str
    ok: bool
    required: bool
    detail: str


def find_chromium() -> str | None:
    """Path of a Chromium-family browser for the headless page tests, or None."""
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def _package(dist: str, module: str | None, required: bool) -> Finding:
    try:
        version = importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        hint = "run `make lab` or `pip install -e .`" if required else "the test extra"
        return Finding(dist, False, required, f"not installed ({hint})")
    if module is not None:
        try:
            with quiet_c_output():  # pybullet prints its build time on import
                importlib.import_module(module)
        except Exception as err:  # installed but broken
            return Finding(dist, False, required, f"{version} is installed but fails: {err}")
    return Finding(dist, True, required, version)


def _lock_finding() -> Finding:
    """Does the environment match ``requirements.lock``? Not required: the course runs with
    other versions, but stored numbers then match only within tolerance."""
    from segdmp._environment import LOCK_NAME, lock_differences

    try:
        differences = lock_differences()
    except FileNotFoundError:
        return Finding("lock", False, False, f"no {LOCK_NAME} beside the kit (an installed copy?)")
    if not differences:
        return Finding("lock", True, False, f"every installed package is the {LOCK_NAME} version")
    shown = "; ".join(str(d) for d in differences[:6])
    more = f" (and {len(differences) - 6} more)" if len(differences) > 6 else ""
    return Finding(
        "lock",
        False,
        False,
        f"{len(differences)} package(s) differ from {LOCK_NAME}: {shown}{more}; stored results"
        " then match only within tolerance (`make clean-venv test` reinstalls from the lock)",
    )


def _cpu_finding() -> Finding:
    """The CPU-specific code paths, which a stored result's provenance also records."""
    from segdmp._environment import describe_cpu_code_paths

    return Finding(
        "cpu code paths",
        True,
        False,
        f"{describe_cpu_code_paths()} (a result made with other code paths matches only within "
        "tolerance)",
    )


def check_environment() -> list[Finding]:
    """Every check ``segdmp doctor`` makes, in the order it prints them."""
    findings = [_package(*entry) for entry in _PACKAGES]
    try:
        import torch

        gpu = torch.cuda.is_available()
        findings.append(
            Finding("torch GPU", True, False, "yes" if gpu else "no (the course runs on the CPU)")
        )
    except Exception as err:
        findings.append(Finding("torch GPU", False, False, f"torch does not start: {err}"))
    try:
        with quiet_c_output():  # pybullet prints its build time and argv on fd 1 / 2
            import pybullet

            client = pybullet.connect(pybullet.DIRECT)
            pybullet.disconnect(client)
        findings.append(Finding("pybullet headless", True, True, "loads and connects (DIRECT)"))
    except Exception as err:
        findings.append(Finding("pybullet headless", False, True, f"does not start: {err}"))
    chromium = find_chromium()
    findings.append(
        Finding(
            "chromium",
            chromium is not None,
            False,
            chromium or "not found (browser tests only: apt-get install chromium)",
        )
    )
    findings.append(_lock_finding())
    findings.append(_cpu_finding())
    for label, folder in (("assets folder", assets_dir()), ("datasets folder", datasets_dir())):
        ok = folder.is_dir()
        detail = str(folder) if ok else f"{folder} is missing (set SEGDMP_HOME to the kit?)"
        findings.append(Finding(label, ok, True, detail))
    return findings
