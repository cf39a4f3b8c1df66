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

__all__ = [
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "check_writable",
    "check_writable_folder",
]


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
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        # name the file asked for, not the hidden temporary file beside it
        raise type(err)(err.errno, f"cannot write {path} ({err.strerror or err})") from None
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

    Raises
    ------
    ValueError
        ``"PATH: cannot write there (REASON)"`` when ``path`` is a folder, or its folder cannot
        be created or written (see :func:`check_writable_folder`).
    """
    path = Path(path)
    reason = "it is a folder" if path.is_dir() else _unwritable(path.parent)
    if reason:
        raise ValueError(f"{path}: cannot write there ({reason})")
    return path


def check_writable_folder(folder: str | os.PathLike) -> Path:
    """Refuse, before any work is done, a folder that could not be created or written into.

    Probes the nearest existing folder on the way to ``folder`` by creating (and removing) a
    temporary file there, which is what :func:`atomic_write` will do; creates nothing else.

    Raises
    ------
    ValueError
        ``"FOLDER: cannot write there (REASON)"``.
    """
    folder = Path(folder)
    reason = _unwritable(folder)
    if reason:
        raise ValueError(f"{folder}: cannot write there ({reason})")
    return folder


def _unwritable(folder: Path) -> str | None:
    """Why files cannot be written in ``folder`` (created if missing), or None."""
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        return f"{existing} is a file, not a folder"
    try:
        fd, probe = tempfile.mkstemp(prefix=".segdmp-write-check-", dir=existing)
    except OSError as err:
        return err.strerror or str(err)
    os.close(fd)
    os.unlink(probe)
    return None
