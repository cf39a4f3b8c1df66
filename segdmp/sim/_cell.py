"""The simulated assembly cell: pybullet world, torque-mode UR5, gripper, F/T sensor, workpieces.

Control structure:

- Physics at ``physics_hz`` (an integer multiple of 125 Hz, default 500 Hz), 50 solver
  iterations, deterministic overlapping pairs, so identical inputs give bit-identical runs.
- The arm is torque-controlled: ``tau = Kp (q_ref - q) + Kd (qd_ref - qd) + g(q)`` every physics
  step, with the gravity term from ``calculateInverseDynamics`` and the default motors off. The
  125 Hz joint targets are ramped linearly over the physics steps of a tick, with velocity
  feed-forward ``qd_ref = (q_target - q_previous) 125 Hz``. A position-servo arm chatters in
  contact.
- The gripper's state machine is :class:`segdmp.sim._grasp.Gripper`, the snap fits' force
  :class:`segdmp.sim._snap_fit.SnapFit`, the sensor :class:`segdmp.sim._sensor.WristSensor`;
  this class builds the world and steps it.
"""

from __future__ import annotations

import functools

import numpy as np

from segdmp import quaternion
from segdmp._quiet import quiet_c_output
from segdmp.sim import _robot
from segdmp.sim._bullet import _wxyz_of_xyzw, _xyzw_of_wxyz
from segdmp.sim._config import CellConfig
from segdmp.sim._grasp import Gripper
from segdmp.sim._robot import CONTROL_HZ
from segdmp.sim._sensor import GRAVITY_MPS2, WristSensor, gravity_wrench
from segdmp.sim._snap_fit import SnapFit
from segdmp.sim._workpieces import Box, Workpiece, workpiece

__all__ = ["Cell", "CONTROL_HZ", "HOME_TCP_M", "TOOL_DOWN"]

HOME_TCP_M = np.array([0.40, 0.0, 0.30])
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])
"""TCP orientation with the tool pointing down (tool x along base x, pads close along x)."""
_Q_GUESS = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])
_MAX_COMPOUND = 16
_SETTLE_S = 0.3  # the part settles in its holder before anything is recorded


def _scene_entries(name, fixture_pos, fixture_rot, part_pos, holder_pos) -> list[dict]:
    """Where the workpieces start, as ``metadata["scene"]`` for :func:`segdmp.viz.write_scene_page`.

    URDF paths are relative to ``assets/`` (written by :func:`write_workpiece_urdfs`); poses in
    the base frame, quaternions ``[w, x, y, z]``.
    """

    def entry(kind, position, rotation, graspable=False):
        q = quaternion.from_matrix(rotation)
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
    return quaternion.to_matrix(_wxyz_of_xyzw(quaternion_xyzw))


class Cell:
    """One headless pybullet world with the UR5 cell and one task's workpieces.

    Parameters
    ----------
    config : CellConfig or str
        What to build (a task name is short for ``CellConfig(task=name)``).

    Examples
    --------
    >>> from segdmp import sim
    >>> config = sim.CellConfig("usb", goal_offset_m=(0.002, 0.0, 0.0))
    >>> with sim.Cell(config) as cell:  # doctest: +SKIP
    ...     position_m, rotation = cell.part_pose()
    """

    def __init__(self, config: CellConfig | str) -> None:
        if isinstance(config, str):
            config = CellConfig(task=config)
        if not isinstance(config, CellConfig):
            raise TypeError(f"Cell needs a CellConfig or a task name, got {type(config).__name__}")
        with quiet_c_output():
            import pybullet as p
            from pybullet_utils import bullet_client

        self._config = config
        self._piece: Workpiece = workpiece(config.task)
        self._substeps = config.substeps
        self._kp = np.asarray(config.gains.kp_Nm_per_rad)
        self._kd = np.asarray(config.gains.kd_Nms_per_rad)
        self._sensor = WristSensor(config.sensor, config.seed)
        self._sensor_saw_grasp = False
        offset = np.asarray(config.goal_offset_m, dtype=np.float64)

        with quiet_c_output():
            self._client = bullet_client.BulletClient(connection_mode=p.DIRECT)
        c = self._client
        cid = c._client
        # direct bindings for the per-step calls (BulletClient wraps every call in a partial)
        self._get_joint_states = functools.partial(p.getJointStates, physicsClientId=cid)
        self._set_motors = functools.partial(p.setJointMotorControlArray, physicsClientId=cid)
        self._apply_force = functools.partial(p.applyExternalForce, physicsClientId=cid)
        self._apply_torque = functools.partial(p.applyExternalTorque, physicsClientId=cid)
        self._step_simulation = functools.partial(p.stepSimulation, physicsClientId=cid)
        self._contacts = functools.partial(p.getContactPoints, physicsClientId=cid)
        c.setTimeStep(1.0 / config.physics_hz)
        c.setGravity(0.0, 0.0, -GRAVITY_MPS2)
        c.setPhysicsEngineParameter(
            numSolverIterations=50,
            deterministicOverlappingPairs=1,
            contactBreakingThreshold=config.contact_breaking_threshold_m,
        )

        bench_shape = c.createCollisionShape(p.GEOM_BOX, halfExtents=[0.8, 0.8, 0.02])
        bench_visual = c.createVisualShape(
            p.GEOM_BOX, halfExtents=[0.8, 0.8, 0.02], rgbaColor=[0.82, 0.8, 0.76, 1]
        )
        self._bench = c.createMultiBody(0.0, bench_shape, bench_visual, [0.3, 0.0, -0.02])

        with quiet_c_output():
            self._robot = c.loadURDF(
                str(_robot.cell_robot_urdf_path(config.visuals)),
                useFixedBase=True,
                flags=p.URDF_USE_INERTIA_FROM_FILE,
            )
        n_joints = c.getNumJoints(self._robot)
        joints = {c.getJointInfo(self._robot, j)[1].decode(): j for j in range(n_joints)}
        links = {c.getJointInfo(self._robot, j)[12].decode(): j for j in range(n_joints)}
        self._arm_joints = [joints[name] for name in _robot.ARM_JOINTS]
        self._finger_joints = [joints[name] for name in _robot.FINGER_JOINTS]
        self._movable = self._arm_joints + self._finger_joints
        self._ft_joint = joints[_robot.FT_JOINT]
        self._tcp_link = links[_robot.TCP_LINK]
        self._pad_links = [links[name] for name in _robot.PAD_LINKS]
        for link in range(-1, n_joints):
            c.changeDynamics(
                self._robot, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0
            )
        for link in self._pad_links:
            c.changeDynamics(self._robot, link, lateralFriction=0.8)
        c.setJointMotorControlArray(
            self._robot, self._arm_joints, p.VELOCITY_CONTROL, forces=[0.0] * 6
        )
        c.enableJointForceTorqueSensor(self._robot, self._ft_joint, True)

        # workpieces
        piece = self._piece
        yaw_rot = _robot.rot_z(config.goal_yaw_rad)
        fixture_pos = np.array([*piece.fixture_xy_m, piece.fixture_top_m]) + offset
        self._fixture_position_m = fixture_pos
        self._fixture_rotation = yaw_rot
        self._fixture = self._make_body(piece.fixture_boxes, 0.0, fixture_pos, yaw_rot)
        self._holder = None
        holder_pos = None
        start = np.array([*piece.start_xy_m, piece.start_z_m])
        if piece.holder_boxes:
            holder_top = piece.start_z_m + piece.seat_depth_m + 0.002
            holder_pos = np.array([*piece.start_xy_m, holder_top])
            self._holder = self._make_body(piece.holder_boxes, 0.0, holder_pos, np.eye(3))
            # the part rests on the holder's rim with its leading end hanging in the hole
            start[2] = holder_top - (piece.seat_depth_m)
        self._part = self._make_body(piece.part_boxes, piece.part_mass_kg, start, np.eye(3))
        self._scene = _scene_entries(piece.name, fixture_pos, yaw_rot, start, holder_pos)
        bodies = (self._part, self._fixture, self._bench)
        for body in bodies + ((self._holder,) if self._holder is not None else ()):
            for link in range(-1, c.getNumJoints(body)):
                c.changeDynamics(body, link, lateralFriction=piece.friction, frictionAnchor=1)

        # robot at home, gripper open
        self._q_home = _robot.solve_ik(HOME_TCP_M, TOOL_DOWN, _Q_GUESS, iterations=50)
        self.reset_arm(self._q_home)
        self._gripper = Gripper(self, config.grasp)
        self._snap_fit = (
            SnapFit(c, self._part, piece, fixture_pos, yaw_rot) if piece.detent else None
        )
        self._tick = 0
        for _ in range(int(_SETTLE_S * CONTROL_HZ)):
            self.step(self._q_home)
        self.reset_clock()

    # -- construction ---------------------------------------------------------------------------
    def _make_body(self, boxes: tuple[Box, ...], mass: float, position, rotation) -> int:
        """One body from boxes; pybullet compounds hold at most 16 children, so every further
        16 boxes become a link fixed to the base (one rigid body for contacts and queries)."""
        c = self._client
        chunks = [boxes[i : i + _MAX_COMPOUND] for i in range(0, len(boxes), _MAX_COMPOUND)]
        shapes = []
        for chunk in chunks:
            n = len(chunk)
            halves = [list(b.half_extents_m) for b in chunk]
            frames = [list(b.position_m) for b in chunk]
            orients = [_xyzw_of_wxyz(b.quaternion_wxyz) for b in chunk]
            collision = c.createCollisionShapeArray(
                [c.GEOM_BOX] * n,
                halfExtents=halves,
                collisionFramePositions=frames,
                collisionFrameOrientations=orients,
            )
            visual = c.createVisualShapeArray(
                [c.GEOM_BOX] * n,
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
            baseOrientation=_xyzw_of_wxyz(quaternion.from_matrix(rotation)),
            linkMasses=[share] * len(extra),
            linkCollisionShapeIndices=[s[0] for s in extra],
            linkVisualShapeIndices=[s[1] for s in extra],
            linkPositions=[[0, 0, 0]] * len(extra),
            linkOrientations=[[0, 0, 0, 1]] * len(extra),
            linkInertialFramePositions=[[0, 0, 0]] * len(extra),
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(extra),
            linkParentIndices=[0] * len(extra),
            linkJointTypes=[c.JOINT_FIXED] * len(extra),
            linkJointAxis=[[0, 0, 1]] * len(extra),
        )
        for link in range(-1, len(extra)):
            c.changeVisualShape(body, link, rgbaColor=list(chunks[link + 1][-1].rgba))
            if mass > 0:
                c.changeDynamics(body, link, localInertiaDiagonal=[share * 2e-4] * 3)
        return body

    def close(self) -> None:
        """Disconnect the pybullet client."""
        if getattr(self, "_client", None) is not None:
            self._client.disconnect()
            self._client = None

    def __enter__(self) -> Cell:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- what the world is (fixed after construction) -------------------------------------------
    @property
    def config(self) -> CellConfig:
        return self._config

    @property
    def piece(self) -> Workpiece:
        """The task's workpiece: part, fixture and fit."""
        return self._piece

    @property
    def client(self):
        """The pybullet client (a ``BulletClient``), for queries such as images."""
        return self._client

    @property
    def robot(self) -> int:
        return self._robot

    @property
    def part(self) -> int:
        return self._part

    @property
    def fixture(self) -> int:
        return self._fixture

    @property
    def holder(self) -> int | None:
        """The part's start stand, when the task has one."""
        return self._holder

    @property
    def bench(self) -> int:
        return self._bench

    @property
    def arm_joints(self) -> list[int]:
        return list(self._arm_joints)

    @property
    def finger_joints(self) -> list[int]:
        return list(self._finger_joints)

    @property
    def pad_links(self) -> list[int]:
        return list(self._pad_links)

    @property
    def tcp_link(self) -> int:
        return self._tcp_link

    @property
    def fixture_position_m(self) -> np.ndarray:
        """The fixture frame's origin (the goal's entrance), base frame."""
        return self._fixture_position_m.copy()

    @property
    def fixture_rotation(self) -> np.ndarray:
        """The fixture frame's orientation (a turn about the vertical)."""
        return self._fixture_rotation.copy()

    @property
    def goal_offset_m(self) -> np.ndarray:
        return np.asarray(self._config.goal_offset_m, dtype=np.float64)

    @property
    def goal_yaw_rad(self) -> float:
        return self._config.goal_yaw_rad

    @property
    def physics_hz(self) -> int:
        return self._config.physics_hz

    @property
    def q_home(self) -> np.ndarray:
        """Joint angles of the home pose (tool pointing down above the bench), rad."""
        return self._q_home.copy()

    @property
    def scene(self) -> list[dict]:
        """Where the workpieces started, as stored in ``metadata["scene"]``."""
        return [dict(entry) for entry in self._scene]

    # -- state ----------------------------------------------------------------------------------
    @property
    def tick(self) -> int:
        """Control ticks since the clock was last reset."""
        return self._tick

    @property
    def time_s(self) -> float:
        """The cell's clock: ``tick / 125 Hz``."""
        return self._tick * (1.0 / CONTROL_HZ)

    def reset_clock(self) -> None:
        """Start the clock at zero (an episode starts)."""
        self._tick = 0

    def reset_arm(self, q_rad) -> None:
        """Put the arm at ``q_rad`` at rest (no dynamics); it becomes the joint reference."""
        for j, value in zip(self._arm_joints, q_rad, strict=True):
            self._client.resetJointState(self._robot, j, float(value), 0.0)
        self._q_ref = np.array(q_rad, dtype=np.float64)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Arm joint angles (rad) and velocities (rad/s)."""
        states = self._get_joint_states(self._robot, self._arm_joints)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def part_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The part frame's position (m) and rotation, base frame."""
        pos, orn = self._client.getBasePositionAndOrientation(self._part)
        return np.array(pos), _rotation_of(orn)

    def part_in_fixture(self) -> tuple[np.ndarray, np.ndarray]:
        """The part frame in the fixture frame (position m, rotation)."""
        pos, rot = self.part_pose()
        return self._fixture_rotation.T @ (
            pos - self._fixture_position_m
        ), self._fixture_rotation.T @ rot

    def contact_force_N(self, body_a: int, body_b: int) -> float:
        """Total normal contact force between two bodies after the last physics step."""
        return float(sum(cp[9] for cp in self._contacts(body_a, body_b)))

    def robot_contact_force_N(self) -> float:
        """Normal force between any robot link and the fixture, holder or bench."""
        total = 0.0
        for body in (self._fixture, self._bench, self._holder):
            if body is not None:
                total += sum(cp[9] for cp in self._contacts(self._robot, body))
        return float(total)

    # -- gripper --------------------------------------------------------------------------------
    @property
    def gripper_closed(self) -> bool:
        """The gripper button: True after close was pressed."""
        return self._gripper.closed

    @property
    def holding(self) -> bool:
        """Is the part held?"""
        return self._gripper.holding

    def gripper_width_m(self) -> float:
        return self._gripper.width_m()

    def command_gripper(self, close: bool) -> None:
        """Press the gripper button: close (stopping at a part between the pads) or open."""
        self._gripper.command(close)

    # -- sensor ---------------------------------------------------------------------------------
    def raw_wrench(self) -> np.ndarray:
        """Wrench of the tool on the sensor, tool frame, torque about the sensor origin, exact."""
        reaction = -np.asarray(self._client.getJointState(self._robot, self._ft_joint)[2])
        force, torque = reaction[:3], reaction[3:]
        # pybullet reports the torque about the gripper body's centre of mass; move it
        com = np.array([0.0, 0.0, 0.5 * _robot.GRIPPER_BODY_SIZE_M[2]])
        return np.concatenate([force, torque + _robot.cross(com, force)])

    def read_wrench(self, rotation_tool: np.ndarray, compensate: bool = True) -> np.ndarray:
        """One 125 Hz sample of the sensor model: noisy, biased, optionally gravity-compensated.

        ``rotation_tool`` is the tool's orientation (for the weight's direction in the tool
        frame); returns ``[Fx, Fy, Fz, Tx, Ty, Tz]`` (N, N m), tool frame.
        """
        holding = self._gripper.holding
        if holding and not self._sensor_saw_grasp:
            self._sensor.grasped(self.time_s)
        self._sensor_saw_grasp = holding
        wrench = self._sensor.sample(self.raw_wrench(), self.time_s, rotation_tool)
        if compensate:
            wrench -= gravity_wrench(
                _robot.TOOL_MASS_KG, _robot.TOOL_COM_IN_SENSOR_M, rotation_tool
            )
            payload = self._gripper.payload_in_sensor_m
            if payload is not None:
                mass_kg, com_m = self._sensor.assumed_payload(self._piece.part_mass_kg, payload)
                wrench -= gravity_wrench(mass_kg, com_m, rotation_tool)
        return wrench

    def sensor_draws(self) -> dict | None:
        """What the sensor's disturbances drew so far (:meth:`WristSensor.draws`), or None."""
        return self._sensor.draws()

    # -- stepping -------------------------------------------------------------------------------
    def step(
        self,
        q_target,
        external_force_world=None,
        force_point_world=None,
        external_torque_world=None,
    ) -> None:
        """Advance one 125 Hz control tick towards joint target ``q_target`` (rad).

        The external wrench (a hand on the tool) is applied to the TCP link at
        ``force_point_world`` (base frame, N and N m) on every physics step of the tick.
        """
        c = self._client
        q_target = np.asarray(q_target, dtype=np.float64)
        q_start = self._q_ref
        qd_ff = (q_target - q_start) * CONTROL_HZ
        states = c.getJointStates(self._robot, self._movable)
        gravity = np.asarray(
            c.calculateInverseDynamics(self._robot, [s[0] for s in states], [0.0] * 8, [0.0] * 8)[
                :6
            ]
        )
        snap_fit = self._snap_fit if self._snap_fit and self._snap_fit.within_reach() else None
        torque_control = c.TORQUE_CONTROL
        world = c.WORLD_FRAME
        for k in range(1, self._substeps + 1):
            if k > 1:
                states = self._get_joint_states(self._robot, self._arm_joints)
            q = np.array([s[0] for s in states[:6]])
            qd = np.array([s[1] for s in states[:6]])
            q_ref = q_start + (k / self._substeps) * (q_target - q_start)
            tau = self._kp * (q_ref - q) + self._kd * (qd_ff - qd) + gravity
            self._set_motors(self._robot, self._arm_joints, torque_control, forces=tau.tolist())
            if external_force_world is not None:
                self._apply_force(
                    self._robot,
                    self._tcp_link,
                    list(external_force_world),
                    list(force_point_world),
                    world,
                )
            if external_torque_world is not None:
                self._apply_torque(self._robot, self._tcp_link, list(external_torque_world), world)
            if snap_fit is not None:
                snap_fit.apply()
            self._step_simulation()
        self._q_ref = q_target
        self._gripper.drive()
        self._gripper.update()
        self._tick += 1
