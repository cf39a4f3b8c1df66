"""Off-screen drawing of the cell: meshcat pages, a URDF reader with forward kinematics, meshes.

``write_scene_page(demo, "demo.html")`` writes a self-contained animated page of a
demonstration (arm, gripper, workpieces, TCP path) that plays without network;
``show_scene(demo, "demo")`` writes it beside a notebook, in ``build/``, and shows it in an
iframe (a stored output says to run the cell); ``show_page(path)`` shows a page already
written; ``plot_signals(demo)`` draws the nine signals the paper's CNN reads, with phases
shaded and gripper events marked.
The URDF reader and its forward kinematics are :mod:`segdmp.urdf` (re-exported here), the ones
the simulator uses.
"""

from segdmp.data import PHASE_COLOURS
from segdmp.urdf import UrdfError, UrdfJoint, UrdfModel, UrdfVisual, read_urdf
from segdmp.viz._assets import (
    build_reduced_meshes,
    load_reduced_mesh,
    reduced_meshes_dir,
    ur5_urdf_path,
)
from segdmp.viz._mesh import (
    MeshError,
    MeshPart,
    decimate_to_triangle_count,
    decimate_vertex_clustering,
    load_mesh_parts,
    read_mesh_file,
    save_mesh_parts,
)
from segdmp.viz._notebook import SCENE_FOLDER, ScenePage, show_page, show_scene
from segdmp.viz._page import (
    MAX_PAGE_BYTES,
    SceneObject,
    scene_page_html,
    write_scene_page,
)
from segdmp.viz._plot import plot_path_3d
from segdmp.viz._signals import plot_signals

__all__ = [
    "write_scene_page",
    "scene_page_html",
    "show_page",
    "show_scene",
    "ScenePage",
    "SCENE_FOLDER",
    "SceneObject",
    "MAX_PAGE_BYTES",
    "PHASE_COLOURS",
    "plot_path_3d",
    "plot_signals",
    "read_urdf",
    "UrdfModel",
    "UrdfJoint",
    "UrdfVisual",
    "UrdfError",
    "ur5_urdf_path",
    "build_reduced_meshes",
    "load_reduced_mesh",
    "reduced_meshes_dir",
    "MeshPart",
    "MeshError",
    "read_mesh_file",
    "decimate_vertex_clustering",
    "decimate_to_triangle_count",
    "save_mesh_parts",
    "load_mesh_parts",
]
