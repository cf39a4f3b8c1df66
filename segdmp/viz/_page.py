"""A self-contained, animated meshcat page of a demonstration: arm, gripper, workpieces, TCP path.

The scene is built with meshcat's own objects and ``meshcat.animation.Animation`` and turned
into a page by meshcat's scene-to-HTML code, run in this process: no meshcat-server is
started, so no port is opened at all (the stock server's file server listens on every
interface). The page embeds the viewer script (~853 kB) and plays without network.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from segdmp import quaternion
from segdmp._atomic import atomic_write_text
from segdmp._paths import assets_dir
from segdmp._tool import (
    FT300_DIAMETER_M,
    FT300_THICKNESS_M,
    GRIPPER_BODY_SIZE_M,
    GRIPPER_STROKE_M,
    PAD_SIZE_M,
    TCP_IN_GRIPPER_M,
)
from segdmp.data import PHASE_COLOURS, Demonstration, DemonstrationError, Phase
from segdmp.urdf import UrdfError, UrdfModel, UrdfVisual, joint_motion, path_within, read_urdf
from segdmp.viz._assets import load_reduced_mesh, ur5_urdf_path
from segdmp.viz._mesh import MeshError, MeshPart, decimate_to_triangle_count, read_mesh_file

__all__ = [
    "SceneObject",
    "write_scene_page",
    "scene_page_html",
    "MAX_PAGE_BYTES",
]

MAX_PAGE_BYTES = 1_500_000
"""Upper bound on a page's size, bytes (1.5 MB: a page a course server can hand out freely)."""

_PATH_COLOUR = (0.84, 0.15, 0.16)
_WORKPIECE_COLOUR = (0.78, 0.6, 0.38)
_GRIPPER_COLOUR = (0.25, 0.25, 0.27)
_PAD_COLOUR = (0.55, 0.55, 0.6)
_ARM_COLOUR = (0.7, 0.7, 0.7)  # for mesh parts without a colour of their own
_SENSOR_COLOUR = (0.6, 0.62, 0.65)
_BENCH_COLOUR = (0.86, 0.84, 0.8)
_BENCH_SIZE_M = (1.6, 1.6)


# three.js cylinders run along y, URDF cylinders (and the sensor) along z.
_Y_TO_Z = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float)

# Key reduction tolerances: far below what a 800x600 view resolves (~1 mm at 1.5 m).
_JOINT_TOL_RAD = 1e-3
_POSITION_TOL_M = 3e-4
_QUATERNION_TOL = 5e-4
_WIDTH_TOL_M = 2e-4
# Meshes in URDFs without a reduced version are decimated to this many triangles.
_ON_THE_FLY_TRIANGLES = 2000


@dataclasses.dataclass(frozen=True)
class SceneObject:
    """A URDF placed in the robot base frame (a workpiece, a fixture).

    Parameters
    ----------
    urdf : path-like
        The URDF; box, cylinder, sphere and mesh visuals are drawn, joints at zero.
    position_m, quaternion_wxyz : sequences
        Pose of the URDF's root link in the robot base frame (m, unit ``[w, x, y, z]``).
    graspable : bool
        If True, the object is carried while the gripper is closed on it: it attaches when
        the gripper command goes to 1 with the TCP within ``grasp_distance_m`` of the
        object's bounding box, and stays where it is released.
    within : path-like, optional
        A folder the URDF and its meshes must lie in (objects from a recording's metadata:
        the kit's ``assets/``).
    """

    urdf: str | os.PathLike
    position_m: Sequence[float] = (0.0, 0.0, 0.0)
    quaternion_wxyz: Sequence[float] = (1.0, 0.0, 0.0, 0.0)
    graspable: bool = False
    within: str | os.PathLike | None = None

    def pose(self) -> np.ndarray:
        q = np.asarray(self.quaternion_wxyz, dtype=np.float64)
        p = np.asarray(self.position_m, dtype=np.float64)
        if q.shape != (4,) or p.shape != (3,) or not np.all(np.isfinite(np.r_[p, q])):
            raise ValueError(f"{self.urdf}: pose needs 3 finite positions and 4 quaternion values")
        if abs(np.linalg.norm(q) - 1.0) > 1e-6:
            raise ValueError(f"{self.urdf}: quaternion_wxyz {q.tolist()} is not unit")
        transform = np.eye(4)
        transform[:3, :3] = quaternion.to_matrix(q)
        transform[:3, 3] = p
        return transform

    @classmethod
    def from_metadata(cls, entry: dict[str, Any]) -> SceneObject:
        """From a ``metadata["scene"]`` entry, whose ``urdf`` is a path inside ``assets/``.

        Raises
        ------
        DemonstrationError
            For an entry without a ``urdf`` string, or one that names a file outside the kit's
            ``assets/`` folder (absolute, or climbing out with ``..``).
        """
        if not isinstance(entry, dict) or not isinstance(entry.get("urdf"), str):
            raise DemonstrationError(
                f"metadata 'scene' entries need a 'urdf' path string, got {entry!r}"
            )
        try:
            urdf = path_within(entry["urdf"], assets_dir(), "metadata 'scene' urdf")
        except UrdfError as err:
            raise DemonstrationError(str(err)) from None
        return cls(
            urdf=urdf,
            within=assets_dir(),
            position_m=tuple(entry.get("position_m", (0.0, 0.0, 0.0))),
            quaternion_wxyz=tuple(entry.get("quaternion_wxyz", (1.0, 0.0, 0.0, 0.0))),
            graspable=bool(entry.get("graspable", False)),
        )


