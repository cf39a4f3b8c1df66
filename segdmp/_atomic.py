"""Atomic file writes: write to a temporary file beside the target, then rename.

An interrupted write (Ctrl-C, a killed job) leaves either the old file or the new one, never a
truncated file that a later loader would trip over.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_write", "atomic_write_bytes", "atomic_write_text", "check_writable"]


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "wb") -> Iterator[IO]:
    """Open a temporary file next to ``path``; on success rename it onto ``path``.

    Parameters
    ----------
    path : path-like
        The final file. Its folder is created when missing.
    mode : {"wb", "w"}
        Binary or text mode.
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"atomic_write: mode must be 'wb' or 'w', got {mode!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file private (0600); give it the permissions open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, mode, **({"encoding": "utf-8"} if mode == "w" else {})) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_write(path, "wb") as handle:
        handle.write(data)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_write(path, "w") as handle:
        handle.write(text)


def check_writable(path: str | os.PathLike) -> Path:
    """Refuse, before any work is done, a file that could not be written; return it as a Path.

    Probes the nearest existing folder on the way to ``path`` by creating (and removing) a
    temporary file there, which is what :func:`atomic_write` will do.

    Raises
    ------
    ValueError
        When ``path`` is a folder, or its folder cannot be created or written, with the reason.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a folder, not a file")
    folder = path.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise ValueError(f"{path}: cannot write here ({folder} is not a folder)")
    try:
        fd, probe = tempfile.mkstemp(prefix=".segdmp-write-check-", dir=folder)
    except OSError as err:
        raise ValueError(f"{path}: cannot write here ({err.strerror or err})") from None
    os.close(fd)
    os.unlink(probe)
    return path
