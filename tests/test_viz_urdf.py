"""The URDF reader and its forward kinematics (segdmp.urdf), checked against pybullet."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp.urdf import rpy_to_matrix
from segdmp.viz import UrdfError, read_urdf, ur5_urdf_path

UR5_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)


@pytest.fixture(scope="module")
def ur5():
    return read_urdf(ur5_urdf_path())


@pytest.fixture(scope="module")
def bullet_ur5():
    import pybullet as p

    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(ur5_urdf_path()), useFixedBase=True, physicsClientId=client)
        joints, links = {}, {}
        for i in range(p.getNumJoints(body, physicsClientId=client)):
            info = p.getJointInfo(body, i, physicsClientId=client)
            joints[info[1].decode()] = i
            links[info[12].decode()] = i
        yield p, client, body, joints, links
    finally:
        p.disconnect(client)


def _quat_xyzw_to_matrix(q):
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_ur5_structure(ur5):
    assert ur5.actuated_joints == UR5_JOINTS
    assert ur5.root == "world"
    assert len(ur5.links) == 11 and len(ur5.joints) == 10
    meshes = [v for v in ur5.visuals if v.kind == "mesh"]
    assert len(meshes) == 7
    assert all(v.path is not None and v.path.is_file() for v in meshes), "package:// unresolved"


def test_ur5_forward_kinematics_matches_pybullet(ur5, bullet_ur5):
    p, client, body, joints, links = bullet_ur5
    rng = np.random.default_rng(4)
    q = rng.uniform(-np.pi, np.pi, size=(25, 6))
    poses = ur5.forward_kinematics(q)  # batched
    worst_m, worst_rot = 0.0, 0.0
    for k in range(q.shape[0]):
        for name, value in zip(UR5_JOINTS, q[k], strict=True):
            p.resetJointState(body, joints[name], value, physicsClientId=client)
        for link, index in links.items():
            state = p.getLinkState(
                body, index, computeForwardKinematics=True, physicsClientId=client
            )
            position, rotation = np.array(state[4]), _quat_xyzw_to_matrix(state[5])
            worst_m = max(worst_m, np.max(np.abs(poses[link][k, :3, 3] - position)))
            worst_rot = max(worst_rot, np.max(np.abs(poses[link][k, :3, :3] - rotation)))
    assert worst_m < 1e-6, f"position differs from pybullet by {worst_m:.2e} m"
    assert worst_rot < 1e-6, f"rotation differs from pybullet by {worst_rot:.2e}"


@settings(deadline=None, max_examples=25)
@given(st.lists(st.floats(-2 * np.pi, 2 * np.pi), min_size=6, max_size=6))
def test_forward_kinematics_properties(q):
    model = read_urdf(ur5_urdf_path())
    poses = model.forward_kinematics(np.array(q))
    for transform in poses.values():
        rotation = transform[:3, :3]
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) == pytest.approx(1.0, abs=1e-12)
    # A full turn of any joint changes nothing; the first joint leaves the shoulder height alone.
    turned = model.forward_kinematics(np.array(q) + 2 * np.pi)
    for link in poses:
        np.testing.assert_allclose(turned[link], poses[link], atol=1e-9)
    assert poses["tool0"][2, 3] == pytest.approx(
        model.forward_kinematics(np.r_[0.0, q[1:]])["tool0"][2, 3], abs=1e-12
    )


SMALL_URDF = """<?xml version="1.0"?>
<robot name="test_rig">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.1 0.1"/></geometry>
      <material name="red"/></visual>
  </link>
  <link name="arm">
    <visual><origin xyz="0 0 0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.02" length="0.2"/></geometry>
      <material name="inline"><color rgba="0 0 1 0.5"/></material></visual>
  </link>
  <link name="slider"><visual><geometry><sphere radius="0.01"/></geometry></visual></link>
  <link name="twin"><visual><geometry><mesh filename="part.stl" scale="0.001 0.001 0.001"/>
    </geometry></visual></link>
  <joint name="hinge" type="continuous">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 2"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="arm"/><child link="slider"/>
    <origin xyz="0.3 0 0" rpy="0 0 1.5707963267948966"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="1" velocity="1"/>
  </joint>
  <joint name="twin_slide" type="prismatic">
    <parent link="arm"/><child link="twin"/><axis xyz="0 1 0"/>
    <mimic joint="slide" multiplier="-2" offset="0.01"/>
  </joint>