# -- small geometry helpers ---------------------------------------------------------------------
def _key_indices(values: np.ndarray, tolerance: float, max_step: float = np.inf) -> np.ndarray:
    """Indices of keys to keep so linear interpolation between them stays within ``tolerance``.

    Ramer-Douglas-Peucker on each column against the sample index (the frames are evenly
    spaced); a segment is also split when its end values differ by more than ``max_step`` (keeps
    joint keys less than half a turn apart, so slerp turns the right way).
    """
    values = np.asarray(values, dtype=np.float64).reshape(values.shape[0], -1)
    n = values.shape[0]
    keep = np.zeros(n, dtype=bool)
    keep[[0, n - 1]] = True
    stack = [(0, n - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        s = np.linspace(0.0, 1.0, b - a + 1)[1:-1, None]
        line = values[a] + s * (values[b] - values[a])
        error = np.max(np.abs(values[a + 1 : b] - line), axis=1)
        k = int(np.argmax(error))
        if error[k] > tolerance or np.max(np.abs(values[b] - values[a])) > max_step:
            split = a + 1 + k if error[k] > tolerance else (a + b) // 2
            keep[split] = True
            stack += [(a, split), (split, b)]
    return np.flatnonzero(keep)


def _aabb_distance(point: np.ndarray, low: np.ndarray, high: np.ndarray) -> float:
    return float(np.linalg.norm(np.maximum(0.0, np.maximum(low - point, point - high))))


# -- in-process meshcat -------------------------------------------------------------------------
def _import_meshcat() -> None:
    with warnings.catch_warnings():
        # pyzmq flags meshcat's server module's ioloop import as deprecated; unused here.
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat.servers.zmqserver  # noqa: F401


class _ReplyBox:
    """Stands in for the server's ZMQ socket: collects the replies the scene code sends."""

    def __init__(self) -> None:
        self.replies: list[bytes] = []

    def send(self, data: bytes) -> None:
        self.replies.append(data)


class _InProcessWindow:
    """A meshcat ``ViewerWindow`` that keeps the scene tree in this process.

    ``meshcat.Visualizer(window=_InProcessWindow())`` behaves as with a server, but commands
    go to meshcat's own scene-tree and page code directly (no subprocess, no socket).
    Floats are packed in single precision (ample for drawing; halves the animation's size).
    """

    def __init__(self) -> None:
        _import_meshcat()
        from meshcat.servers.tree import SceneTree
        from meshcat.servers.zmqserver import ZMQWebSocketBridge

        # The bridge's __init__ opens sockets; only its tree and page code are wanted here.
        bridge = ZMQWebSocketBridge.__new__(ZMQWebSocketBridge)
        bridge.tree = SceneTree()
        bridge.websocket_pool = set()
        bridge.zmq_socket = _ReplyBox()
        self._bridge = bridge

    def _request(self, frames: list[bytes]) -> bytes:
        box = self._bridge.zmq_socket
        box.replies.clear()
        self._bridge.handle_zmq(frames)
        if len(box.replies) != 1:
            raise RuntimeError(f"meshcat scene code gave {len(box.replies)} replies, expected 1")
        return box.replies[0]

    def send(self, command: Any) -> None:
        import umsgpack

        data = command.lower()
        reply = self._request(
            [
                data["type"].encode("utf-8"),
                data["path"].encode("utf-8"),
                umsgpack.packb(data, force_float_precision="single"),
            ]
        )
        if reply != b"ok":
            raise RuntimeError(f"meshcat refused {data['type']}: {reply!r}")

    def get_scene(self) -> str:
        return self._request([b"get_scene"]).decode("utf-8")

    def close(self) -> None:
        """Nothing to shut down: no server process or socket exists."""


# -- scene content ------------------------------------------------------------------------------
@dataclasses.dataclass
class _Track:
    path: str
    prop: str  # "position" or "quaternion"
    frames: np.ndarray  # key times in frames
    values: np.ndarray  # (K, 3) or (K, 4) in meshcat order ([x, y, z, w] for quaternions)


def _material(rgb: Sequence[float], opacity: float = 1.0):
    import meshcat.geometry as g

    colour = (
        int(round(rgb[0] * 255)) << 16 | int(round(rgb[1] * 255)) << 8 | int(round(rgb[2] * 255))
    )
    if opacity < 1.0:
        return g.MeshLambertMaterial(color=colour, opacity=float(opacity), transparent=True)
    return g.MeshLambertMaterial(color=colour)


class _MeshCache:
    def __init__(self) -> None:
        self._parts: dict[str, list[MeshPart]] = {}

    def parts(self, visual: UrdfVisual) -> list[MeshPart]:
        key = visual.uri or ""
        if key not in self._parts:
            parts = load_reduced_mesh(key, source_path=visual.path)
            if parts is None:
                if visual.path is None:
                    raise MeshError(f"mesh {visual.uri!r} of link {visual.link!r} cannot be found")
                parts = read_mesh_file(visual.path)
                if sum(p.n_triangles for p in parts) > _ON_THE_FLY_TRIANGLES:
                    warnings.warn(
                        f"{visual.path}: no reduced mesh in assets/meshes; decimating it to "
                        f"{_ON_THE_FLY_TRIANGLES} triangles now (segdmp.viz.build_reduced_meshes "
                        "makes permanent ones)",
                        stacklevel=4,
                    )
                    parts, _ = decimate_to_triangle_count(parts, _ON_THE_FLY_TRIANGLES)
            self._parts[key] = parts
        return self._parts[key]


def _draw_visuals(
    vis,
    model: UrdfModel,
    link_paths: dict[str, str],
    cache: _MeshCache,
    default_rgb: Sequence[float],
) -> list[tuple[np.ndarray, str]]:
    """Add every visual of ``model`` under its link's node; returns (points, link) for bounds."""
    import meshcat.geometry as g

    bounds = []
    for k, visual in enumerate(model.visuals):
        node = vis[f"{link_paths[visual.link]}/visual_{k}"]
        rgba = visual.rgba
        rgb, opacity = (rgba[:3], rgba[3]) if rgba is not None else (None, 1.0)
        transform = visual.origin
        if visual.kind == "mesh":
            parts = cache.parts(visual)
            if not parts:
                raise MeshError(f"mesh {visual.uri!r} of link {visual.link!r} has no triangles")
            scale = np.diag([*visual.scale, 1.0])
            for j, part in enumerate(parts):
                node[f"part_{j}"].set_object(
                    g.TriangularMeshGeometry(part.vertices_m, part.faces),
                    _material(rgb if rgb is not None else part.rgb, opacity),
                )
            node.set_transform(transform @ scale)
            points = np.vstack([p.vertices_m for p in parts]) * np.asarray(visual.scale)
        else:
            material = _material(rgb if rgb is not None else default_rgb, opacity)
            if visual.kind == "box":
                node.set_object(g.Box(list(visual.size)), material)
                half = np.asarray(visual.size) / 2
            elif visual.kind == "cylinder":
                radius, length = visual.size
                node.set_object(g.Cylinder(length, radius), material)
                transform = transform @ _Y_TO_Z
                half = np.array([radius, length / 2, radius])
            else:
                node.set_object(g.Sphere(visual.size[0]), material)
                half = np.full(3, visual.size[0])
            node.set_transform(transform)
            points = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
            points = points * half
        bounds.append((points @ transform[:3, :3].T + transform[:3, 3], visual.link))
    return bounds


def _frame_indices(t_s: np.ndarray, fps: float) -> np.ndarray:
    """Sample index shown at each animation frame (the last sample at or before its time)."""
    n_frames = int(np.floor((t_s[-1] - t_s[0]) * fps + 1e-9)) + 1
    times = t_s[0] + np.arange(n_frames) / fps
    return np.clip(np.searchsorted(t_s, times + 1e-9, side="right") - 1, 0, t_s.shape[0] - 1)


def _estimate_flange_to_tcp(flange: np.ndarray, demo: Demonstration, model_name: str) -> np.ndarray:
    """Constant 4x4 pose of the recorded TCP in the flange frame (least squares over samples)."""
    relative = np.linalg.inv(flange) @ _homogeneous(demo.position_m, demo.quaternion_wxyz)
    offset = relative[:, :3, 3].mean(axis=0)
    # Chordal mean rotation: the rotation nearest (Frobenius) to the mean matrix.
    u, _, vt = np.linalg.svd(relative[:, :3, :3].mean(axis=0))
    rotation = u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt
    estimate = np.eye(4)
    estimate[:3, :3], estimate[:3, 3] = rotation, offset
    residual_m = float(np.max(np.linalg.norm(relative[:, :3, 3] - offset, axis=1)))
    if residual_m > 2e-3:
        warnings.warn(
            f"{demo.source}: the recorded TCP pose is not a fixed offset from the flange of "
            f"{model_name} (spread {residual_m * 1e3:.1f} mm); the gripper is drawn at the mean "
            "offset. Were joint_positions_rad recorded with another robot model?",
            stacklevel=4,
        )
    return estimate


def _carried_poses(
    objects: Sequence[SceneObject],
    object_bounds: Sequence[tuple[np.ndarray, np.ndarray]],
    tcp: np.ndarray,
    command: np.ndarray | None,
    grasp_distance_m: float,
) -> list[np.ndarray]:
    """World pose (N, 4, 4) of each object over the samples, carried while grasped.

    At each closing of the gripper (command 0 -> 1, or 1 at the first sample) the graspable
    object whose bounding box is nearest the TCP, within ``grasp_distance_m``, is attached
    rigidly to the TCP; at the next opening it stays where the TCP put it.
    """
    n = tcp.shape[0]
    poses = [np.broadcast_to(o.pose(), (n, 4, 4)).copy() for o in objects]
    if command is None:
        return poses
    previous = np.r_[0, command[:-1]]
    closings = np.flatnonzero((command == 1) & (previous == 0))
    openings = np.flatnonzero((command == 0) & (previous == 1))
    for k in closings:
        best, best_distance = None, grasp_distance_m
        for index, obj in enumerate(objects):
            if not obj.graspable:
                continue
            low, high = object_bounds[index]
            # The bounding box moves rigidly with the object: test in the object's frame.
            local = np.linalg.inv(poses[index][k]) @ tcp[k]
            distance = _aabb_distance(local[:3, 3], low, high)
            if distance <= best_distance:
                best, best_distance = index, distance
        if best is None:
            continue
        relative = np.linalg.inv(tcp[k]) @ poses[best][k]
        later = openings[openings > k]
        release = int(later[0]) if later.size else n
        poses[best][k:release] = tcp[k:release] @ relative
        if release < n:
            poses[best][release:] = tcp[release] @ relative
    return poses


def _resolve_scene(demo: Demonstration, scene_urdfs) -> list[SceneObject]:
    if scene_urdfs is None:
        entries = demo.metadata.get("scene", [])
        if not isinstance(entries, list):
            raise DemonstrationError(f"{demo.source}: metadata 'scene' must be a list")
        return [SceneObject.from_metadata(e) for e in entries]
    return [o if isinstance(o, SceneObject) else SceneObject(urdf=o) for o in scene_urdfs]


def _pose_tracks(path: str, poses: np.ndarray, frame_times: np.ndarray) -> list[_Track]:
    """Position and quaternion tracks of a node from its (F, 4, 4) poses at the frames."""
    quat = quaternion.make_continuous(quaternion.from_matrix(poses[:, :3, :3]))
    keys_p = _key_indices(poses[:, :3, 3], _POSITION_TOL_M)
    keys_q = _key_indices(quat, _QUATERNION_TOL)
    return [
        _Track(path, "position", frame_times[keys_p], poses[keys_p, :3, 3]),
        # meshcat quaternions are [x, y, z, w]
        _Track(path, "quaternion", frame_times[keys_q], np.roll(quat[keys_q], -1, axis=1)),
    ]


def _homogeneous(position_m: np.ndarray, quaternion_wxyz: np.ndarray) -> np.ndarray:
    transform = np.zeros((position_m.shape[0], 4, 4))
    transform[:, :3, :3] = quaternion.to_matrix(quaternion_wxyz)
    transform[:, :3, 3] = position_m
    transform[:, 3, 3] = 1.0
    return transform


class _PageBuilder:
    """Builds one page: each ``draw_*`` adds meshcat objects and animation tracks."""

    def __init__(self, demo: Demonstration, fps: float) -> None:
        import meshcat

        self.demo = demo
        self.fps = fps
        self.frames = _frame_indices(demo.t_s, fps)  # sample shown at each frame
        self.frame_times = (demo.t_s[self.frames] - demo.t_s[0]) * fps  # meshcat counts frames
        self.vis = meshcat.Visualizer(window=_InProcessWindow())
        self.tracks: list[_Track] = []
        self.bounds: list[np.ndarray] = [demo.position_m]
        self.cache = _MeshCache()

    def draw_arm(self, robot_urdf, flange_link: str) -> tuple[str, np.ndarray]:
        """The arm, one node per joint origin (static) holding one per link (the joint motion).

        Returns the node the gripper hangs from and the drawn TCP poses (N, 4, 4).
        """
        demo, frames, vis = self.demo, self.frames, self.vis
        if demo.joint_positions_rad is None:
            warnings.warn(
                f"{demo.source}: no joint_positions_rad; the page shows the gripper, workpieces "
                "and TCP path without the arm",
                stacklevel=4,
            )
            tcp = _homogeneous(demo.position_m, demo.quaternion_wxyz)
            self.tracks += _pose_tracks("cell/tcp", tcp[frames], self.frame_times)
            return "cell/tcp", tcp
        model = read_urdf(robot_urdf if robot_urdf is not None else ur5_urdf_path())
        if flange_link not in model.links:
            raise ValueError(f"{model.source}: has no link {flange_link!r} to mount the gripper")
        q = demo.joint_positions_rad
        values = model.joint_values(q)
        link_paths = {model.root: f"cell/robot/{model.root}"}
        for joint in model.tree_order():
            origin_path = f"{link_paths[joint.parent]}/{joint.name}"
            path = link_paths[joint.child] = f"{origin_path}/{joint.child}"
            vis[origin_path].set_transform(joint.origin)
            value = values.get(joint.name)
            if value is None:
                continue
            shown = value[frames]
            vis[path].set_transform(joint_motion(joint, shown[0], ()))
            if joint.type == "prismatic":
                keys = _key_indices(shown, _POSITION_TOL_M)
                offsets = shown[keys, None] * joint.axis
                self.tracks.append(_Track(path, "position", self.frame_times[keys], offsets))
            else:
                # Keys under a quarter turn apart, so slerp takes the joint's way round.
                keys = _key_indices(shown, _JOINT_TOL_RAD, max_step=np.pi / 2)
                half = shown[keys] / 2
                quat_xyzw = np.column_stack([np.sin(half)[:, None] * joint.axis, np.cos(half)])
                self.tracks.append(_Track(path, "quaternion", self.frame_times[keys], quat_xyzw))
        _draw_visuals(vis, model, link_paths, self.cache, _ARM_COLOUR)
        # Frame the view on the link origins, so it does not depend on what the links look like.
        sampled = model.forward_kinematics(q[frames[:: max(1, len(frames) // 20)]])
        self.bounds += [poses[:, :3, 3] for poses in sampled.values()]
        flange = model.forward_kinematics(q)[flange_link]
        flange_to_tcp = _estimate_flange_to_tcp(flange, demo, model.name)
        gripper_parent = f"{link_paths[flange_link]}/tcp"
        vis[gripper_parent].set_transform(flange_to_tcp)
        # Carried parts follow the drawn gripper (FK), which matches the recorded TCP.
        return gripper_parent, flange @ flange_to_tcp

    def draw_gripper(self, parent: str) -> None:
        """FT 300, 2F-85 body and pads in the TCP frame (z out of the tool, TCP between pads)."""
        import meshcat.geometry as g

        demo, frames = self.demo, self.frames
        grip = self.vis[f"{parent}/gripper"]
        coupling_z = -TCP_IN_GRIPPER_M
        sensor_pose = _Y_TO_Z.copy()
        sensor_pose[2, 3] = coupling_z - FT300_THICKNESS_M / 2
        grip["sensor"].set_object(
            g.Cylinder(FT300_THICKNESS_M, FT300_DIAMETER_M / 2), _material(_SENSOR_COLOUR)
        )
        grip["sensor"].set_transform(sensor_pose)
        grip["body"].set_object(g.Box(list(GRIPPER_BODY_SIZE_M)), _material(_GRIPPER_COLOUR))
        grip["body"].set_transform(
            _translation([0.0, 0.0, coupling_z + GRIPPER_BODY_SIZE_M[2] / 2])
        )
        if demo.gripper_width_m is not None:
            width = np.clip(demo.gripper_width_m[frames], 0.0, GRIPPER_STROKE_M)
        else:
            width = np.full(frames.shape[0], GRIPPER_STROKE_M)
        pad_z = coupling_z + GRIPPER_BODY_SIZE_M[2] + PAD_SIZE_M[2] / 2
        keys = _key_indices(width, _WIDTH_TOL_M)
        for side, sign in (("finger_left", 1.0), ("finger_right", -1.0)):
            grip[side].set_object(g.Box(list(PAD_SIZE_M)), _material(_PAD_COLOUR))
            x = sign * (width / 2 + PAD_SIZE_M[0] / 2)
            positions = np.column_stack([x, np.zeros_like(x), np.full_like(x, pad_z)])
            grip[side].set_transform(_translation(positions[0]))
            self.tracks.append(
                _Track(
                    f"{parent}/gripper/{side}", "position", self.frame_times[keys], positions[keys]
                )
            )

    def draw_scene(
        self, objects: Sequence[SceneObject], tcp: np.ndarray, grasp_distance_m: float
    ) -> None:
        """Workpieces: static, except graspable ones carried while the gripper holds them."""
        object_bounds = []
        for index, obj in enumerate(objects):
            model = read_urdf(obj.urdf, within=obj.within)
            poses = model.forward_kinematics(np.zeros(len(model.actuated_joints)))
            link_paths = {}
            for link in model.links:
                link_paths[link] = f"cell/scene/object_{index}/{link}"
                self.vis[link_paths[link]].set_transform(poses[link])
            drawn = _draw_visuals(self.vis, model, link_paths, self.cache, _WORKPIECE_COLOUR)
            points = [p @ poses[link][:3, :3].T + poses[link][:3, 3] for p, link in drawn]
            points = np.vstack(points) if points else np.zeros((1, 3))
            object_bounds.append((points.min(axis=0), points.max(axis=0)))
            self.bounds.append(points @ obj.pose()[:3, :3].T + obj.pose()[:3, 3])
        carried = _carried_poses(
            objects, object_bounds, tcp, self.demo.gripper_command, grasp_distance_m
        )
        for index, poses in enumerate(carried):
            path = f"cell/scene/object_{index}"
            self.vis[path].set_transform(poses[0])
            if not np.allclose(poses, poses[0]):
                self.tracks += _pose_tracks(path, poses[self.frames], self.frame_times)

    def draw_path(self) -> None:
        """The TCP path, coloured by ground-truth phase when recorded.

        Only the points (and phase changes) that linear interpolation cannot reproduce within
        0.3 mm are kept.
        """
        import meshcat.geometry as g

        demo = self.demo
        keep = _key_indices(demo.position_m, _POSITION_TOL_M)
        if demo.phase is not None:
            changes = np.flatnonzero(np.diff(demo.phase)) + 1
            keep = np.union1d(keep, np.r_[changes - 1, changes])
            colours = np.array([PHASE_COLOURS[Phase(int(p))] for p in demo.phase[keep]])
        else:
            colours = np.tile(_PATH_COLOUR, (keep.shape[0], 1))
        self.vis["cell/tcp_path"].set_object(
            g.Line(
                g.PointsGeometry(
                    demo.position_m[keep].T.astype(np.float32), colours.T.astype(np.float32)
                ),
                g.LineBasicMaterial(vertexColors=True),
            )
        )

    def finish(self, loop: bool) -> str:
        """Bench, camera, background and the animation; returns the page."""
        import meshcat.geometry as g
        from meshcat.animation import Animation, AnimationClip, AnimationTrack

        vis = self.vis
        _set_camera(vis, np.vstack(self.bounds))
        vis["cell/bench"].set_object(g.Box([*_BENCH_SIZE_M, 0.02]), _material(_BENCH_COLOUR))
        vis["cell/bench"].set_transform(_translation([0.0, 0.0, -0.0105]))
        vis["/Background"].set_property("top_color", [0.93, 0.94, 0.96])
        vis["/Background"].set_property("bottom_color", [0.75, 0.78, 0.82])
        animation = Animation(default_framerate=self.fps)
        for track in self.tracks:
            clip = animation.clips.setdefault(vis[track.path].path, AnimationClip(fps=self.fps))
            jstype = "quaternion" if track.prop == "quaternion" else "vector3"
            clip.tracks[track.prop] = AnimationTrack(
                track.prop, jstype, frames=track.frames.tolist(), values=track.values.tolist()
            )
        if animation.clips:
            # Looping replays for about an hour of viewing; once stops at the last pose.
            duration_s = max(self.demo.duration_s, 1.0 / self.fps)
            repetitions = int(min(1e6, 3600 / duration_s)) + 1 if loop else 1
            vis.set_animation(animation, play=True, repetitions=repetitions)
        return vis.static_html()


def scene_page_html(
    demo: Demonstration,
    scene_urdfs: Iterable[SceneObject | str | os.PathLike] | None = None,
    fps: float = 25.0,
    robot_urdf: str | os.PathLike | None = None,
    flange_link: str = "tool0",
    grasp_distance_m: float = 0.02,
    loop: bool = True,
    title: str | None = None,
    caption: str | None = None,
) -> str:
    """The page's HTML for one demonstration (parameters as :func:`write_scene_page`)."""
    if not np.isfinite(fps) or not 1.0 <= fps <= 125.0:
        raise ValueError(f"fps must be in [1, 125] frames per second, got {fps}")
    if not np.isfinite(grasp_distance_m) or grasp_distance_m < 0:
        raise ValueError(f"grasp_distance_m must be >= 0, got {grasp_distance_m}")
    _import_meshcat()
    objects = _resolve_scene(demo, scene_urdfs)
    builder = _PageBuilder(demo, fps)
    gripper_parent, tcp = builder.draw_arm(robot_urdf, flange_link)
    builder.draw_gripper(gripper_parent)
    builder.draw_scene(objects, tcp, grasp_distance_m)
    builder.draw_path()
    return _with_overlay(builder.finish(loop), demo, title, caption)


def _with_overlay(page: str, demo: Demonstration, title: str | None, caption: str | None) -> str:
    """The page with a title, a legend of the path's colours and a caption over the view."""
    import html

    if title is None:
        title = Path(str(demo.source)).name if demo.source else "Demonstration"
    if demo.phase is not None:
        present = [Phase(int(p)) for p in np.unique(demo.phase)]
        entries = [(PHASE_COLOURS[p], p.name.lower().replace("_", " ")) for p in present]
    else:
        entries = [(_PATH_COLOUR, "TCP path")]
    items = "".join(
        '<li><span style="display:inline-block;width:1.6em;height:0.35em;margin-right:0.4em;'
        f'vertical-align:middle;background:rgb({",".join(str(round(255 * c)) for c in colour)})">'
        f"</span>{html.escape(label)}</li>"
        for colour, label in entries
    )
    overlay = (
        '<div id="segdmp-overlay" style="position:fixed;top:8px;left:8px;max-width:30em;'
        "padding:6px 10px;background:rgba(255,255,255,0.85);border-radius:4px;"
        'font:13px sans-serif;color:#222;pointer-events:none;z-index:10">'
        f'<div id="segdmp-title" style="font-weight:bold;font-size:15px">{html.escape(title)}</div>'
        f'<ul id="segdmp-legend" style="list-style:none;margin:4px 0;padding:0">{items}</ul>'
        + (f'<div id="segdmp-caption">{html.escape(caption)}</div>' if caption else "")
        + "</div>"
    )
    closing = page.rfind("</body>")
    if closing < 0:
        return page + overlay
    return page[:closing] + overlay + page[closing:]


def _translation(p: Sequence[float]) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, 3] = p
    return transform


def _set_camera(vis, points: np.ndarray) -> None:
    """Frame the scene: centre it on the orbit target, camera front right and above.

    meshcat's orbit controls look at the world origin, so the whole cell is shifted to put
    the centre of its bounds there; the camera's parent node ``rotated`` is y-up.
    """
    low, high = points.min(axis=0), points.max(axis=0)
    centre = (low + high) / 2
    radius = max(0.25, float(np.linalg.norm(high - low)) / 2)
    vis["cell"].set_transform(_translation(-centre))
    direction = np.array([1.0, -1.25, 0.8])
    eye = direction / np.linalg.norm(direction) * radius * 2.4
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(eye[0]), float(eye[2]), float(-eye[1])]
    )
    vis["/Axes"].set_property("visible", False)
    # The stock 20 m grid renders only near the horizon from this height; a bench plate
    # under the robot gives the ground instead.
    vis["/Grid"].set_property("visible", False)


def write_scene_page(
    demo: Demonstration,
    path: str | os.PathLike,
    scene_urdfs: Iterable[SceneObject | str | os.PathLike] | None = None,
    fps: float = 25.0,
    robot_urdf: str | os.PathLike | None = None,
    flange_link: str = "tool0",
    grasp_distance_m: float = 0.02,
    loop: bool = True,
    max_bytes: int = MAX_PAGE_BYTES,
    title: str | None = None,
    caption: str | None = None,
) -> Path:
    """Write a self-contained, animated meshcat page of a demonstration; return its path.

    The page shows the UR5 (reduced meshes from ``assets/meshes/``) moved by
    ``joint_positions_rad``, a box gripper (FT 300 sensor, 2F-85-sized body and fingers that
    open to ``gripper_width_m``) at the TCP, the scene's workpieces (graspable ones carried while
    the gripper holds them) and the TCP path coloured by task phase. Animation keys are sampled
    at ``fps`` and reduced to those that linear interpolation cannot reproduce within 1 mrad /
    0.3 mm. A page that would exceed ``max_bytes`` is rebuilt at a lower frame rate (with a
    warning). The file is written atomically.

    Parameters
    ----------
    demo : Demonstration
        Needs ``joint_positions_rad`` to draw the arm (without it: gripper, scene and path only).
    path : path-like
        The ``.html`` file to write.
    scene_urdfs : iterable of SceneObject or path, optional
        Workpieces and fixtures; a plain path is placed at the base-frame origin. Default: the
        demonstration's ``metadata["scene"]`` list (entries ``{"urdf", "position_m",
        "quaternion_wxyz", "graspable"}``, ``urdf`` relative to ``assets/``), else none.
    fps : float
        Animation key rate, frames per second (playback is real time).
    robot_urdf : path-like, optional
        The arm's URDF; default the example-robot-data UR5. Its actuated joints, in file order,
        are the columns of ``joint_positions_rad``.
    flange_link : str
        Link the gripper is mounted on.
    grasp_distance_m : float
        How close (to its bounding box) the TCP must be for a closing gripper to pick an object.
    loop : bool
        Replay the animation for about an hour instead of once.
    max_bytes : int
        Size limit of the page.
    title, caption : str, optional
        Shown over the view (top left) with a legend of the path's colours: its phases, or
        "TCP path" when the demonstration has no phase labels. Default title: the source's name.
    """
    path = Path(path)
    if path.suffix.lower() not in (".html", ".htm"):
        raise ValueError(f"{path}: a scene page must end in .html")
    rate = float(fps)
    while True:
        page = scene_page_html(
            demo,
            scene_urdfs,
            rate,
            robot_urdf,
            flange_link,
            grasp_distance_m,
            loop,
            title=title,
            caption=caption,
        )
        size = len(page.encode("utf-8"))
        if size <= max_bytes:
            break
        if rate <= 1.0:
            raise ValueError(
                f"{path}: the page would be {size} bytes even at 1 frame/s, over the "
                f"{max_bytes}-byte limit (the viewer script alone is ~853 kB); draw fewer "
                "scene objects or render a slice of the demonstration"
            )
        new_rate = max(1.0, rate * 0.6)
        warnings.warn(
            f"{path}: {size} bytes at {rate:.1f} frames/s exceeds {max_bytes}; trying "
            f"{new_rate:.1f} frames/s",
            stacklevel=2,
        )
        rate = new_rate
    atomic_write_text(path, page)
    return path
