"""Silencing what C libraries (pybullet) print straight to the process's stdout and stderr."""

from __future__ import annotations

import contextlib
import os
import sys

__all__ = ["quiet_c_output"]


@contextlib.contextmanager
def quiet_c_output():
    """Silence pybullet's C-level prints ("pybullet build time", "argv[0]=", URDF warnings),
    which would otherwise mix into a command's output (e.g. ``segdmp replay --json``) and into
    notebook outputs.

    The process's file descriptors 1 and 2 are redirected, not ``sys.stdout``: in a Jupyter
    kernel ``sys.stdout`` is a pipe of the kernel's own, while C code writes to fd 1 and 2,
    which ipykernel forwards into the notebook.
    """
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    saved = [os.dup(fd) for fd in (1, 2)]
    try:
        with open(os.devnull, "wb") as devnull:
            for fd in (1, 2):
                os.dup2(devnull.fileno(), fd)
        yield
    finally:
        _flush_c_stdio()  # C stdio buffers what pybullet printed: drop it while silenced
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


def _flush_c_stdio() -> None:
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass
