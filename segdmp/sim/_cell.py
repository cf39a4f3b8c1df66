"""The simulated assembly cell: pybullet world, torque-mode UR5, gripper, F/T sensor, workpieces.

Control structure (facts measured in ``shared/notes/pybullet-cell.md``):

- Physics at ``physics_hz`` (an integer multiple of 125 Hz, default 500 Hz), 50 solver
  iterations, deterministic overlapping pairs, so identical inputs give bit-identical runs.
- The arm is torque-controlled: ``tau = Kp (q_ref - q) + Kd (qd_ref - qd) + g(q)`` every physics
  step, with the gravity term from ``calculateInverseDynamics`` and the default motors off. The
  125 Hz joint targets come from damped-least-squares IK and are ramped linearly over the
  physics steps of a tick, with velocity feed-forward. A position-servo arm chatters in contact.
- A grasp is a JOINT_FIXED constraint TCP -> part (pad-part collisions filtered), made when the
  closing pads reach the part, with the part centred and squeezed flush between the pads. The
  solver holds it stiffly, not rigidly: in a stalled replay pressing the part at tens of newtons
  it tilts and shifts a little in the pads, and a stiff replay of a tight fit can then jam. With
  ``grasp_force_limit_N`` the constraint's force is capped: a compliant grasp that gives under
  load, the paper's cause of orientation failures.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from segdmp._quiet import quiet_c_output
from segdmp.sim import _quat, _robot
from segdmp.sim._sensor import GRAVITY_MPS2, SensorModel, gravity_wrench
from segdmp.sim._workpieces import Box, Workpiece, workpiece

CONTROL_HZ = 125.0
HOME_TCP_M = np.array([0.40, 0.0, 0.30])
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])
"""TCP orientation with the tool pointing down (tool x along base x, pads close along x)."""
_Q_GUESS = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])
KP = np.array([6000.0, 6000.0, 3000.0, 500.0, 500.0, 300.0])
KD = np.array([120.0, 120.0, 60.0, 10.0, 10.0, 6.0])
"""Joint PD gains while teaching: ~4.5 kN/m at the TCP and ~500 N m/rad at the wrist, so the
admittance loop through the arm's own stiffness stays stable in rigid contact."""
KP_EXECUTE = np.array([6000.0, 6000.0, 3000.0, 2000.0, 2000.0, 1000.0])
KD_EXECUTE = np.array([120.0, 120.0, 60.0, 14.0, 14.0, 10.0])
"""Joint PD gains for executing trajectories: the wrist four times stiffer, as a position-
controlled UR5 is; a soft wrist lets a peg landing on the rim tilt and walk into the bore."""
GRIPPER_SPEED_MPS = 0.075
"""Speed of each pad (150 mm/s closing, the 2F-85's maximum)."""
GRIPPER_FORCE_N = 100.0
_MAX_COMPOUND = 16


@dataclasses.dataclass(frozen=True)
class GraspModel:
    """How the gripper holds a part.

    Parameters
    ----------
    force_limit_N : float or None
        None: a stiff grasp (a fixed constraint of unlimited force). A number: the constraint
        gives way above this force, so the part shifts and tilts in the fingers under contact.
    """

    force_limit_N: float | None = None

    def __post_init__(self) -> None:
        if self.force_limit_N is not None and not (self.force_limit_N > 0):
            raise ValueError(
                f"GraspModel.force_limit_N must be > 0 or None, got {self.force_limit_N}"
            )


def _scene_entries(name, fixture_pos, fixture_rot, part_pos, holder_pos) -> list[dict]:
    """Where the workpieces start, as ``metadata["scene"]`` for :func:`segdmp.viz.write_scene_page`.

    URDF paths are relative to ``assets/`` (written by :func:`write_workpiece_urdfs`); poses in
    the base frame, quaternions ``[w, x, y, z]``.
    """

    def entry(kind, position, rotation, graspable=False):
        q = _quat.from_matrix(rotation)
        return {
            "urdf": f"workpieces/{name}_{kind}.urdf",
            "position_m": [float(v) for v in position],
            "quaternion_wxyz": [float(v) for v in q],
            "graspable": graspable,
        }

    scene = [entry("fixture", fixture_pos, fixture_rot)]
    if holder_pos is not None:
        scene.append(entry("holder", holder_pos, np.eye(3)))
    scene.append(entry("part", part_pos, np.eye(3), graspable=True))
    return scene


