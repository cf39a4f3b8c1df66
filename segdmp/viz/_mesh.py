"""Triangle meshes for drawing: read STL / COLLADA / OBJ, vertex-clustering decimation, npz files.

Only what drawing needs: vertex positions, triangles and one colour per mesh part. Normals are
recomputed by the viewer.
"""

from __future__ import annotations

import dataclasses
import io
import os
import struct
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from segdmp._atomic import atomic_write_bytes

__all__ = [
    "MeshPart",
    "MeshError",
    "read_mesh_file",
    "decimate_vertex_clustering",
    "decimate_to_triangle_count",
    "merge_parts_by_colour",
    "save_mesh_parts",
    "load_mesh_parts",
]

_DEFAULT_RGB = (0.7, 0.7, 0.7)


class MeshError(ValueError):
    """A mesh file cannot be read or a mesh is malformed; the message names the file."""


@dataclasses.dataclass(frozen=True, eq=False)
class MeshPart:
    """One single-coloured triangle mesh.

    Parameters
    ----------
    vertices_m : (V, 3) float array
        Vertex positions in the mesh's own frame, metres.
    faces : (F, 3) int array
        Triangles as indices into ``vertices_m``.
    rgb : (3,) floats in [0, 1]
        Diffuse colour.
    """

    vertices_m: np.ndarray
    faces: np.ndarray
    rgb: tuple[float, float, float] = _DEFAULT_RGB

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices_m, dtype=np.float64)
        f = np.asarray(self.faces)
        if v.ndim != 2 or v.shape[1] != 3:
            raise MeshError(f"mesh vertices must have shape (V, 3), got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise MeshError("mesh vertices hold NaN or inf")
        if f.size == 0:
            f = np.zeros((0, 3), dtype=np.int64)
        if f.ndim != 2 or f.shape[1] != 3 or f.dtype.kind not in "iu":
            raise MeshError(f"mesh faces must be a (F, 3) integer array, got {f.shape} {f.dtype}")
        if f.size and (f.min() < 0 or f.max() >= v.shape[0]):
            raise MeshError(f"mesh faces index vertices outside [0, {v.shape[0]})")
        rgb = tuple(float(c) for c in self.rgb)
        if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb):
            raise MeshError(f"mesh colour must be 3 values in [0, 1], got {self.rgb}")
        object.__setattr__(self, "vertices_m", v)
        object.__setattr__(self, "faces", f.astype(np.int64))
        object.__setattr__(self, "rgb", rgb)

    @property
    def n_triangles(self) -> int:
        return int(self.faces.shape[0])

    def transformed(self, transform: np.ndarray) -> MeshPart:
        """The part with its vertices mapped by a 4x4 homogeneous transform."""
        v = self.vertices_m @ transform[:3, :3].T + transform[:3, 3]
        return MeshPart(v, self.faces, self.rgb)


# -- readers ------------------------------------------------------------------------------------
def read_mesh_file(
    path: str | os.PathLike, scale: Sequence[float] = (1.0, 1.0, 1.0)
) -> list[MeshPart]:
    """Read a ``.stl`` (binary or ASCII), ``.dae`` (COLLADA triangles) or ``.obj`` file.

    COLLADA files keep one part per material with its diffuse colour; node transforms,
    ``<unit meter=...>`` and ``<up_axis>`` are applied so the result is in metres, Z up.

    Parameters
    ----------
    path : path-like
        The mesh file.
    scale : 3 floats
        The URDF ``<mesh scale="...">`` factors, applied last.
    """
    path = Path(path)
    if not path.is_file():
        raise MeshError(f"{path}: no such mesh file")
    suffix = path.suffix.lower()
    data = path.read_bytes()
    try:
        if suffix == ".stl":
            parts = [_read_stl(data)]
        elif suffix == ".dae":
            parts = _read_dae(data)
        elif suffix == ".obj":
            parts = [_read_obj(data.decode("utf-8", errors="replace"))]
        else:
            raise MeshError(f"unsupported mesh format {suffix!r} (use .stl, .dae or .obj)")
    except MeshError as err:
        raise MeshError(f"{path}: {err}") from err
    except (ValueError, IndexError, struct.error, ET.ParseError) as err:
        raise MeshError(f"{path}: not a readable {suffix} mesh ({err})") from err
    factors = np.asarray(scale, dtype=np.float64)
    if factors.shape != (3,) or not np.all(np.isfinite(factors)):
        raise MeshError(f"{path}: mesh scale must be 3 finite numbers, got {scale}")
    return [MeshPart(p.vertices_m * factors, p.faces, p.rgb) for p in parts]


def _read_stl(data: bytes) -> MeshPart:
    if len(data) >= 84:
        n = struct.unpack_from("<I", data, 80)[0]
        if len(data) == 84 + 50 * n:
            record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
            tris = np.frombuffer(data, dtype=record, count=n, offset=84)["v"].reshape(-1, 3)
            return _weld(tris.astype(np.float64))
    text = data.decode("ascii", errors="replace")
    if not text.lstrip().startswith("solid"):
        raise MeshError("neither a binary STL (size mismatch) nor an ASCII STL")
    coords = [line.split()[1:4] for line in text.splitlines() if line.strip().startswith("vertex")]
    tris = np.asarray(coords, dtype=np.float64)
    if tris.shape[0] % 3:
        raise MeshError("ASCII STL vertex count is not a multiple of 3")
    return _weld(tris)


def _weld(corners: np.ndarray) -> MeshPart:
    """Triangle soup (3F, 3) -> indexed mesh with identical corners shared."""
    unique, inverse = np.unique(corners, axis=0, return_inverse=True)
    return MeshPart(unique, inverse.reshape(-1, 3))


def _read_obj(text: str) -> MeshPart:
    vertices: list[list[float]] = []
    faces: list[list[int]] = []
    for line in text.splitlines():
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "v":
            vertices.append([float(x) for x in fields[1:4]])
        elif fields[0] == "f":
            idx = [int(token.split("/")[0]) for token in fields[1:]]
            idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
            faces.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return MeshPart(
        np.asarray(vertices, dtype=np.float64).reshape(-1, 3), np.asarray(faces).reshape(-1, 3)
    )


def _strip_namespaces(root: ET.Element) -> None:
    for element in root.iter():
        if "}" in element.tag:
            element.tag = element.tag.split("}", 1)[1]


def _read_dae(data: bytes) -> list[MeshPart]:
    root = ET.parse(io.BytesIO(data)).getroot()
    _strip_namespaces(root)
    unit = root.find("asset/unit")
    meters = float(unit.get("meter", "1")) if unit is not None else 1.0
    up = root.findtext("asset/up_axis", default="Z_UP").strip()
    if up == "Y_UP":
        to_z_up = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float)
    elif up == "X_UP":
        to_z_up = np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=float)
    else:
        to_z_up = np.eye(4)

    colours = _dae_material_colours(root)
    geometries = {g.get("id"): g for g in root.iter("geometry")}
    parts: list[MeshPart] = []

    def visit(node: ET.Element, parent: np.ndarray) -> None:
        transform = parent @ _dae_node_transform(node)
        for instance in node.findall("instance_geometry"):
            geometry = geometries.get(instance.get("url", "").lstrip("#"))
            if geometry is None:
                continue
            bindings = {
                m.get("symbol"): m.get("target", "").lstrip("#")
                for m in instance.iter("instance_material")
            }
            for part in _dae_geometry_parts(geometry, bindings, colours):
                parts.append(part.transformed(transform))
        for child in node.findall("node"):
            visit(child, transform)

    scenes = list(root.iter("visual_scene"))
    base = to_z_up @ np.diag([meters, meters, meters, 1.0])
    if scenes:
        for node in scenes[0].findall("node"):
            visit(node, base)
    else:  # geometry without a scene: use it untransformed
        for geometry in geometries.values():
            parts.extend(p.transformed(base) for p in _dae_geometry_parts(geometry, {}, colours))
    if not parts:
        raise MeshError("no <triangles> geometry found")
    return parts


def _dae_node_transform(node: ET.Element) -> np.ndarray:
    transform = np.eye(4)
    for element in node:
        values = np.array(element.text.split(), dtype=np.float64) if element.text else None
        if element.tag == "matrix":
            step = values.reshape(4, 4)
        elif element.tag == "translate":
            step = np.eye(4)
            step[:3, 3] = values
        elif element.tag == "scale":
            step = np.diag([*values, 1.0])
        elif element.tag == "rotate":
            step = np.eye(4)
            step[:3, :3] = _axis_angle(values[:3], np.deg2rad(values[3]))
        else:
            continue
        transform = transform @ step
    return transform


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def _dae_material_colours(root: ET.Element) -> dict[str, tuple[float, float, float]]:
    effects = {}
    for effect in root.iter("effect"):
        colour = effect.find(".//diffuse/color")
        if colour is not None and colour.text:
            rgb = np.clip(np.array(colour.text.split()[:3], dtype=np.float64), 0.0, 1.0)
            effects[effect.get("id")] = tuple(float(c) for c in rgb)
    materials = {}
    for material in root.iter("material"):
        instance = material.find("instance_effect")
        if instance is not None:
            rgb = effects.get(instance.get("url", "").lstrip("#"))
            if rgb is not None:
                materials[material.get("id")] = rgb
    return materials


def _dae_geometry_parts(
    geometry: ET.Element, bindings: dict[str, str], colours: dict[str, tuple[float, float, float]]
) -> list[MeshPart]:
    mesh = geometry.find("mesh")
    if mesh is None:
        return []
    sources = {}
    for source in mesh.findall("source"):
        array = source.find("float_array")
        accessor = source.find("technique_common/accessor")
        stride = int(accessor.get("stride", "3")) if accessor is not None else 3
        values = np.array(array.text.split(), dtype=np.float64) if array.text else np.zeros(0)
        sources[source.get("id")] = values.reshape(-1, stride)[:, :3]
    vertex_sources = {}
    for vertices in mesh.findall("vertices"):
        for inp in vertices.findall("input"):
            if inp.get("semantic") == "POSITION":
                vertex_sources[vertices.get("id")] = sources[inp.get("source").lstrip("#")]
    parts = []
    for triangles in mesh.findall("triangles"):
        inputs = triangles.findall("input")
        n_offsets = 1 + max(int(i.get("offset", "0")) for i in inputs)
        vertex_input = next(i for i in inputs if i.get("semantic") == "VERTEX")
        positions = vertex_sources[vertex_input.get("source").lstrip("#")]
        indices = np.array(triangles.findtext("p", default="").split(), dtype=np.int64)
        corner_index = indices.reshape(-1, n_offsets)[:, int(vertex_input.get("offset", "0"))]
        symbol = triangles.get("material", "")
        rgb = colours.get(bindings.get(symbol, symbol), _DEFAULT_RGB)
        parts.append(MeshPart(positions, corner_index.reshape(-1, 3), rgb))
    return parts


# -- decimation ---------------------------------------------------------------------------------
def decimate_vertex_clustering(part: MeshPart, cell_size_m: float) -> MeshPart:
    """Reduce a mesh by vertex clustering (Rossignac and Borrel, 1993).

    Space is cut into cubic cells of edge ``cell_size_m`` aligned with the mesh's bounding box;
    every vertex moves to the mean of the vertices in its cell, triangles whose corners fall in
    fewer than three distinct cells vanish, and duplicate triangles are dropped. The result
    differs from the input by at most one cell diagonal, ``sqrt(3) * cell_size_m``, per vertex.

    Parameters
    ----------
    part : MeshPart
        The mesh to reduce.
    cell_size_m : float
        Cell edge in metres, > 0.
    """
    if not np.isfinite(cell_size_m) or cell_size_m <= 0:
        raise MeshError(f"cell_size_m must be a positive number, got {cell_size_m}")
    v = part.vertices_m
    if v.shape[0] == 0 or part.n_triangles == 0:
        return MeshPart(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), part.rgb)
    cells = np.floor((v - v.min(axis=0)) / cell_size_m).astype(np.int64)
    _, cluster = np.unique(cells, axis=0, return_inverse=True)
    cluster = cluster.reshape(-1)
    n_clusters = int(cluster.max()) + 1
    counts = np.bincount(cluster, minlength=n_clusters).astype(np.float64)
    centres = np.stack(
        [np.bincount(cluster, weights=v[:, k], minlength=n_clusters) / counts for k in range(3)],
        axis=1,
    )
    faces = cluster[part.faces]
    keep = (
        (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    )
    faces = faces[keep]
    # Same triangle with either winding counts once; keep the first occurrence's winding.
    _, first = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
    faces = faces[np.sort(first)]
    used, remap = np.unique(faces, return_inverse=True)
    return MeshPart(centres[used], remap.reshape(-1, 3), part.rgb)


def decimate_to_triangle_count(
    parts: Sequence[MeshPart], max_triangles: int
) -> tuple[list[MeshPart], float]:
    """Vertex clustering of all parts with one cell size, the smallest (to 2 %) that leaves at
    most ``max_triangles`` triangles in total.

    Returns the reduced parts (empty ones dropped) and the cell size used, metres. Parts already
    small enough are returned unchanged with cell size 0.
    """
    if max_triangles < 1:
        raise MeshError(f"max_triangles must be >= 1, got {max_triangles}")
    parts = list(parts)
    if sum(p.n_triangles for p in parts) <= max_triangles:
        return parts, 0.0
    points = np.vstack([p.vertices_m for p in parts])
    extent = float(np.max(np.ptp(points, axis=0)))

    def reduce(cell: float) -> list[MeshPart]:
        reduced = [decimate_vertex_clustering(p, cell) for p in parts]
        return [p for p in reduced if p.n_triangles > 0]

    low, high = extent * 1e-4, extent
    best = reduce(high)
    # The count falls (not strictly monotonically) as cells grow: bisect on the cell size.
    while high / low > 1.02:
        mid = float(np.sqrt(low * high))
        candidate = reduce(mid)
        if sum(p.n_triangles for p in candidate) <= max_triangles:
            high, best = mid, candidate
        else:
            low = mid
    return best, high


def merge_parts_by_colour(parts: Sequence[MeshPart]) -> list[MeshPart]:
    """Concatenate parts of equal colour (fewer objects to draw), in first-seen colour order."""
    groups: dict[tuple[float, float, float], list[MeshPart]] = {}
    for part in parts:
        groups.setdefault(part.rgb, []).append(part)
    merged = []
    for rgb, group in groups.items():
        offsets = np.cumsum([0] + [p.vertices_m.shape[0] for p in group[:-1]])
        merged.append(
            MeshPart(
                np.vstack([p.vertices_m for p in group]),
                np.vstack([p.faces + o for p, o in zip(group, offsets, strict=True)]),
                rgb,
            )
        )
    return merged


# -- files --------------------------------------------------------------------------------------
def save_mesh_parts(path: str | os.PathLike, parts: Sequence[MeshPart]) -> Path:
    """Write parts to a small ``.npz`` (float32 vertices, uint16/uint32 faces) atomically.

    Members per part ``k``: ``vertices_m_k`` (V, 3) float32, ``faces_k`` (F, 3),
    ``rgb_k`` (3,) float32.
    """
    path = Path(path)
    arrays: dict[str, np.ndarray] = {"n_parts": np.asarray(len(parts), dtype=np.int64)}
    for k, part in enumerate(parts):
        n_vertices = part.vertices_m.shape[0]
        index_type = np.uint16 if n_vertices < 2**16 else np.uint32
        arrays[f"vertices_m_{k}"] = part.vertices_m.astype(np.float32)
        arrays[f"faces_{k}"] = part.faces.astype(index_type)
        arrays[f"rgb_{k}"] = np.asarray(part.rgb, dtype=np.float32)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    atomic_write_bytes(path, buffer.getvalue())
    return path


def load_mesh_parts(path: str | os.PathLike) -> list[MeshPart]:
    """Read parts written by :func:`save_mesh_parts` (never unpickles)."""
    path = Path(path)
    if not path.is_file():
        raise MeshError(
            f"{path}: no such reduced-mesh file (run segdmp.viz.build_reduced_meshes())"
        )
    try:
        with np.load(path, allow_pickle=False) as npz:
            n_parts = int(npz["n_parts"])
            return [
                MeshPart(
                    npz[f"vertices_m_{k}"].astype(np.float64),
                    npz[f"faces_{k}"].astype(np.int64),
                    tuple(float(c) for c in np.clip(npz[f"rgb_{k}"], 0.0, 1.0)),
                )
                for k in range(n_parts)
            ]
    except MeshError as err:
        raise MeshError(f"{path}: {err}") from err
    except Exception as err:
        raise MeshError(f"{path}: not a reduced-mesh .npz ({err})") from err
