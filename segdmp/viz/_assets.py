"""The UR5 model and its reduced meshes in ``assets/meshes/``.

The UR5 URDF comes from the installed ``example-robot-data`` package (found through the
package's file list, never a fixed path). Its COLLADA visual meshes (~96 k triangles, 6.7 MB)
are too big for a self-contained page, so :func:`build_reduced_meshes` derives small ones by
vertex clustering and stores them with a manifest that maps each URDF mesh filename to its
reduced file; pages are drawn from those alone.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from segdmp._atomic import atomic_write_text
from segdmp._paths import assets_dir
from segdmp.urdf import read_urdf
from segdmp.viz._mesh import (
    MeshError,
    MeshPart,
    decimate_to_triangle_count,
    decimate_vertex_clustering,
    load_mesh_parts,
    merge_parts_by_colour,
    read_mesh_file,
    save_mesh_parts,
)

__all__ = [
    "ur5_urdf_path",
    "reduced_meshes_dir",
    "build_reduced_meshes",
    "load_reduced_mesh",
    "DEFAULT_ROBOT_TRIANGLES",
]

_DISTRIBUTION = "example-robot-data"
_UR5_URDF = "robots/ur_description/urdf/ur5_robot.urdf"
_MANIFEST = "manifest.json"
DEFAULT_ROBOT_TRIANGLES = 9000
"""Triangle budget of the whole reduced UR5 (about 6 mm clusters; ~240 kB in a page)."""


def ur5_urdf_path() -> Path:
    """The UR5 URDF shipped by the installed ``example-robot-data`` distribution.

    Raises
    ------
    FileNotFoundError
        When the distribution is not installed or does not hold the URDF.
    """
    try:
        files = importlib.metadata.files(_DISTRIBUTION) or []
    except importlib.metadata.PackageNotFoundError as err:
        raise FileNotFoundError(
            f"the {_DISTRIBUTION} package is not installed (pip install -e . installs it)"
        ) from err
    for entry in files:
        if entry.as_posix().endswith(f"share/example-robot-data/{_UR5_URDF}"):
            path = Path(entry.locate())
            if path.is_file():
                return path
    raise FileNotFoundError(f"{_DISTRIBUTION} is installed but holds no {_UR5_URDF}")


def reduced_meshes_dir() -> Path:
    """``assets/meshes/``: the reduced robot meshes and their ``manifest.json``."""
    return assets_dir() / "meshes"


def _linear_to_srgb(rgb: Sequence[float]) -> tuple[float, float, float]:
    # COLLADA diffuse colours are linear; the viewer shows material colours as given (no
    # output gamma), so encode them as sRGB to keep the arm from rendering near-black.
    c = np.clip(np.asarray(rgb, dtype=np.float64), 0.0, 1.0)
    srgb = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    return tuple(float(round(x, 4)) for x in srgb)


def build_reduced_meshes(
    out_dir: str | os.PathLike | None = None,
    urdf: str | os.PathLike | None = None,
    max_triangles: int = DEFAULT_ROBOT_TRIANGLES,
    robot: str = "ur5",
) -> dict:
    """Derive the reduced meshes of a robot's visual meshes and write them with a manifest.

    All meshes are decimated with one vertex-clustering cell size (so the arm has one level of
    detail), the smallest that leaves at most ``max_triangles`` in total; parts of equal colour
    are merged first. Each mesh is written to ``out_dir/robot/<name>.npz`` (see
    :func:`segdmp.viz._mesh.save_mesh_parts`) and ``out_dir/manifest.json`` maps the URDF
    filename (e.g. ``package://example-robot-data/.../base.dae``) to it, with the source's
    SHA-256 and triangle counts. Running it again gives the same files.

    Parameters
    ----------
    out_dir : path-like, optional
        Default :func:`reduced_meshes_dir`.
    urdf : path-like, optional
        Default the example-robot-data UR5 (:func:`ur5_urdf_path`).
    max_triangles : int
        Triangle budget of the whole robot.
    robot : str
        Sub-folder name for this robot's meshes.

    Returns
    -------
    dict
        The manifest entries written, keyed by URDF mesh filename.
    """
    out = Path(out_dir) if out_dir is not None else reduced_meshes_dir()
    model = read_urdf(urdf if urdf is not None else ur5_urdf_path())
    sources: dict[str, list[MeshPart]] = {}
    files: dict[str, Path] = {}
    for visual in model.visuals:
        if visual.kind != "mesh" or visual.uri in sources:
            continue
        if visual.path is None:
            raise MeshError(f"{model.source}: mesh {visual.uri!r} cannot be found")
        parts = read_mesh_file(visual.path)
        parts = [MeshPart(p.vertices_m, p.faces, _linear_to_srgb(p.rgb)) for p in parts]
        sources[visual.uri] = merge_parts_by_colour(parts)
        files[visual.uri] = visual.path
    if not sources:
        raise MeshError(f"{model.source}: has no mesh visuals to reduce")
    everything = [p for parts in sources.values() for p in parts]
    _, cell_size_m = decimate_to_triangle_count(everything, max_triangles)

    manifest = {}
    for uri, parts in sources.items():
        reduced = [decimate_vertex_clustering(p, cell_size_m) if cell_size_m else p for p in parts]
        reduced = [p for p in reduced if p.n_triangles > 0]
        relative = Path(robot) / f"{files[uri].stem}.npz"
        save_mesh_parts(out / relative, reduced)
        manifest[uri] = {
            "file": relative.as_posix(),
            "source_sha256": hashlib.sha256(files[uri].read_bytes()).hexdigest(),
            "source_triangles": int(sum(p.n_triangles for p in parts)),
            "triangles": int(sum(p.n_triangles for p in reduced)),
            "cell_size_m": round(float(cell_size_m), 6),
        }
    existing = _read_manifest(out)
    existing.update(manifest)
    atomic_write_text(out / _MANIFEST, json.dumps(existing, indent=1, sort_keys=True) + "\n")
    return manifest


def _read_manifest(folder: Path) -> dict:
    path = folder / _MANIFEST
    if not path.is_file():
        return {}
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except ValueError as err:
        raise MeshError(f"{path}: not valid JSON ({err})") from err


def load_reduced_mesh(
    uri: str,
    folder: str | os.PathLike | None = None,
    source_path: str | os.PathLike | None = None,
) -> list[MeshPart] | None:
    """The reduced parts for a URDF mesh filename, or None when the manifest has none.

    When ``uri`` is not in the manifest but ``source_path`` (the resolved mesh file) is given,
    an entry made from a file with the same SHA-256 is used: URDFs that spell the same mesh
    differently (an absolute path instead of ``package://``) still get the reduced mesh.
    """
    folder = Path(folder) if folder is not None else reduced_meshes_dir()
    manifest = _read_manifest(folder)
    entry = manifest.get(uri)
    if entry is None and source_path is not None and Path(source_path).is_file():
        digest = hashlib.sha256(Path(source_path).read_bytes()).hexdigest()
        entry = next((e for e in manifest.values() if e.get("source_sha256") == digest), None)
    if entry is None:
        return None
    return load_mesh_parts(folder / entry["file"])
