"""The kit's URDF reader and forward kinematics (pure numpy): the simulator's and the pages'.

Reads links, joints (origin, axis, limits, mimic), and visual geometry (mesh, box, cylinder,
sphere, with material colours). Forward kinematics composes, along the tree from the root,

    T_child = T_parent @ T_origin @ M(q),

with ``M(q)`` a rotation by ``q`` about the joint axis (revolute, continuous) or a translation by
``q`` along it (prismatic), and identity for fixed joints (URDF specification, ROS wiki):
:meth:`UrdfModel.forward_kinematics` gives every link, batched over joint vectors (for drawing);
:meth:`UrdfModel.chain` gives a :class:`KinematicChain` from the root to one link with its
geometric Jacobian, fast for one joint vector (for control at 125 Hz).

A URDF named by a file someone else wrote (a recording's ``metadata["scene"]``) is read with
``within=`` a folder: the URDF and every mesh it names must lie inside it
(:func:`path_within`).
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

__all__ = [
    "UrdfError",
    "UrdfJoint",
    "UrdfVisual",
    "UrdfModel",
    "KinematicChain",
    "read_urdf",
    "parse_urdf",
    "path_within",
    "resolve_package_uri",
    "rpy_to_matrix",
    "joint_motion",
]

_MOVING = ("revolute", "continuous", "prismatic")
_KNOWN_JOINTS = (*_MOVING, "fixed", "floating", "planar")


class UrdfError(ValueError):
    """A URDF is malformed or unsupported; the message names the file and element."""


def rpy_to_matrix(rpy: Sequence[float]) -> np.ndarray:
    """URDF roll-pitch-yaw (fixed axes X, Y, Z) to a rotation matrix ``Rz(y) Ry(p) Rx(r)``."""
    roll, pitch, yaw = (float(a) for a in rpy)
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def path_within(path: str | os.PathLike, root: str | os.PathLike, what: str) -> Path:
    """``path`` (relative to ``root`` unless absolute), refused unless it lies inside ``root``.

    Raises
    ------
    UrdfError
        Naming ``what`` when the path is absolute and outside, or climbs out with ``..`` (also
        through a symbolic link).
    """
    root = Path(root).resolve()
    candidate = Path(path)
    full = (candidate if candidate.is_absolute() else root / candidate).resolve()
    if full != root and root not in full.parents:
        raise UrdfError(
            f"{what}: {str(path)!r} is outside {root}; only files inside that folder are read "
            "(a relative path without '..')"
        )
    return full


@dataclasses.dataclass(frozen=True, eq=False)
class UrdfJoint:
    """A URDF joint. ``origin`` is the 4x4 pose of the child frame in the parent frame at q = 0."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float = -np.inf
    upper: float = np.inf
    mimic: tuple[str, float, float] | None = None  # (joint, multiplier, offset)


@dataclasses.dataclass(frozen=True, eq=False)
class UrdfVisual:
    """One ``<visual>`` of a link.

    ``kind`` is ``"mesh"``, ``"box"``, ``"cylinder"`` or ``"sphere"``; ``size`` holds the box
    edge lengths (3), the cylinder's radius and length (2) or the sphere's radius (1), metres.
    For meshes, ``uri`` is the filename as written and ``path`` the resolved file (None when it
    cannot be found); ``scale`` the mesh scale. ``rgba`` is the material colour, when given.
    """

    link: str
    origin: np.ndarray
    kind: str
    size: tuple[float, ...] = ()
    uri: str | None = None
    path: Path | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    rgba: tuple[float, float, float, float] | None = None


