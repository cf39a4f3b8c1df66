"""Where the kit's shipped files live.

A source checkout keeps ``assets/`` and ``datasets/`` beside the package. ``SEGDMP_HOME`` points
the kit at another checkout (for example an installed package used with a course folder).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["kit_root", "assets_dir", "datasets_dir"]


def kit_root() -> Path:
    """The folder that holds ``assets/`` and ``datasets/``."""
    env = os.environ.get("SEGDMP_HOME")
    if env:
        return Path(env).resolve()
    return Path(__file__).resolve().parent.parent


def assets_dir() -> Path:
    """``assets/``: URDFs, meshes and trained weights."""
    return kit_root() / "assets"


def datasets_dir() -> Path:
    """``datasets/``: the shipped demonstration sets."""
    return kit_root() / "datasets"
