"""The UR5 with a Robotiq FT 300 wrist sensor and a 2F-85-sized box gripper, as one URDF.

The arm comes from ``example-robot-data`` (its ``ur5_robot.urdf`` and meshes); the package is
found through its installed metadata, never a fixed path. Two corrections are applied:

- The shipped wrist links carry inertias of ~0.11-0.22 kg m^2, far too large for 1.2 kg links
  about 6 cm in radius (a known slip of the classic ``ur_description``). They are replaced by
  solid-cylinder values (r = 0.06 m, h = 0.12 m for wrists 1 and 2; r = 0.045 m, h = 0.03 m
  for wrist 3), the model newer ``ur_description`` releases use.
- Each wrist link gets 0.02 kg m^2 more inertia: the reflected rotor inertia of the wrist drives,
  which pybullet (no armature) can only carry as link inertia (added on all three axes so the
  tensor stays physical).
- The massless frames (``ee_link``, ``tool0``, ``base``) get 1 g, because pybullet would give a
  link without mass 1 kg or treat it as static.

Below the flange (``tool0``) the tool chain is added (:mod:`segdmp._tool`, the Robotiq data
sheets):

================ ============================================== =========
link             geometry                                        mass, kg
================ ============================================== =========
``ft300``        cylinder 75 mm x 37.5 mm (FT 300)               0.300
``gripper_base`` box 85 x 65 x 100 mm (2F-85 body)               0.825
``finger_left``  pad box 10 x 22 x 38 mm, prismatic 0-42.5 mm    0.050
``finger_right`` same, mirrored                                  0.050
``tcp``          frame between the pads, 162.5 mm below tool0    0.001
================ ============================================== =========

The F/T sensor is the fixed joint ``ft_sensor_joint`` between ``ft300`` and ``gripper_base``;
everything below it (0.926 kg) is the "tool" whose weight the sensor reads at rest.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from segdmp import quaternion
from segdmp._atomic import atomic_write_text
from segdmp._tool import (
    FINGER_MASS_KG,
    FT300_DIAMETER_M,
    FT300_MASS_KG,
    FT300_THICKNESS_M,
    GRIPPER_BODY_MASS_KG,
    GRIPPER_BODY_SIZE_M,
    GRIPPER_STROKE_M,
    PAD_SIZE_M,
    TCP_IN_GRIPPER_M,
)
from segdmp.urdf import KinematicChain, parse_urdf

CONTROL_HZ = 125.0
"""The arm's control rate: the UR5's RTDE rate, which the paper records at."""

ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
FINGER_JOINTS = ("finger_left_joint", "finger_right_joint")
FT_JOINT = "ft_sensor_joint"
TCP_LINK = "tcp"
PAD_LINKS = ("finger_left", "finger_right")

TCP_FRAME_MASS_KG = 0.001
TOOL_MASS_KG = GRIPPER_BODY_MASS_KG + 2 * FINGER_MASS_KG + TCP_FRAME_MASS_KG
TOOL_COM_IN_SENSOR_M = np.array(
    [
        0.0,
        0.0,
        (
            GRIPPER_BODY_MASS_KG * 0.5 * GRIPPER_BODY_SIZE_M[2]
            + 2 * FINGER_MASS_KG * (GRIPPER_BODY_SIZE_M[2] + 0.5 * PAD_SIZE_M[2])
            + TCP_FRAME_MASS_KG * TCP_IN_GRIPPER_M
        )
        / TOOL_MASS_KG,
    ]
)
"""Centre of mass of the tool below the sensor, in the sensor frame (the tool0 axes), m."""
TCP_IN_SENSOR_M = np.array([0.0, 0.0, TCP_IN_GRIPPER_M])
TCP_IN_FLANGE_M = np.array([0.0, 0.0, FT300_THICKNESS_M + TCP_IN_GRIPPER_M])

_WRIST_CYLINDERS = {  # link: (radius_m, height_m) of the solid cylinder the inertia is taken from
    "wrist_1_link": (0.06, 0.12),
    "wrist_2_link": (0.06, 0.12),
    "wrist_3_link": (0.045, 0.03),
}


WRIST_ARMATURE_KG_M2 = 0.02
"""Rotor inertia seen through the wrist gearboxes (pybullet has no armature: it is added to the
link inertia about the joint axis). It is what keeps a torque-mode wrist stable at 500 Hz."""


def example_robot_data_dir() -> Path:
    """The ``share/example-robot-data`` folder of the installed ``example-robot-data`` wheel."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as err:
        raise RuntimeError(
            "the UR5 model comes from the 'example-robot-data' package, which is not installed "
            "(pip install example-robot-data)"
        ) from err
    for file in dist.files or ():
        parts = Path(str(file)).parts
        if "example-robot-data" in parts and parts[-1] == "ur5_robot.urdf":
            urdf = Path(str(dist.locate_file(file)))
            return urdf.parents[3]
    raise RuntimeError("example-robot-data is installed but ships no ur5_robot.urdf")


