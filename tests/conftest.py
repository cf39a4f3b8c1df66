"""Shared test fixtures. The Makefile sets OMP_NUM_THREADS=1 and MPLBACKEND=Agg for tests."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

os.environ.setdefault("MPLBACKEND", "Agg")

# The same command draws the same examples (hypothesis derandomised), and no example database is
# written into the checkout; HYPOTHESIS_PROFILE=explore draws fresh ones for a local search.
settings.register_profile("segdmp", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False, database=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "segdmp"))

REPO_ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The checkout under test."""
    return REPO_ROOT
