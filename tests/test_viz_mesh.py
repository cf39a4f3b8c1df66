"""Mesh reading, vertex-clustering decimation and the reduced UR5 meshes in assets/meshes/."""

from __future__ import annotations

import hashlib
import json
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp.viz import (
    MeshError,
    MeshPart,
    build_reduced_meshes,
    decimate_to_triangle_count,
    decimate_vertex_clustering,
    load_mesh_parts,
    read_mesh_file,
    read_urdf,
    reduced_meshes_dir,
    save_mesh_parts,
    ur5_urdf_path,
)

CUBE_CORNERS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
CUBE_FACES = np.array(
    [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ]
)


def _binary_stl(corners: np.ndarray, faces: np.ndarray) -> bytes:
    out = [b"\0" * 80, struct.pack("<I", len(faces))]
    for face in faces:
        out.append(struct.pack("<3f", 0, 0, 0))
        for v in corners[face]:
            out.append(struct.pack("<3f", *v))
        out.append(b"\0\0")
    return b"".join(out)


def test_binary_and_ascii_stl_are_welded_into_an_indexed_mesh(tmp_path):
    binary = tmp_path / "cube.stl"
    binary.write_bytes(_binary_stl(CUBE_CORNERS, CUBE_FACES))
    ascii_lines = ["solid cube"]
    for face in CUBE_FACES:
        ascii_lines += ["facet normal 0 0 0", "outer loop"]
        ascii_lines += [f"vertex {x} {y} {z}" for x, y, z in CUBE_CORNERS[face]]
        ascii_lines += ["endloop", "endfacet"]
    text = tmp_path / "cube_ascii.stl"
    text.write_text("\n".join([*ascii_lines, "endsolid cube"]))
    for path in (binary, text):
        (part,) = read_mesh_file(path, scale=(2.0, 2.0, 2.0))
        assert part.vertices_m.shape == (8, 3) and part.n_triangles == 12
        np.testing.assert_allclose(part.vertices_m.max(axis=0), [2.0, 2.0, 2.0])


COLLADA = """<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <asset><unit name="millimetre" meter="0.001"/><up_axis>Y_UP</up_axis></asset>
 <library_effects><effect id="blue-fx"><profile_COMMON><technique sid="c"><phong>
   <diffuse><color>0 0 1 1</color></diffuse></phong></technique></profile_COMMON></effect>
 </library_effects>
 <library_materials><material id="blue"><instance_effect url="#blue-fx"/></material>
 </library_materials>
 <library_geometries><geometry id="tri"><mesh>
  <source id="pos"><float_array id="pos-a" count="9">0 0 0 10 0 0 0 10 0</float_array>
   <technique_common><accessor source="#pos-a" count="3" stride="3"/></technique_common></source>
  <source id="nrm"><float_array id="nrm-a" count="3">0 0 1</float_array>
   <technique_common><accessor source="#nrm-a" count="1" stride="3"/></technique_common></source>
  <vertices id="vtx"><input semantic="POSITION" source="#pos"/></vertices>
  <triangles material="mat" count="1"><input semantic="VERTEX" source="#vtx" offset="0"/>
   <input semantic="NORMAL" source="#nrm" offset="1"/><p>0 0 1 0 2 0</p></triangles>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="n">
  <translate>5 0 0</translate>
  <instance_geometry url="#tri"><bind_material><technique_common>
   <instance_material symbol="mat" target="#blue"/></technique_common></bind_material>
  </instance_geometry></node></visual_scene></library_visual_scenes>
</COLLADA>
"""


def test_collada_units_up_axis_node_transform_and_material(tmp_path):
    path = tmp_path / "tri.dae"
    path.write_text(COLLADA)
    (part,) = read_mesh_file(path)
    assert part.rgb == (0.0, 0.0, 1.0)
    # mm -> m, node translation 5 mm along x, Y up -> Z up (y becomes z)
    np.testing.assert_allclose(
        part.vertices_m, [[0.005, 0, 0], [0.015, 0, 0], [0.005, 0, 0.01]], atol=1e-12
    )


def test_unreadable_meshes_are_named(tmp_path):
    with pytest.raises(MeshError, match="no such mesh file"):
        read_mesh_file(tmp_path / "missing.stl")
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"\x01\x02garbage")
    with pytest.raises(MeshError, match="bad.stl"):
        read_mesh_file(bad)
    other = tmp_path / "x.ply"
    other.write_text("ply")
    with pytest.raises(MeshError, match="unsupported mesh format"):
        read_mesh_file(other)
    with pytest.raises(MeshError, match="outside"):
        MeshPart(CUBE_CORNERS, CUBE_FACES + 1)


def _sphere(n_lat: int, n_lon: int, radius: float) -> MeshPart:
    lat = np.linspace(0, np.pi, n_lat)
    lon = np.linspace(0, 2 * np.pi, n_lon, endpoint=False)
    v = np.array(
        [[np.sin(a) * np.cos(b), np.sin(a) * np.sin(b), np.cos(a)] for a in lat for b in lon]
    )
    faces = []
    for i in range(n_lat - 1):
        for j in range(n_lon):
            a, b = i * n_lon + j, i * n_lon + (j + 1) % n_lon
            c, d = a + n_lon, b + n_lon
            faces += [[a, c, b], [b, c, d]]
    return MeshPart(v * radius, np.array(faces))


@settings(deadline=None, max_examples=30)
@given(
    cell=st.floats(0.002, 0.2),
    n_lat=st.integers(4, 30),
    n_lon=st.integers(4, 30),
    shift=st.floats(-1.0, 1.0),
)
def test_vertex_clustering_invariants(cell, n_lat, n_lon, shift):
    mesh = _sphere(n_lat, n_lon, 0.1)
    mesh = MeshPart(mesh.vertices_m + shift, mesh.faces)
    reduced = decimate_vertex_clustering(mesh, cell)
    assert reduced.n_triangles <= mesh.n_triangles
    if reduced.n_triangles:
        f = reduced.faces
        assert f.min() >= 0 and f.max() < reduced.vertices_m.shape[0]
        assert np.all((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2]))
        assert np.unique(np.sort(f, axis=1), axis=0).shape[0] == f.shape[0], "duplicate faces"
        assert np.unique(f).shape[0] == reduced.vertices_m.shape[0], "unused vertices"
    # every output vertex is a cell mean: within one cell diagonal of some input vertex
    d = np.linalg.norm(reduced.vertices_m[:, None, :] - mesh.vertices_m[None, :, :], axis=2)
    if d.size:
        assert d.min(axis=1).max() <= np.sqrt(3) * cell + 1e-12
    # cells smaller than any edge keep the mesh exactly
    if cell < 1e-3:
        np.testing.assert_allclose(reduced.vertices_m, mesh.vertices_m[np.unique(mesh.faces)])


def test_decimation_to_a_budget_and_bad_arguments():
    mesh = _sphere(40, 40, 0.1)
    parts, cell = decimate_to_triangle_count([mesh], 300)
    assert sum(p.n_triangles for p in parts) <= 300
    assert sum(p.n_triangles for p in parts) > 100, "the budget should be used, not wasted"
    assert cell > 0
    unchanged, zero = decimate_to_triangle_count([mesh], 10_000)
    assert zero == 0.0 and unchanged[0] is mesh
    with pytest.raises(MeshError, match="cell_size_m"):
        decimate_vertex_clustering(mesh, 0.0)
    with pytest.raises(MeshError, match="max_triangles"):
        decimate_to_triangle_count([mesh], 0)


def test_mesh_parts_file_round_trip(tmp_path):
    parts = [MeshPart(CUBE_CORNERS * 0.1, CUBE_FACES, (0.25, 0.5, 1.0))]
    path = save_mesh_parts(tmp_path / "cube.npz", parts)
    (loaded,) = load_mesh_parts(path)
    np.testing.assert_allclose(loaded.vertices_m, parts[0].vertices_m, atol=1e-7)
    np.testing.assert_array_equal(loaded.faces, CUBE_FACES)
    assert loaded.rgb == (0.25, 0.5, 1.0)
    with pytest.raises(MeshError, match="build_reduced_meshes"):
        load_mesh_parts(tmp_path / "none.npz")


def test_shipped_reduced_meshes_are_small_current_and_reproducible(tmp_path):
    shipped = reduced_meshes_dir()
    manifest = json.loads((shipped / "manifest.json").read_text())
    model = read_urdf(ur5_urdf_path())
    uris = {v.uri for v in model.visuals if v.kind == "mesh"}
    assert uris <= set(manifest), "a UR5 visual mesh has no reduced version"
    total_bytes = sum((shipped / manifest[u]["file"]).stat().st_size for u in uris)
    assert total_bytes < 400_000
    sources = {v.uri: v.path for v in model.visuals if v.kind == "mesh"}
    for uri in uris:
        entry = manifest[uri]
        digest = hashlib.sha256(sources[uri].read_bytes()).hexdigest()
        assert entry["source_sha256"] == digest, f"{uri} changed: run build_reduced_meshes()"
        assert entry["triangles"] < entry["source_triangles"]
    reduced = sum(manifest[u]["triangles"] for u in uris)
    assert reduced < sum(manifest[u]["source_triangles"] for u in uris) / 8
    # Rebuilding from the installed package gives the shipped files byte for byte.
    rebuilt = build_reduced_meshes(tmp_path)
    for uri in uris:
        assert rebuilt[uri] == manifest[uri]
        fresh = (tmp_path / rebuilt[uri]["file"]).read_bytes()
        assert fresh == (shipped / manifest[uri]["file"]).read_bytes()
    assert sum(e["triangles"] for e in rebuilt.values()) <= 9000