@dataclasses.dataclass(frozen=True, eq=False)
class UrdfModel:
    """A parsed URDF: a tree of links joined by joints, with visual geometry."""

    name: str
    root: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    visuals: tuple[UrdfVisual, ...]
    source: str = "<memory>"

    @property
    def actuated_joints(self) -> tuple[str, ...]:
        """Names of the moving, non-mimic joints in file order: the order of joint vectors."""
        return tuple(j.name for j in self.joints if j.type in _MOVING and j.mimic is None)

    def joint(self, name: str) -> UrdfJoint:
        for j in self.joints:
            if j.name == name:
                return j
        raise UrdfError(f"{self.source}: no joint named {name!r}")

    def tree_order(self) -> tuple[UrdfJoint, ...]:
        """Joints ordered so each parent link is placed before its children (breadth first)."""
        by_parent: dict[str, list[UrdfJoint]] = {}
        for j in self.joints:
            by_parent.setdefault(j.parent, []).append(j)
        ordered, queue = [], [self.root]
        while queue:
            link = queue.pop(0)
            for j in by_parent.get(link, []):
                ordered.append(j)
                queue.append(j.child)
        return tuple(ordered)

    def joint_values(self, joint_positions: np.ndarray) -> dict[str, np.ndarray]:
        """Values of every moving joint (mimic joints included) from the actuated vector.

        ``joint_positions`` is (..., n_actuated) in :attr:`actuated_joints` order (rad or m).
        """
        q = np.asarray(joint_positions, dtype=np.float64)
        names = self.actuated_joints
        if q.shape[-1:] != (len(names),):
            raise UrdfError(
                f"{self.source}: joint positions must have {len(names)} columns "
                f"({', '.join(names)}), got shape {q.shape}"
            )
        if not np.all(np.isfinite(q)):
            raise UrdfError(f"{self.source}: joint positions hold NaN or inf")
        values = {name: q[..., k] for k, name in enumerate(names)}
        for j in self.joints:
            if j.mimic is not None:
                master, multiplier, offset = j.mimic
                if master not in values:
                    raise UrdfError(f"{self.source}: joint {j.name!r} mimics unknown {master!r}")
                values[j.name] = multiplier * values[master] + offset
        return values

    def forward_kinematics(self, joint_positions: np.ndarray) -> dict[str, np.ndarray]:
        """Pose of every link frame in the root frame.

        Parameters
        ----------
        joint_positions : (n_actuated,) or (N, n_actuated) array
            Joint values in :attr:`actuated_joints` order: rad for revolute, m for prismatic.

        Returns
        -------
        dict of link name -> (4, 4) or (N, 4, 4) homogeneous transforms.
        """
        q = np.asarray(joint_positions, dtype=np.float64)
        batch = q.shape[:-1]
        values = self.joint_values(q)
        identity = np.broadcast_to(np.eye(4), (*batch, 4, 4))
        poses = {self.root: identity}
        for j in self.tree_order():
            motion = joint_motion(j, values.get(j.name), batch)
            poses[j.child] = poses[j.parent] @ j.origin @ motion
        return poses

    def chain(self, tip_link: str) -> KinematicChain:
        """The serial chain from the root to ``tip_link`` (see :class:`KinematicChain`)."""
        return KinematicChain(self, tip_link)


def joint_motion(joint: UrdfJoint, value: np.ndarray | None, batch: tuple[int, ...]) -> np.ndarray:
    """The joint's motion ``M(q)`` as (..., 4, 4): rotation about / translation along its axis."""
    motion = np.broadcast_to(np.eye(4), (*batch, 4, 4)).copy()
    if joint.type not in _MOVING or value is None:
        return motion
    q = np.asarray(value, dtype=np.float64)
    axis = joint.axis
    if joint.type == "prismatic":
        motion[..., :3, 3] = q[..., None] * axis
        return motion
    # Rodrigues: R = I + sin(q) K + (1 - cos(q)) K^2
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(q)[..., None, None], np.cos(q)[..., None, None]
    motion[..., :3, :3] = np.eye(3) + s * k + (1 - c) * (k @ k)
    return motion


