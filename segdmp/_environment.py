"""The environment a result was made in, and how the running one differs from the lock.

``requirements.lock`` (beside ``pyproject.toml``) pins every distribution the kit, its tests,
benchmarks and the lock tool install, at one exact version for every platform (``uv pip compile
--universal --fork-strategy fewest``). Versions are pinned, not hashes: the CPU build of torch on
a Linux machine (``2.13.0+cpu``) is another file than PyPI's ``2.13.0``, and both satisfy
``torch==2.13.0``.

Contact simulation amplifies the last bit of a floating-point sum, so a stored result is
reproducible bit for bit only in the environment it was made in: :func:`provenance` records
that environment next to every shipped dataset, weight file and result, and
:func:`lock_differences` tells a user whose numbers differ where to look.

The same wheels compute differently on different CPUs: numpy picks the SIMD code of its
universal functions when it is imported (on an AVX-512 CPU its ``X86_V4`` loops round
transcendental functions differently from the ``X86_V3`` (AVX2) ones), and OpenBLAS and torch
pick their kernels by CPU. These choices are part of the environment (:func:`cpu_code_paths`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.metadata
import platform
import re
import sys
from pathlib import Path

from segdmp._paths import kit_root

__all__ = [
    "LOCK_NAME",
    "RESULT_PACKAGES",
    "LockDifference",
    "lock_path",
    "locked_versions",
    "lock_differences",
    "cpu_code_paths",
    "describe_cpu_code_paths",
    "provenance",
    "provenance_differences",
]

LOCK_NAME = "requirements.lock"
RESULT_PACKAGES = ("numpy", "scipy", "pybullet", "torch", "scikit-learn", "pandas")
"""The distributions whose versions can change a stored number (recorded in provenance)."""

_LINE = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;]+)\s*(?:;\s*(.+))?$")


def lock_path() -> Path:
    """``requirements.lock`` of this checkout."""
    return kit_root() / LOCK_NAME


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _public(version: str) -> str:
    """A version without its local label (``2.13.0+cpu`` -> ``2.13.0``)."""
    return version.split("+", 1)[0]


def locked_versions(path: str | Path | None = None) -> dict[str, str]:
    """``{distribution: version}`` of the lock's lines whose markers hold on this machine.

    Raises
    ------
    FileNotFoundError
        When the lock file is missing.
    ValueError
        When a requirement line is not ``name==version [; marker]``.
    """
    from packaging.markers import Marker

    path = Path(path) if path is not None else lock_path()
    versions: dict[str, str] = {}
    for number, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        match = _LINE.match(line)
        if match is None:
            raise ValueError(f"{path}:{number}: not 'name==version [; marker]': {line!r}")
        name, version, marker = match.groups()
        if marker is None or Marker(marker).evaluate():
            versions[_canonical(name)] = version
    return versions


@dataclasses.dataclass(frozen=True)
class LockDifference:
    """One distribution whose installed version is not the locked one (None: absent)."""

    name: str
    locked: str | None
    installed: str | None

    def __str__(self) -> str:
        if self.locked is None:
            return f"{self.name} {self.installed} is installed but not in the lock"
        if self.installed is None:
            return f"{self.name} {self.locked} is locked but not installed"
        return f"{self.name} {self.installed} is installed, the lock has {self.locked}"


def lock_differences(
    path: str | Path | None = None, only: tuple[str, ...] | None = None
) -> list[LockDifference]:
    """Installed distributions whose version differs from the lock (local labels ignored).

    Parameters
    ----------
    path : path-like, optional
        The lock file; ``requirements.lock`` of this checkout by default.
    only : tuple of str, optional
        Compare only these distributions (and report a locked one that is missing); by default
        every installed distribution is compared and every extra one is reported. Locked
        distributions of extras that are not installed are not differences.
    """
    locked = locked_versions(path)
    # setuptools puts its vendored copies on sys.path once imported: they are not installed
    paths = [entry for entry in sys.path if "_vendor" not in Path(entry).parts]
    installed = {
        _canonical(dist.metadata["Name"]): dist.version
        for dist in importlib.metadata.distributions(path=paths)
        if dist.metadata["Name"]
    }
    installed.pop("segdmp", None)
    names = sorted(installed) if only is None else sorted({_canonical(n) for n in only})
    found = []
    for name in names:
        have, want = installed.get(name), locked.get(name)
        if have is None and want is None:
            continue
        if have is None:
            if only is not None:
                found.append(LockDifference(name, want, None))
        elif want is None:
            found.append(LockDifference(name, None, have))
        elif _public(have) != _public(want):
            found.append(LockDifference(name, want, have))
    return found


def _lock_digest() -> str | None:
    try:
        return hashlib.sha256(lock_path().read_bytes()).hexdigest()
    except OSError:
        return None


def cpu_code_paths(load_torch: bool = False) -> dict:
    """The CPU-specific code numpy, OpenBLAS and torch run here.

    Parameters
    ----------
    load_torch : bool
        Import torch to ask it (False: ask only when this process has imported torch, since a
        result that never ran torch does not depend on its kernels).

    Returns
    -------
    dict
        ``numpy_simd``: the SIMD targets numpy dispatches to on this CPU, beyond its baseline
        (e.g. ``["X86_V3", "X86_V4", "AVX512_ICL"]``; ``NPY_DISABLE_CPU_FEATURES`` removes some
        when numpy is imported); ``openblas_core``: the kernel family OpenBLAS chose (e.g.
        ``"Haswell"``; ``OPENBLAS_CORETYPE`` overrides it), or None when no OpenBLAS is loaded;
        ``torch_cpu``: the vector instructions torch's CPU kernels use (e.g. ``"AVX512"``;
        ``ATEN_CPU_CAPABILITY`` lowers it), None when torch was not asked. Each is None when
        the library does not say.
    """
    simd = None
    # numpy's own record of its dispatch (what `numpy.show_runtime()` prints); numpy 1 kept it
    # in numpy.core
    for module in ("numpy._core._multiarray_umath", "numpy.core._multiarray_umath"):
        try:
            umath = importlib.import_module(module)
        except ImportError:
            continue
        simd = [n for n in umath.__cpu_dispatch__ if umath.__cpu_features__.get(n)]
        break
    core = None
    try:
        from threadpoolctl import threadpool_info

        for pool in threadpool_info():
            if pool.get("internal_api") == "openblas":
                core = pool.get("architecture")
                break
    except ImportError:
        pass
    torch_cpu = None
    if load_torch or "torch" in sys.modules:
        try:
            import torch

            torch_cpu = torch.backends.cpu.get_cpu_capability()
        except Exception:  # no torch, or one that does not start: doctor reports that
            torch_cpu = None
    return {"numpy_simd": simd, "openblas_core": core, "torch_cpu": torch_cpu}


_CODE_PATH_LABELS = {
    "numpy_simd": "numpy SIMD",
    "openblas_core": "OpenBLAS kernels",
    "torch_cpu": "torch CPU kernels",
}


def describe_cpu_code_paths(paths: dict | None = None) -> str:
    """One line naming each code path (default: this machine's, torch asked)."""
    paths = cpu_code_paths(load_torch=True) if paths is None else paths
    shown = (f"{label} {_shown(paths.get(key))}" for key, label in _CODE_PATH_LABELS.items())
    return ", ".join(shown)


def provenance() -> dict:
    """The environment a result is made in, for a manifest, a weights sidecar or a result file.

    Keys: ``python``, ``platform`` (``sys.platform``), ``machine``, ``packages`` (the versions of
    :data:`RESULT_PACKAGES` that are installed), ``lock_sha256`` (the lock file's sha256, or
    None outside a checkout), ``cpu`` (:func:`cpu_code_paths`). No host names, paths or times.
    """
    packages = {}
    for name in RESULT_PACKAGES:
        try:
            packages[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return {
        "python": platform.python_version(),
        "platform": sys.platform,
        "machine": platform.machine(),
        "packages": packages,
        "lock_sha256": _lock_digest(),
        "cpu": cpu_code_paths(),
    }


def provenance_differences(recorded: dict | None) -> list[str]:
    """How the running environment differs from a recorded :func:`provenance` (empty: same).

    A result made elsewhere is expected to match only within tolerance; the strings name what
    differs (``"numpy 2.4.6 here, 2.3.1 when made"``) so a message can say why.
    """
    if not recorded:
        return ["no environment was recorded with it"]
    here = provenance()
    found = []
    for key in ("python", "platform", "machine"):
        if recorded.get(key) != here[key]:
            found.append(f"{key} {here[key]} here, {recorded.get(key)} when made")
    made = recorded.get("packages", {})
    for name in sorted(set(made) | set(here["packages"])):
        a, b = here["packages"].get(name), made.get(name)
        if a != b:
            found.append(f"{name} {a or 'missing'} here, {b or 'missing'} when made")
    made_cpu = recorded.get("cpu")
    if made_cpu is None:
        found.append(
            "the CPU code paths (numpy SIMD, OpenBLAS and torch kernels) were not recorded"
        )
    else:
        # made with torch: compare its kernels too
        here_cpu = cpu_code_paths(load_torch=made_cpu.get("torch_cpu") is not None)
        for key, label in _CODE_PATH_LABELS.items():
            a, b = here_cpu.get(key), made_cpu.get(key)
            if key == "torch_cpu" and b is None:
                continue
            if a != b:
                found.append(f"{label} {_shown(a)} here, {_shown(b)} when made")
    return found


def _shown(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, list):
        return "+".join(value) if value else "baseline only"
    return str(value)