def _box_inertia(mass: float, size) -> dict[str, float]:
    x, y, z = size
    return {
        "ixx": mass * (y * y + z * z) / 12,
        "iyy": mass * (x * x + z * z) / 12,
        "izz": mass * (x * x + y * y) / 12,
    }


def _inertial(link: ET.Element, mass: float, inertia: dict[str, float], xyz="0 0 0") -> None:
    for old in link.findall("inertial"):
        link.remove(old)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=xyz, rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=f"{mass:.6g}")
    ET.SubElement(
        inertial,
        "inertia",
        ixx=f"{inertia['ixx']:.6g}",
        ixy="0",
        ixz="0",
        iyy=f"{inertia['iyy']:.6g}",
        iyz="0",
        izz=f"{inertia['izz']:.6g}",
    )


def _box_link(
    robot: ET.Element, name: str, mass: float, size, xyz: str, rgba: str, collision: bool = True
) -> None:
    link = ET.SubElement(robot, "link", name=name)
    _inertial(link, mass, _box_inertia(mass, size), xyz)
    for tag in ("visual", "collision") if collision else ("visual",):
        element = ET.SubElement(link, tag)
        ET.SubElement(element, "origin", xyz=xyz, rpy="0 0 0")
        geometry = ET.SubElement(element, "geometry")
        ET.SubElement(geometry, "box", size=" ".join(f"{s:.6g}" for s in size))
        if tag == "visual":
            material = ET.SubElement(element, "material", name=f"{name}_colour")
            ET.SubElement(material, "color", rgba=rgba)


def _joint(robot, name, kind, parent, child, xyz="0 0 0", axis=None, limit=None) -> None:
    joint = ET.SubElement(robot, "joint", name=name, type=kind)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    ET.SubElement(joint, "origin", xyz=xyz, rpy="0 0 0")
    if axis is not None:
        ET.SubElement(joint, "axis", xyz=axis)
    if limit is not None:
        ET.SubElement(joint, "limit", **limit)


def cell_robot_urdf_text(visuals: bool = True) -> str:
    """The URDF of UR5 + FT 300 + box gripper, with absolute mesh paths.

    ``visuals=False`` drops the arm's visual meshes (.dae): the physics does not need them and
    parsing them is most of the 1 s load time; :func:`segdmp.sim.render_still` keeps them.
    """
    share = example_robot_data_dir()
    source = share / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"
    text = source.read_text(encoding="utf-8").replace(
        "package://example-robot-data/", f"{share.as_posix()}/"
    )
    robot = ET.fromstring(text)
    for link in robot.findall("link"):
        if not visuals:
            for visual in link.findall("visual"):
                link.remove(visual)
        name = link.get("name")
        if name in _WRIST_CYLINDERS:
            radius, height = _WRIST_CYLINDERS[name]
            mass = float(link.find("inertial/mass").get("value"))
            side = mass * (3 * radius**2 + height**2) / 12
            axial = 0.5 * mass * radius**2
            inertia = {"ixx": side, "iyy": axial, "izz": side}
            # reflected rotor inertia of the harmonic drive, lumped isotropically so the
            # tensor stays physical (an axis-only addition breaks the triangle inequality)
            inertia = {axis: value + WRIST_ARMATURE_KG_M2 for axis, value in inertia.items()}
            _inertial(link, mass, inertia)
        elif name in ("ee_link", "tool0", "base"):
            _inertial(link, 1e-3, {"ixx": 1e-7, "iyy": 1e-7, "izz": 1e-7})

    ft_size = (FT300_DIAMETER_M, FT300_DIAMETER_M, FT300_THICKNESS_M)
    _box_link(robot, "ft300", FT300_MASS_KG, ft_size, f"0 0 {ft_size[2] / 2}", "0.2 0.2 0.2 1")
    _joint(robot, "tool0_ft300_joint", "fixed", "tool0", "ft300")
    body = GRIPPER_BODY_SIZE_M
    _box_link(
        robot, "gripper_base", GRIPPER_BODY_MASS_KG, body, f"0 0 {body[2] / 2}", "0.15 0.15 0.15 1"
    )
    _joint(robot, FT_JOINT, "fixed", "ft300", "gripper_base", xyz=f"0 0 {FT300_THICKNESS_M}")
    pad = PAD_SIZE_M
    half_stroke = GRIPPER_STROKE_M / 2
    pad_z = body[2] + pad[2] / 2
    for name, sign in (("finger_left", 1.0), ("finger_right", -1.0)):
        _box_link(
            robot,
            name,
            FINGER_MASS_KG,
            pad,
            f"{sign * pad[0] / 2} 0 {pad_z}",
            "0.55 0.55 0.6 1",
        )
        _joint(
            robot,
            f"{name}_joint",
            "prismatic",
            "gripper_base",
            name,
            axis=f"{sign} 0 0",
            limit={"lower": "0", "upper": f"{half_stroke}", "effort": "235", "velocity": "0.075"},
        )
    _box_link(
        robot,
        TCP_LINK,
        TCP_FRAME_MASS_KG,
        (0.002, 0.002, 0.002),
        "0 0 0",
        "1 0.3 0.1 1",
        collision=False,
    )
    _joint(robot, "tcp_joint", "fixed", "gripper_base", TCP_LINK, xyz=f"0 0 {TCP_IN_GRIPPER_M}")
    return ET.tostring(robot, encoding="unicode")