def _rotation_of(quaternion_xyzw) -> np.ndarray:
    return _quat.to_matrix(_quat.from_xyzw(quaternion_xyzw))


class Cell:
    """One headless pybullet world with the UR5 cell and one task's workpieces.

    Parameters
    ----------
    task : str
        A workpiece / task name (see :data:`segdmp.sim.TASKS`).
    goal_offset_m : (3,)
        Shift of the fixture (the goal) from its nominal place, base frame.
    goal_yaw_rad : float
        Rotation of the fixture about the vertical.
    physics_hz : int
        Physics rate, an integer multiple of 125 Hz.
    sensor : SensorModel
    grasp : GraspModel
    seed : int
        Seeds the sensor noise and bias.
    visuals : bool
        Load the arm's visual meshes (only images need them).
    execution_gains : bool
        Use the stiffer joint gains of trajectory execution instead of the teaching gains.
    """

    def __init__(
        self,
        task: str,
        goal_offset_m=(0.0, 0.0, 0.0),
        goal_yaw_rad: float = 0.0,
        physics_hz: int = 500,
        sensor: SensorModel | None = None,
        grasp: GraspModel | None = None,
        seed: int = 0,
        visuals: bool = False,
        execution_gains: bool = False,
    ) -> None:
        with quiet_c_output():
            import pybullet as p
            from pybullet_utils import bullet_client

        self.piece: Workpiece = workpiece(task)
        offset = np.asarray(goal_offset_m, dtype=np.float64)
        if offset.shape != (3,) or not np.all(np.isfinite(offset)):
            raise ValueError(
                f"goal_offset_m must be 3 finite numbers in metres, got {goal_offset_m!r}"
            )
        if np.max(np.abs(offset)) > 0.2:
            raise ValueError(
                f"goal_offset_m {offset.tolist()} moves the goal more than 0.2 m: metres expected"
            )
        if not math.isfinite(goal_yaw_rad) or abs(goal_yaw_rad) > math.pi:
            raise ValueError(f"goal_yaw_rad must be in [-pi, pi], got {goal_yaw_rad}")
        ratio = physics_hz / CONTROL_HZ
        if ratio != int(ratio) or ratio < 1:
            raise ValueError(f"physics_hz must be an integer multiple of 125 Hz, got {physics_hz}")
        self.substeps = int(ratio)
        self.kp = KP_EXECUTE if execution_gains else KP
        self.kd = KD_EXECUTE if execution_gains else KD
        self.physics_hz = int(physics_hz)
        self.dt_s = 1.0 / CONTROL_HZ
        self.sensor = sensor if sensor is not None else SensorModel()
        self.grasp_model = grasp if grasp is not None else GraspModel()
        self.rng = np.random.default_rng(np.random.SeedSequence([int(seed), 4242]))
        self.bias = np.concatenate(
            [
                self.rng.normal(0.0, self.sensor.bias_force_N, 3),
                self.rng.normal(0.0, self.sensor.bias_torque_Nm, 3),
            ]
        )
        self.goal_offset_m = offset
        self.goal_yaw_rad = float(goal_yaw_rad)

        self.p = p
        with quiet_c_output():
            self.client = bullet_client.BulletClient(connection_mode=p.DIRECT)
        c = self.client
        cid = c._client
        # direct bindings for the per-step calls (BulletClient wraps every call in a partial)
        self._get_joint_states = functools.partial(p.getJointStates, physicsClientId=cid)
        self._set_motors = functools.partial(p.setJointMotorControlArray, physicsClientId=cid)
        self._apply_force = functools.partial(p.applyExternalForce, physicsClientId=cid)
        self._apply_torque = functools.partial(p.applyExternalTorque, physicsClientId=cid)
        self._step_simulation = functools.partial(p.stepSimulation, physicsClientId=cid)
        self._contacts = functools.partial(p.getContactPoints, physicsClientId=cid)
        self._base_pose = functools.partial(p.getBasePositionAndOrientation, physicsClientId=cid)
        c.setTimeStep(1.0 / self.physics_hz)
        c.setGravity(0.0, 0.0, -GRAVITY_MPS2)
        c.setPhysicsEngineParameter(numSolverIterations=50, deterministicOverlappingPairs=1)

        bench_shape = c.createCollisionShape(p.GEOM_BOX, halfExtents=[0.8, 0.8, 0.02])
        bench_visual = c.createVisualShape(
            p.GEOM_BOX, halfExtents=[0.8, 0.8, 0.02], rgbaColor=[0.82, 0.8, 0.76, 1]
        )
        self.bench = c.createMultiBody(0.0, bench_shape, bench_visual, [0.3, 0.0, -0.02])

        with quiet_c_output():
            self.robot = c.loadURDF(
                str(_robot.cell_robot_urdf_path(visuals)),
                useFixedBase=True,
                flags=p.URDF_USE_INERTIA_FROM_FILE,
            )
        joints = {
            c.getJointInfo(self.robot, j)[1].decode(): j for j in range(c.getNumJoints(self.robot))
        }
        links = {
            c.getJointInfo(self.robot, j)[12].decode(): j for j in range(c.getNumJoints(self.robot))
        }
        self.arm_joints = [joints[name] for name in _robot.ARM_JOINTS]
        self.finger_joints = [joints[name] for name in _robot.FINGER_JOINTS]
        self.movable = self.arm_joints + self.finger_joints
        self.ft_joint = joints[_robot.FT_JOINT]
        self.tcp_link = links[_robot.TCP_LINK]
        self.pad_links = [links[name] for name in _robot.PAD_LINKS]
        self.gripper_links = [links["gripper_base"], links["ft300"], *self.pad_links, self.tcp_link]
        for link in range(-1, c.getNumJoints(self.robot)):
            c.changeDynamics(
                self.robot, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0
            )
        for link in self.pad_links:
            c.changeDynamics(self.robot, link, lateralFriction=0.8)
        c.setJointMotorControlArray(
            self.robot, self.arm_joints, p.VELOCITY_CONTROL, forces=[0.0] * 6
        )
        c.enableJointForceTorqueSensor(self.robot, self.ft_joint, True)

        # workpieces
        piece = self.piece
        yaw_rot = _quat.rot_z(self.goal_yaw_rad)
        fixture_pos = np.array([*piece.fixture_xy_m, piece.fixture_top_m]) + offset
        self.fixture_position_m = fixture_pos
        self.fixture_rotation = yaw_rot
        self.fixture = self._make_body(piece.fixture_boxes, 0.0, fixture_pos, yaw_rot)
        self.holder = None
        start = np.array([*piece.start_xy_m, piece.start_z_m])
        if piece.holder_boxes:
            holder_top = piece.start_z_m + piece.seat_depth_m + 0.002
            holder_pos = np.array([*piece.start_xy_m, holder_top])
            self.holder = self._make_body(piece.holder_boxes, 0.0, holder_pos, np.eye(3))
            # the part rests on the holder's rim with its leading end hanging in the hole
            start[2] = holder_top - (piece.seat_depth_m)
        self.part = self._make_body(piece.part_boxes, piece.part_mass_kg, start, np.eye(3))
        self.scene = _scene_entries(
            piece.name, fixture_pos, yaw_rot, start, self.holder and holder_pos
        )
        for body in (self.part, self.fixture, self.bench) + ((self.holder,) if self.holder else ()):
            for link in range(-1, c.getNumJoints(body)):
                c.changeDynamics(body, link, lateralFriction=piece.friction, frictionAnchor=1)

        # robot at home, gripper open
        self.q_home = _robot.solve_ik(HOME_TCP_M, TOOL_DOWN, _Q_GUESS, iterations=50)
        self.reset_arm(self.q_home)
        self.gripper_closed = False
        self.finger_target = _robot.GRIPPER_STROKE_M / 2
        self.finger_setpoint = self.finger_target
        for j in self.finger_joints:
            c.resetJointState(self.robot, j, self.finger_target)
        self._drive_fingers()
        self.grasp_constraint = None
        self.pads_filtered = False
        self.payload_in_sensor_m = None  # COM of a grasped part, sensor frame
        self.pending_grasp = False
        self.collision_pairs_disabled: list[tuple[int, int]] = []
        self._detent_anchor: float | None = None  # depth of the snap fit's sticking spring
        self.time_s = 0.0
        self.tick = 0
        # let the part settle in its holder before anything is recorded
        for _ in range(int(0.3 * CONTROL_HZ)):
            self.step(self.q_home)
        self.time_s = 0.0
        self.tick = 0

    # -- construction ---------------------------------------------------------------------------
    def _make_body(self, boxes: tuple[Box, ...], mass: float, position, rotation) -> int:
        """One body from boxes; pybullet compounds hold at most 16 children, so every further
        16 boxes become a link fixed to the base (one rigid body for contacts and queries)."""
        c, p = self.client, self.p
        chunks = [boxes[i : i + _MAX_COMPOUND] for i in range(0, len(boxes), _MAX_COMPOUND)]
        shapes = []
        for chunk in chunks:
            n = len(chunk)
            halves = [list(b.half_extents_m) for b in chunk]
            frames = [list(b.position_m) for b in chunk]
            orients = [_quat.to_xyzw(b.quaternion_wxyz) for b in chunk]
            collision = c.createCollisionShapeArray(
                [p.GEOM_BOX] * n,
                halfExtents=halves,
                collisionFramePositions=frames,
                collisionFrameOrientations=orients,
            )
            visual = c.createVisualShapeArray(
                [p.GEOM_BOX] * n,
                halfExtents=halves,
                visualFramePositions=frames,
                visualFrameOrientations=orients,
            )
            shapes.append((collision, visual))
        share = mass / len(chunks)
        extra = shapes[1:]
        body = c.createMultiBody(
            baseMass=share,
            baseCollisionShapeIndex=shapes[0][0],
            baseVisualShapeIndex=shapes[0][1],
            basePosition=list(position),
            baseOrientation=_quat.to_xyzw(_quat.from_matrix(rotation)),
            linkMasses=[share] * len(extra),
            linkCollisionShapeIndices=[s[0] for s in extra],
            linkVisualShapeIndices=[s[1] for s in extra],
            linkPositions=[[0, 0, 0]] * len(extra),
            linkOrientations=[[0, 0, 0, 1]] * len(extra),
            linkInertialFramePositions=[[0, 0, 0]] * len(extra),
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(extra),
            linkParentIndices=[0] * len(extra),
            linkJointTypes=[p.JOINT_FIXED] * len(extra),
            linkJointAxis=[[0, 0, 1]] * len(extra),
        )
        for link in range(-1, len(extra)):
            c.changeVisualShape(body, link, rgbaColor=list(chunks[link + 1][-1].rgba))
            if mass > 0:
                c.changeDynamics(body, link, localInertiaDiagonal=[share * 2e-4] * 3)
        return body

    def close(self) -> None:
        """Disconnect the pybullet client."""
        if getattr(self, "client", None) is not None:
            self.client.disconnect()
            self.client = None

    def __enter__(self) -> Cell:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- state ----------------------------------------------------------------------------------
    def reset_arm(self, q_rad) -> None:
        """Put the arm at ``q_rad`` at rest (no dynamics)."""
        for j, value in zip(self.arm_joints, q_rad, strict=True):
            self.client.resetJointState(self.robot, j, float(value), 0.0)
        self.q_ref = np.array(q_rad, dtype=np.float64)
        self.qd_ref = np.zeros(6)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        states = self._get_joint_states(self.robot, self.arm_joints)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def finger_positions(self) -> np.ndarray:
        states = self.client.getJointStates(self.robot, self.finger_joints)
        return np.array([s[0] for s in states])

    def gripper_width_m(self) -> float:
        return float(np.sum(self.finger_positions()))

    def part_pose(self) -> tuple[np.ndarray, np.ndarray]:
        pos, orn = self.client.getBasePositionAndOrientation(self.part)
        return np.array(pos), _rotation_of(orn)

    def part_in_fixture(self) -> tuple[np.ndarray, np.ndarray]:
        """The part frame in the fixture frame (position m, rotation)."""
        pos, rot = self.part_pose()
        return self.fixture_rotation.T @ (
            pos - self.fixture_position_m
        ), self.fixture_rotation.T @ rot

    def goal_part_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the part frame is when fully seated (base frame)."""
        seat = self.fixture_position_m + self.fixture_rotation @ np.array(
            [0.0, 0.0, -self.piece.seat_depth_m]
        )
        return seat, self.fixture_rotation

    def contact_force_N(self, body_a: int, body_b: int) -> float:
        return float(sum(cp[9] for cp in self._contacts(body_a, body_b)))

    def part_contact_force_N(self) -> float:
        """Total normal force between the part and the fixture (or holder, bench)."""
        total = self.contact_force_N(self.part, self.fixture) + self.contact_force_N(
            self.part, self.bench
        )
        if self.holder is not None:
            total += self.contact_force_N(self.part, self.holder)
        return total

    def robot_contact_force_N(self) -> float:
        """Normal force between any robot link and the fixture, holder or bench."""
        total = 0.0
        for body in (self.fixture, self.bench, self.holder):
            if body is not None:
                total += sum(cp[9] for cp in self._contacts(self.robot, body))
        return float(total)

    # -- sensor ---------------------------------------------------------------------------------
    def raw_wrench(self) -> np.ndarray:
        """Wrench of the tool on the sensor, tool frame, torque about the sensor origin, exact."""
        reaction = -np.asarray(self.client.getJointState(self.robot, self.ft_joint)[2])
        force, torque = reaction[:3], reaction[3:]
        # pybullet reports the torque about the gripper body's centre of mass; move it
        com = np.array([0.0, 0.0, 0.5 * _robot.GRIPPER_BODY_SIZE_M[2]])
        return np.concatenate([force, torque + _quat.cross(com, force)])

    def read_wrench(self, rotation_tool: np.ndarray, compensate: bool = True) -> np.ndarray:
        """One 125 Hz sample of the sensor model: noisy, biased, optionally gravity-compensated."""
        wrench = self.raw_wrench() + self.bias
        noise = self.rng.standard_normal(6)
        wrench[:3] += self.sensor.noise_force_N * noise[:3]
        wrench[3:] += self.sensor.noise_torque_Nm * noise[3:]
        if compensate:
            wrench -= gravity_wrench(
                _robot.TOOL_MASS_KG, _robot.TOOL_COM_IN_SENSOR_M, rotation_tool
            )
            if self.payload_in_sensor_m is not None:
                wrench -= gravity_wrench(
                    self.piece.part_mass_kg, self.payload_in_sensor_m, rotation_tool
                )
        return wrench

    # -- gripper --------------------------------------------------------------------------------
    def _drive_fingers(self) -> None:
        # the pads move at the 2F-85's speed: the servo target is rate-limited per tick (a
        # maxJointVelocity would limit the whole multibody in pybullet, arm included)
        step = GRIPPER_SPEED_MPS / CONTROL_HZ
        self.finger_setpoint += float(
            np.clip(self.finger_target - self.finger_setpoint, -step, step)
        )
        self.client.setJointMotorControlArray(
            self.robot,
            self.finger_joints,
            self.p.POSITION_CONTROL,
            targetPositions=[self.finger_setpoint] * 2,
            forces=[GRIPPER_FORCE_N] * 2,
        )

    def part_between_pads(self) -> bool:
        """Is the part's grasp point between the open pads (within the pad area)?"""
        q, _ = self.joint_state()
        tcp, rot, _ = _robot.forward_kinematics(q)
        pos, prot = self.part_pose()
        grasp = pos + prot @ np.asarray(self.piece.grasp_in_part_m)
        local = rot.T @ (grasp - tcp)
        half_width = 0.5 * self.gripper_width_m()
        return bool(
            abs(local[0]) < half_width - 0.5 * self.piece.grasp_width_m + 0.004
            and abs(local[1]) < 0.008
            and abs(local[2]) < 0.008
            and half_width > 0.5 * self.piece.grasp_width_m
        )

    def command_gripper(self, close: bool) -> None:
        """Press the gripper button: close (stopping at a part between the pads) or open."""
        if close == self.gripper_closed:
            return
        self.gripper_closed = close
        c = self.client
        if close:
            if self.part_between_pads():
                for link in self.pad_links:
                    for part_link in range(-1, c.getNumJoints(self.part)):
                        c.setCollisionFilterPair(self.robot, self.part, link, part_link, 0)
                self.pads_filtered = True
                self.finger_target = 0.5 * self.piece.grasp_width_m
                self.pending_grasp = True
            else:
                self.finger_target = 0.0
        else:
            self.finger_target = _robot.GRIPPER_STROKE_M / 2
            self.pending_grasp = False
            if self.grasp_constraint is not None:
                c.removeConstraint(self.grasp_constraint)
                self.grasp_constraint = None
                self.payload_in_sensor_m = None
        self._drive_fingers()

    def _update_grasp(self) -> None:
        c = self.client
        if self.pending_grasp and np.all(
            np.abs(self.finger_positions() - self.finger_target) < 3e-4
        ):
            self.pending_grasp = False
            tcp_state = c.getLinkState(self.robot, self.tcp_link, computeForwardKinematics=1)
            tcp_pos, tcp_orn = tcp_state[4], tcp_state[5]
            part_pos, part_orn = c.getBasePositionAndOrientation(self.part)
            inv_pos, inv_orn = c.invertTransform(tcp_pos, tcp_orn)
            rel_pos, rel_orn = c.multiplyTransforms(inv_pos, inv_orn, part_pos, part_orn)
            rel_pos, rel_orn = self._seat_in_pads(np.asarray(rel_pos), rel_orn)
            self.grasp_constraint = c.createConstraint(
                self.robot,
                self.tcp_link,
                self.part,
                -1,
                self.p.JOINT_FIXED,
                [0, 0, 0],
                parentFramePosition=rel_pos,
                childFramePosition=[0, 0, 0],
                parentFrameOrientation=rel_orn,
                childFrameOrientation=[0, 0, 0, 1],
            )
            limit = self.grasp_model.force_limit_N
            c.changeConstraint(self.grasp_constraint, maxForce=limit if limit is not None else 1e6)
            # payload centre of mass (the part frame origin) in the sensor frame
            self.payload_in_sensor_m = _robot.TCP_IN_SENSOR_M + np.asarray(rel_pos)
        if (
            self.pads_filtered
            and not self.gripper_closed
            and self.gripper_width_m() > self.piece.grasp_width_m + 0.004
        ):
            for link in self.pad_links:
                for part_link in range(-1, c.getNumJoints(self.part)):
                    c.setCollisionFilterPair(self.robot, self.part, link, part_link, 1)
            self.pads_filtered = False

    def _seat_in_pads(self, rel_pos: np.ndarray, rel_orn) -> tuple[list, list]:
        """Where the closing pads put the part: centred between them and squeezed flush
        (upright, faces parallel to the pads). The paper mounts its pegs in square wooden
        blocks "to eliminate variance during gripping"; only the height and the position
        along the pads keep the variance of where the human closed the gripper."""
        flip = TOOL_DOWN  # the part stands up while the tool points down
        measured = flip @ _rotation_of(rel_orn)
        yaw = math.atan2(measured[1, 0], measured[0, 0])
        period = self.piece.grasp_symmetry_rad
        yaw = round(yaw / period) * period
        seated = flip @ _quat.rot_z(yaw)
        centred = np.array([0.0, rel_pos[1], rel_pos[2]])
        return centred.tolist(), _quat.to_xyzw(_quat.from_matrix(seated))

    @property
    def holding(self) -> bool:
        return self.grasp_constraint is not None

    def _near_detent(self) -> bool:
        """Can the snap fit act during this tick? (Checked once per tick: the part moves far
        less than the 5 mm margin in 8 ms; outside, the force is zero and the sticking spring
        is reset, exactly as stepping it would leave it.)"""
        detent = self.piece.detent
        if detent is None:
            return False
        pos, _ = self._base_pose(self.part)
        depth = self.fixture_position_m[2] - pos[2]  # fixtures only turn about the vertical
        if depth > detent.crest_depth_m - detent.width_m - 0.005:
            return True
        self._detent_anchor = None
        return False

    def _apply_detent(self) -> None:
        """The snap fit's force on the part (see :class:`segdmp.sim.Detent`), while the part is
        on the fixture's axis (within the chamfer)."""
        pos, _ = self._base_pose(self.part)
        rel = self.fixture_rotation.T @ (np.asarray(pos) - self.fixture_position_m)
        piece = self.piece
        if math.hypot(rel[0], rel[1]) > 0.5 * piece.clearance_m + piece.chamfer_m:
            self._detent_anchor = None
            return
        force, self._detent_anchor = piece.detent.step(-rel[2], self._detent_anchor)
        if force != 0.0:
            # the fixture axis is the base z axis (fixtures only turn about the vertical)
            self._apply_force(self.part, -1, [0.0, 0.0, force], list(pos), self.p.WORLD_FRAME)

    # -- stepping -------------------------------------------------------------------------------
    def step(
        self,
        q_target,
        external_force_world=None,
        force_point_world=None,
        external_torque_world=None,
    ) -> None:
        """Advance one 125 Hz control tick towards joint target ``q_target``.

        The external wrench (the simulated human's hand) is applied to the TCP link at
        ``force_point_world`` on every physics step of the tick.
        """
        c, p = self.client, self.p
        q_target = np.asarray(q_target, dtype=np.float64)
        q_start = self.q_ref
        qd_ff = (q_target - q_start) * CONTROL_HZ
        states = c.getJointStates(self.robot, self.movable)
        gravity = np.asarray(
            c.calculateInverseDynamics(self.robot, [s[0] for s in states], [0.0] * 8, [0.0] * 8)[:6]
        )
        near_detent = self._near_detent()
        for k in range(1, self.substeps + 1):
            if k > 1:
                states = self._get_joint_states(self.robot, self.arm_joints)
            q = np.array([s[0] for s in states[:6]])
            qd = np.array([s[1] for s in states[:6]])
            q_ref = q_start + (k / self.substeps) * (q_target - q_start)
            tau = self.kp * (q_ref - q) + self.kd * (qd_ff - qd) + gravity
            self._set_motors(self.robot, self.arm_joints, p.TORQUE_CONTROL, forces=tau.tolist())
            if external_force_world is not None:
                self._apply_force(
                    self.robot,
                    self.tcp_link,
                    list(external_force_world),
                    list(force_point_world),
                    p.WORLD_FRAME,
                )
            if external_torque_world is not None:
                self._apply_torque(
                    self.robot, self.tcp_link, list(external_torque_world), p.WORLD_FRAME
                )
            if near_detent:
                self._apply_detent()
            self._step_simulation()
        self.q_ref = q_target
        self.qd_ref = qd_ff
        self._drive_fingers()
        self._update_grasp()
        self.tick += 1
        self.time_s = self.tick * self.dt_s
