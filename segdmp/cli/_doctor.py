"""``segdmp doctor``: is this machine ready for the course?"""

from __future__ import annotations

import argparse
import importlib
import importlib.metadata
import shutil
import sys

from segdmp._paths import assets_dir, datasets_dir

# (distribution, import name, required)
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


def find_chromium() -> str | None:
    """Path of a Chromium-family browser for the headless page tests, or None."""
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "doctor", help="check packages, pybullet, torch, chromium and the kit's files"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from segdmp import __version__

    problems: list[str] = []
    print(f"segdmp {__version__} on Python {sys.version.split()[0]}")
    print("packages:")
    for dist, module, required in _PACKAGES:
        try:
            version = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            version = None
        if version is not None and module is not None:
            try:
                importlib.import_module(module)
            except Exception as err:  # installed but broken
                version = None
                problems.append(f"{dist} is installed but does not import: {err}")
        label = version or ("MISSING" if required else "not installed (test extra)")
        print(f"  {dist:<20} {label}")
        if version is None and required:
            problems.append(f"{dist} is missing: run `make lab` or `pip install -e .`")

    try:
        import torch

        gpu = "yes" if torch.cuda.is_available() else "no (the course runs on the CPU)"
        print(f"torch sees a GPU: {gpu}")
    except Exception:
        pass

    try:
        import pybullet
        import pybullet_data  # noqa: F401

        client = pybullet.connect(pybullet.DIRECT)
        pybullet.disconnect(client)
        print("pybullet: loads and connects headless (DIRECT)")
    except Exception as err:
        problems.append(f"pybullet does not start headless: {err}")

    chromium = find_chromium()
    print(f"chromium (browser tests only): {chromium or 'not found (apt-get install chromium)'}")

    for label, folder in (("assets", assets_dir()), ("datasets", datasets_dir())):
        state = "" if folder.is_dir() else "  MISSING"
        print(f"{label}: {folder}{state}")
        if not folder.is_dir():
            problems.append(f"the kit's {label} folder {folder} is missing (set SEGDMP_HOME?)")

    if problems:
        print("problems:", file=sys.stderr)
        for problem in problems:
            print(f"  - {problem}", file=sys.stderr)
        return 1
    print("all good")
    return 0