</robot>
"""


def test_small_urdf_geometry_and_kinematics(tmp_path):
    path = tmp_path / "rig.urdf"
    path.write_text(SMALL_URDF)
    (tmp_path / "part.stl").write_text("solid x\nendsolid x\n")
    model = read_urdf(path)
    assert model.root == "base"
    assert model.actuated_joints == ("hinge", "slide")
    kinds = {v.link: v for v in model.visuals}
    assert kinds["base"].kind == "box" and kinds["base"].size == (0.2, 0.1, 0.1)
    assert kinds["base"].rgba == (1.0, 0.0, 0.0, 1.0)
    assert kinds["arm"].kind == "cylinder" and kinds["arm"].size == (0.02, 0.2)
    assert kinds["arm"].rgba == (0.0, 0.0, 1.0, 0.5)
    assert kinds["slider"].kind == "sphere"
    assert kinds["twin"].path == tmp_path / "part.stl" and kinds["twin"].scale == (1e-3,) * 3
    np.testing.assert_allclose(model.joint("hinge").axis, [0, 0, 1])  # normalised

    poses = model.forward_kinematics(np.array([np.pi / 2, 0.05]))
    # hinge turns the arm 90 deg about z: the slider origin (0.3, 0, 0) goes to (0, 0.3, 0.1);
    # the slide axis (slider x) points along base -x after both rotations.
    np.testing.assert_allclose(poses["slider"][:3, 3], [-0.05, 0.3, 0.1], atol=1e-12)
    np.testing.assert_allclose(poses["slider"][:3, :3], rpy_to_matrix([0, 0, np.pi]), atol=1e-12)
    # the mimic joint moves by -2 * 0.05 + 0.01 = -0.09 along arm y = base -x
    np.testing.assert_allclose(poses["twin"][:3, 3], [0.09, 0.0, 0.1], atol=1e-12)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            ('<joint name="hinge" type="continuous">', '<joint name="hinge" type="hinged">'),
            "unknown joint type 'hinged'",
        ),
        (('<child link="slider"/>', '<child link="nowhere"/>'), "undefined link 'nowhere'"),
        (('<axis xyz="0 0 2"/>', '<axis xyz="0 0 0"/>'), "joint 'hinge': the axis is zero"),
        (('<origin xyz="0 0 0.1"/><axis', '<origin xyz="0 zero 0.1"/><axis'), "not numbers"),
        (('<box size="0.2 0.1 0.1"/>', '<box size="0.2 0.1"/>'), "expected 3 finite numbers"),
        (('<box size="0.2 0.1 0.1"/>', '<box size="0.2 -0.1 0.1"/>'), "must be positive"),
        (('<child link="twin"/>', '<child link="slider"/>'), "more than one parent"),
        (('<child link="twin"/>', '<child link="base"/>'), "do not form a tree"),
        (('<mimic joint="slide"', '<mimic joint="slid"'), "mimics unknown 'slid'"),
    ],
)
def test_malformed_urdfs_are_refused_with_the_element_named(tmp_path, change, message):
    path = tmp_path / "bad.urdf"
    path.write_text(SMALL_URDF.replace(*change))
    with pytest.raises(UrdfError, match="bad.urdf") as info:
        model = read_urdf(path)
        model.forward_kinematics(np.zeros(len(model.actuated_joints)))
    assert message in str(info.value)


def test_unreadable_inputs(tmp_path):
    with pytest.raises(UrdfError, match="no such URDF file"):
        read_urdf(tmp_path / "missing.urdf")
    path = tmp_path / "broken.urdf"
    path.write_text("<robot><link name='a'>")
    with pytest.raises(UrdfError, match="not valid XML"):
        read_urdf(path)
    path.write_text(SMALL_URDF)
    model = read_urdf(path)
    with pytest.raises(UrdfError, match="2 columns"):
        model.forward_kinematics(np.zeros(3))
    with pytest.raises(UrdfError, match="NaN"):
        model.forward_kinematics(np.array([np.nan, 0.0]))