@functools.lru_cache(maxsize=2)
def cell_robot_urdf_path(visuals: bool = True) -> Path:
    """Write :func:`cell_robot_urdf_text` once per process to a temporary folder."""
    text = cell_robot_urdf_text(visuals)
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    name = "ur5_ft300_gripper.urdf" if visuals else "ur5_ft300_gripper_physics.urdf"
    path = Path(tempfile.gettempdir()) / f"segdmp-sim-{digest}" / name
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        atomic_write_text(path, text)
    return path


# -- kinematics (segdmp.urdf; tests/test_sim.py checks it against pybullet) ------------------


@functools.lru_cache(maxsize=1)
def _arm_chain() -> KinematicChain:
    model = parse_urdf(cell_robot_urdf_text(visuals=False), source="the cell's UR5")
    chain = model.chain(TCP_LINK)
    if chain.joint_names != ARM_JOINTS:
        raise RuntimeError(f"the UR5 chain should be {ARM_JOINTS}, got {chain.joint_names}")
    return chain


def cross(a, b) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross is slow for single vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def rot_z(angle_rad: float) -> np.ndarray:
    """Rotation matrix about z."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def forward_kinematics(q_rad) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """TCP pose and geometric Jacobian of the arm.

    Returns
    -------
    position_m : (3,) TCP position in the base frame
    rotation : (3, 3) TCP orientation (columns: tool axes in the base frame)
    jacobian : (6, 6) ``[v; w] = J qdot``, base frame, linear rows first
    """
    return _arm_chain().forward_kinematics(q_rad)


def solve_ik(
    position_m,
    rotation,
    q_start_rad,
    iterations: int = 3,
    damping: float = 1e-3,
    tolerance_m: float = 1e-7,
) -> np.ndarray:
    """Damped-least-squares IK: ``dq = J^T (J J^T + lambda^2 I)^-1 e`` from ``q_start_rad``.

    A few iterations from the previous tick's solution converge to sub-micrometre error for
    the smooth targets of a 125 Hz controller.
    """
    q = np.array(q_start_rad, dtype=np.float64)
    target_p = np.asarray(position_m, dtype=np.float64)
    target_r = np.asarray(rotation, dtype=np.float64)
    eye = np.eye(6) * damping**2
    for _ in range(iterations):
        p, r, jac = forward_kinematics(q)
        error = np.empty(6)
        error[:3] = target_p - p
        error[3:] = quaternion.log(quaternion.from_matrix(target_r @ r.T))
        if np.max(np.abs(error)) < tolerance_m:
            break
        q += jac.T @ np.linalg.solve(jac @ jac.T + eye, error)
    return q


def solve_ik_from_state(
    position_m,
    rotation,
    q_start_rad,
    q_now_rad,
    p_now_m,
    r_now,
    jacobian_now,
    damping: float = 1e-3,
) -> np.ndarray:
    """One damped-least-squares step from ``q_start_rad`` using the kinematics already computed
    at the measured state ``q_now_rad`` (its pose and Jacobian), so a control tick needs one
    forward-kinematics evaluation instead of two.

    The pose at ``q_start`` is predicted to first order, ``x(q_start) ~ x(q_now) + J (q_start
    - q_now)``; the two differ by the tracking error (~1e-4 rad), so the prediction error is
    ~1e-8 m and is corrected on the next tick, never accumulated.
    """
    q_start = np.asarray(q_start_rad, dtype=np.float64)
    error = np.empty(6)
    error[:3] = np.asarray(position_m) - p_now_m
    error[3:] = quaternion.log(quaternion.from_matrix(np.asarray(rotation) @ r_now.T))
    error -= jacobian_now @ (q_start - np.asarray(q_now_rad))
    jac = jacobian_now
    return q_start + jac.T @ np.linalg.solve(jac @ jac.T + np.eye(6) * damping**2, error)
