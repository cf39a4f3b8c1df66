"""Command-line options shared by the commands that spread work over Dask workers.

``--jobs N`` starts an embedded local cluster of N worker processes (one thread each, on
127.0.0.1); ``--scheduler ADDRESS`` (or ``DASK_SCHEDULER_ADDRESS``) uses an existing cluster
instead. See :mod:`segdmp._parallel`.
"""

from __future__ import annotations

import argparse

from segdmp.cli._arguments import integer_in

__all__ = ["add_cluster_arguments", "MAX_LOCAL_JOBS"]

MAX_LOCAL_JOBS = 256
"""More local worker processes than this is a typo, not a machine."""


def add_cluster_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--jobs`` and ``--scheduler``."""
    parser.add_argument(
        "--jobs",
        type=integer_in(1, MAX_LOCAL_JOBS, "--jobs"),
        default=1,
        help="worker processes of an embedded local Dask cluster, one thread each, on "
        "127.0.0.1 (default 1: in this process)",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (default: "
        "DASK_SCHEDULER_ADDRESS when set); results come back to this process, which writes "
        "every file, so workers need no shared file system",
    )