# -- a serial chain for control -----------------------------------------------------------------
def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    t = 1 - c
    return np.array(
        [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    )


def _origin_times_joint(r_o: np.ndarray, basis: int, axis: np.ndarray, angle: float) -> np.ndarray:
    """``R_origin @ Rot(axis, angle)``, by columns when the axis is a basis vector."""
    c, s = math.cos(angle), math.sin(angle)
    if basis == 2:
        m = r_o.copy()
        m[:, 0] = c * r_o[:, 0] + s * r_o[:, 1]
        m[:, 1] = c * r_o[:, 1] - s * r_o[:, 0]
        return m
    if basis == 1:
        m = r_o.copy()
        m[:, 0] = c * r_o[:, 0] - s * r_o[:, 2]
        m[:, 2] = s * r_o[:, 0] + c * r_o[:, 2]
        return m
    return r_o @ _axis_rotation(axis, angle)


def _cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (np.cross is ~10x slower for small arrays)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class KinematicChain:
    """The revolute joints from a URDF's root to one link: pose and geometric Jacobian.

    Consecutive fixed joints are merged into the next joint's origin, so one evaluation costs
    one rotation per revolute joint. Build it with :meth:`UrdfModel.chain`.

    Attributes
    ----------
    joint_names : tuple of str
        The revolute joints from the root out: the order of the joint vector.
    """

    def __init__(self, model: UrdfModel, tip_link: str) -> None:
        by_child = {j.child: j for j in model.joints}
        if tip_link not in model.links:
            raise UrdfError(f"{model.source}: no link named {tip_link!r}")
        path: list[UrdfJoint] = []
        link = tip_link
        while link in by_child:
            joint = by_child[link]
            if joint.type not in ("revolute", "fixed") or joint.mimic is not None:
                raise UrdfError(
                    f"{model.source}: joint {joint.name!r} ({joint.type}) on the chain to "
                    f"{tip_link!r}; a chain has revolute and fixed joints only"
                )
            path.append(joint)
            link = joint.parent
        path.reverse()
        joints = []
        pending = np.eye(4)
        for joint in path:
            pending = pending @ joint.origin
            if joint.type == "revolute":
                r_o = pending[:3, :3].copy()
                basis = -1
                for k in range(3):
                    if np.allclose(joint.axis, np.eye(3)[k]):
                        basis = k
                joints.append((pending[:3, 3].copy(), r_o, r_o @ joint.axis, basis, joint.axis))
                pending = np.eye(4)
        self.joint_names = tuple(j.name for j in path if j.type == "revolute")
        self._joints = tuple(joints)
        self._t_last = pending[:3, 3].copy()
        self._r_last = pending[:3, :3].copy()

    @property
    def n_joints(self) -> int:
        return len(self._joints)

    def forward_kinematics(self, q_rad) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The tip's pose and the geometric Jacobian at ``q_rad`` (rad, :attr:`joint_names`).

        Returns
        -------
        position_m : (3,) the tip's position in the root frame
        rotation : (3, 3) the tip's orientation (columns: its axes in the root frame)
        jacobian : (6, n) ``[v; w] = J qdot``, root frame, linear rows first
        """
        rot = np.eye(3)
        pos = np.zeros(3)
        n = len(self._joints)
        origins = np.empty((n, 3))
        axes = np.empty((n, 3))
        for i, (t_o, r_o, axis_in_parent, basis, axis) in enumerate(self._joints):
            pos = pos + rot @ t_o
            origins[i] = pos
            axes[i] = rot @ axis_in_parent
            rot = rot @ _origin_times_joint(r_o, basis, axis, float(q_rad[i]))
        pos = pos + rot @ self._t_last
        rot = rot @ self._r_last
        jacobian = np.empty((6, n))
        jacobian[:3] = _cross_rows(axes, pos - origins).T
        jacobian[3:] = axes.T
        return pos, rot, jacobian


# -- parsing ------------------------------------------------------------------------------------
def resolve_package_uri(
    uri: str, urdf_dir: Path, package_dirs: Mapping[str, str | os.PathLike] | None = None
) -> Path | None:
    """File for a URDF mesh filename: ``package://NAME/rest``, ``file://...`` or relative.

    ``package://NAME`` is looked up in ``package_dirs``, then in installed cmeel packages
    (``<site-packages>/cmeel.prefix/share/NAME``, as example-robot-data installs), then in
    ``ROS_PACKAGE_PATH``, then as a folder named NAME above the URDF. Returns None if not found.
    """
    if uri.startswith("file://"):
        candidate = Path(uri[len("file://") :])
        return candidate if candidate.is_file() else None
    if not uri.startswith("package://"):
        candidate = Path(uri) if os.path.isabs(uri) else urdf_dir / uri
        return candidate if candidate.is_file() else None
    name, _, rest = uri[len("package://") :].partition("/")
    roots: list[Path] = []
    if package_dirs and name in package_dirs:
        roots.append(Path(package_dirs[name]))
    roots += [Path(entry) / "cmeel.prefix" / "share" / name for entry in sys.path if entry]
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if entry:
            roots.append(Path(entry) / name)
    roots += [parent for parent in urdf_dir.resolve().parents if parent.name == name]
    for root in roots:
        candidate = root / rest
        if candidate.is_file():
            return candidate
    return None


def _floats(text: str | None, count: int, default: Sequence[float], where: str) -> np.ndarray:
    if text is None:
        return np.asarray(default, dtype=np.float64)
    try:
        values = np.array(text.split(), dtype=np.float64)
    except ValueError as err:
        raise UrdfError(f"{where}: not numbers: {text!r}") from err
    if values.shape != (count,) or not np.all(np.isfinite(values)):
        raise UrdfError(f"{where}: expected {count} finite numbers, got {text!r}")
    return values


def _origin(element: ET.Element | None, where: str) -> np.ndarray:
    transform = np.eye(4)
    if element is not None:
        transform[:3, :3] = rpy_to_matrix(_floats(element.get("rpy"), 3, (0, 0, 0), where))
        transform[:3, 3] = _floats(element.get("xyz"), 3, (0, 0, 0), where)
    return transform


def _colour(material: ET.Element | None, named: Mapping[str, tuple], where: str):
    if material is None:
        return None
    colour = material.find("color")
    if colour is not None:
        rgba = _floats(colour.get("rgba"), 4, (1, 1, 1, 1), f"{where} <color>")
        return tuple(float(c) for c in np.clip(rgba, 0.0, 1.0))
    return named.get(material.get("name", ""))


def read_urdf(
    path: str | os.PathLike,
    package_dirs: Mapping[str, str | os.PathLike] | None = None,
    within: str | os.PathLike | None = None,
) -> UrdfModel:
    """Parse a URDF file.

    Parameters
    ----------
    path : path-like
        The ``.urdf`` file.
    package_dirs : mapping, optional
        ``{package name: folder}`` for ``package://`` mesh filenames (see
        :func:`resolve_package_uri` for the fallbacks).
    within : path-like, optional
        A folder the file and every mesh it names must lie in (:func:`path_within`); a
        relative ``path`` is then relative to it.

    Raises
    ------
    UrdfError
        For unreadable XML, a missing link or joint attribute, bad numbers, a joint type
        outside the URDF specification, a zero joint axis, a link graph that is not a tree, or
        a file outside ``within``.
    """
    path = Path(path)
    if within is not None:
        path = path_within(path, within, "URDF")
    if not path.is_file():
        raise UrdfError(f"{path}: no such URDF file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise UrdfError(f"{path}: cannot be read as a UTF-8 text file ({err})") from err
    model = parse_urdf(text, str(path), path.parent, package_dirs)
    if within is not None:
        for visual in model.visuals:
            if visual.kind == "mesh":
                where = f"{path}: link {visual.link!r} mesh"
                if visual.path is None:
                    path_within(visual.uri, path.parent, where)
                else:
                    path_within(visual.path, within, where)
    return model


def parse_urdf(
    text: str,
    source: str = "<memory>",
    base_dir: str | os.PathLike = ".",
    package_dirs: Mapping[str, str | os.PathLike] | None = None,
) -> UrdfModel:
    """Parse URDF text (``source`` names it in errors; relative meshes are found from
    ``base_dir``). See :func:`read_urdf`."""
    base_dir = Path(base_dir)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise UrdfError(f"{source}: not valid XML ({err})") from err
    if root.tag != "robot":
        raise UrdfError(f"{source}: the root element is <{root.tag}>, not <robot>")
    where = source
    named_colours = {}
    for material in root.findall("material"):
        rgba = _colour(material, {}, f"{where}: material {material.get('name')!r}")
        if rgba is not None:
            named_colours[material.get("name", "")] = rgba

    links: list[str] = []
    visuals: list[UrdfVisual] = []
    for link in root.findall("link"):
        name = link.get("name")
        if not name:
            raise UrdfError(f"{where}: a <link> has no name")
        if name in links:
            raise UrdfError(f"{where}: link {name!r} is defined twice")
        links.append(name)
        for k, visual in enumerate(link.findall("visual")):
            visuals.append(
                _parse_visual(
                    visual,
                    name,
                    f"{where}: link {name!r} visual {k}",
                    base_dir,
                    named_colours,
                    package_dirs,
                )
            )

    joints: list[UrdfJoint] = []
    for joint in root.findall("joint"):
        joints.append(_parse_joint(joint, where, set(links)))

    children = [j.child for j in joints]
    duplicated = {c for c in children if children.count(c) > 1}
    if duplicated:
        raise UrdfError(f"{where}: links {sorted(duplicated)} have more than one parent joint")
    roots = [link for link in links if link not in children]
    if len(roots) != 1:
        raise UrdfError(f"{where}: expected one root link, found {roots or 'none (a cycle)'}")
    model = UrdfModel(
        name=root.get("name", Path(source).stem),
        root=roots[0],
        links=tuple(links),
        joints=tuple(joints),
        visuals=tuple(visuals),
        source=where,
    )
    if len(model.tree_order()) != len(joints):
        raise UrdfError(f"{where}: the joints do not form a tree rooted at {roots[0]!r}")
    return model


def _parse_joint(joint: ET.Element, where: str, links: set[str]) -> UrdfJoint:
    name = joint.get("name")
    kind = joint.get("type")
    here = f"{where}: joint {name!r}"
    if not name or not kind:
        raise UrdfError(f"{where}: a <joint> lacks its name or type")
    if kind not in _KNOWN_JOINTS:
        raise UrdfError(f"{here}: unknown joint type {kind!r} (URDF allows {_KNOWN_JOINTS})")
    parent, child = joint.find("parent"), joint.find("child")
    if parent is None or child is None:
        raise UrdfError(f"{here}: needs <parent link=...> and <child link=...>")
    for end in (parent.get("link"), child.get("link")):
        if end not in links:
            raise UrdfError(f"{here}: refers to undefined link {end!r}")
    axis_element = joint.find("axis")
    axis = _floats(
        None if axis_element is None else axis_element.get("xyz"), 3, (1, 0, 0), f"{here} <axis>"
    )
    norm = np.linalg.norm(axis)
    if kind in _MOVING and norm < 1e-12:
        raise UrdfError(f"{here}: the axis is zero")
    limit = joint.find("limit")
    lower = float(limit.get("lower", "-inf")) if limit is not None else -np.inf
    upper = float(limit.get("upper", "inf")) if limit is not None else np.inf
    mimic_element = joint.find("mimic")
    mimic = None
    if mimic_element is not None:
        mimic = (
            mimic_element.get("joint", ""),
            float(mimic_element.get("multiplier", "1")),
            float(mimic_element.get("offset", "0")),
        )
    return UrdfJoint(
        name=name,
        type=kind,
        parent=parent.get("link"),
        child=child.get("link"),
        origin=_origin(joint.find("origin"), f"{here} <origin>"),
        axis=axis / norm if norm > 0 else axis,
        lower=lower,
        upper=upper,
        mimic=mimic,
    )


def _parse_visual(
    visual: ET.Element,
    link: str,
    here: str,
    urdf_dir: Path,
    named_colours: Mapping[str, tuple],
    package_dirs: Mapping[str, str | os.PathLike] | None,
) -> UrdfVisual:
    origin = _origin(visual.find("origin"), f"{here} <origin>")
    rgba = _colour(visual.find("material"), named_colours, here)
    geometry = visual.find("geometry")
    shape = None if geometry is None else next(iter(geometry), None)
    if shape is None:
        raise UrdfError(f"{here}: <geometry> is missing or empty")
    if shape.tag == "box":
        size = _floats(shape.get("size"), 3, (), f"{here} <box size>")
        kind, dims = "box", tuple(float(s) for s in size)
    elif shape.tag == "cylinder":
        radius = _floats(shape.get("radius"), 1, (), f"{here} <cylinder radius>")
        length = _floats(shape.get("length"), 1, (), f"{here} <cylinder length>")
        kind, dims = "cylinder", (float(radius[0]), float(length[0]))
    elif shape.tag == "sphere":
        radius = _floats(shape.get("radius"), 1, (), f"{here} <sphere radius>")
        kind, dims = "sphere", (float(radius[0]),)
    elif shape.tag == "mesh":
        uri = shape.get("filename")
        if not uri:
            raise UrdfError(f"{here}: <mesh> has no filename")
        scale = _floats(shape.get("scale"), 3, (1, 1, 1), f"{here} <mesh scale>")
        return UrdfVisual(
            link=link,
            origin=origin,
            kind="mesh",
            uri=uri,
            path=resolve_package_uri(uri, urdf_dir, package_dirs),
            scale=tuple(float(s) for s in scale),
            rgba=rgba,
        )
    else:
        raise UrdfError(f"{here}: unsupported geometry <{shape.tag}>")
    if any(d <= 0 for d in dims):
        raise UrdfError(f"{here}: {kind} dimensions must be positive, got {dims}")
    return UrdfVisual(link=link, origin=origin, kind=kind, size=dims, rgba=rgba)
