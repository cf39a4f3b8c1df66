"""The gripper's state machine: rate-limited pads, when a closing gripper holds the part, and how.

A grasp is a JOINT_FIXED constraint TCP -> part (pad-part collisions filtered), made when the
closing pads reach the part, with the part centred and squeezed flush between the pads. The
solver holds it stiffly, not rigidly: pressing the part at tens of newtons tilts and shifts it a
little in the pads, and a stiff replay of a tight fit can then jam. With
:attr:`GraspModel.force_limit_N` the constraint's force is capped: a compliant grasp that gives
under load. With :attr:`GraspModel.tilt_rad` the part sits turned in the pads about the axis
between them, the one way two flat pads let a part pivot: the tilt a compliant grasp leaves
after pickup, which the paper names as the cause of its orientation failures.

The pads move at the 2F-85's speed (150 mm/s closing, 75 mm/s each): the servo target is
rate-limited per control tick (a ``maxJointVelocity`` would limit the whole multibody in
pybullet, arm included).
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from segdmp import quaternion
from segdmp.sim import _robot
from segdmp.sim._bullet import _wxyz_of_xyzw, _xyzw_of_wxyz

if TYPE_CHECKING:
    from segdmp.sim._cell import Cell

__all__ = ["GraspModel", "Gripper", "GRIPPER_SPEED_MPS", "GRIPPER_FORCE_N"]

GRIPPER_SPEED_MPS = 0.075
"""Speed of each pad (150 mm/s closing, the 2F-85's maximum)."""
GRIPPER_FORCE_N = 100.0
MAX_GRASP_FORCE_LIMIT_N = 1e5
MAX_GRASP_TILT_RAD = math.radians(10.0)
_UNLIMITED_N = 1e6  # what "no limit" means to the constraint solver
_TOOL_DOWN = np.diag([1.0, -1.0, -1.0])  # the part stands up while the tool points down


@dataclasses.dataclass(frozen=True)
class GraspModel:
    """How the gripper holds a part.

    Parameters
    ----------
    force_limit_N : float or None
        None: a stiff grasp (a fixed constraint of unlimited force). A number in (0, 1e5] N:
        the constraint gives way above this force, so the part shifts and tilts in the fingers
        under contact.
    tilt_rad : float
        The part's turn in the pads about the axis between them (the tool's x axis, through
        the pads' centre), rad, at most 10 degrees either way; 0 (default): upright.
    """

    force_limit_N: float | None = None
    tilt_rad: float = 0.0

    def to_dict(self) -> dict:
        """JSON-ready; ``tilt_rad`` only when set (a recording without a tilt stores what it
        stored before the field existed)."""
        out = {"force_limit_N": self.force_limit_N}
        if self.tilt_rad != 0.0:
            out["tilt_rad"] = self.tilt_rad
        return out

    def __post_init__(self) -> None:
        tilt = self.tilt_rad
        if (
            isinstance(tilt, bool)
            or not isinstance(tilt, (int, float, np.floating, np.integer))
            or not math.isfinite(tilt)
            or abs(tilt) > MAX_GRASP_TILT_RAD
        ):
            raise ValueError(
                f"GraspModel.tilt_rad = {tilt!r}: must be a number of at most "
                f"{MAX_GRASP_TILT_RAD:.4f} rad (10 degrees) either way"
            )
        value = self.force_limit_N
        if value is None:
            return
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float, np.floating, np.integer))
            or not math.isfinite(value)
            or not 0.0 < value <= MAX_GRASP_FORCE_LIMIT_N
        ):
            raise ValueError(
                f"GraspModel.force_limit_N = {value!r}: must be None (a stiff grasp) or a force "
                f"in (0, {MAX_GRASP_FORCE_LIMIT_N:g}] N"
            )


def _rotation_of(quaternion_xyzw) -> np.ndarray:
    return quaternion.to_matrix(_wxyz_of_xyzw(quaternion_xyzw))


class Gripper:
    """The pads and the grasp of one :class:`~segdmp.sim.Cell` (created by the cell).

    The button (:meth:`command`) closes or opens the pads; every control tick :meth:`drive`
    moves the pads' servo target and :meth:`update` makes the grasp once the closing pads have
    reached a part that was between them, and unfilters the pads once they have let go.
    """

    def __init__(self, cell: Cell, model: GraspModel) -> None:
        self._cell = cell
        self.model = model
        self._closed = False
        self._finger_target = _robot.GRIPPER_STROKE_M / 2
        self._finger_setpoint = self._finger_target
        self._constraint: int | None = None
        self._pads_filtered = False
        self._pending_grasp = False
        self._payload_in_sensor_m: np.ndarray | None = None
        for joint in cell.finger_joints:
            cell.client.resetJointState(cell.robot, joint, self._finger_target)
        self.drive()

    # -- state ----------------------------------------------------------------------------------
    @property
    def closed(self) -> bool:
        """The button: True once close was pressed (whether or not a part is held)."""
        return self._closed

    @property
    def holding(self) -> bool:
        """Is the part held (the grasp constraint exists)?"""
        return self._constraint is not None

    @property
    def payload_in_sensor_m(self) -> np.ndarray | None:
        """Centre of mass of the held part in the sensor frame, or None."""
        return self._payload_in_sensor_m

    def finger_positions(self) -> np.ndarray:
        cell = self._cell
        states = cell.client.getJointStates(cell.robot, cell.finger_joints)
        return np.array([s[0] for s in states])

    def width_m(self) -> float:
        """Opening between the pads, m."""
        return float(np.sum(self.finger_positions()))

    def part_between_pads(self) -> bool:
        """Is the part's grasp point between the open pads (within the pad area)?"""
        cell, piece = self._cell, self._cell.piece
        q, _ = cell.joint_state()
        tcp, rot, _ = _robot.forward_kinematics(q)
        pos, prot = cell.part_pose()
        grasp = pos + prot @ np.asarray(piece.grasp_in_part_m)
        local = rot.T @ (grasp - tcp)
        half_width = 0.5 * self.width_m()
        return bool(
            abs(local[0]) < half_width - 0.5 * piece.grasp_width_m + 0.004
            and abs(local[1]) < 0.008
            and abs(local[2]) < 0.008
            and half_width > 0.5 * piece.grasp_width_m
        )

    # -- the button -----------------------------------------------------------------------------
    def command(self, close: bool) -> None:
        """Press the button: close (stopping at a part between the pads) or open."""
        if close == self._closed:
            return
        self._closed = close
        cell = self._cell
        if close:
            if self.part_between_pads():
                self._filter_pads(enable_collisions=False)
                self._finger_target = 0.5 * cell.piece.grasp_width_m
                self._pending_grasp = True
            else:
                self._finger_target = 0.0
        else:
            self._finger_target = _robot.GRIPPER_STROKE_M / 2
            self._pending_grasp = False
            if self._constraint is not None:
                cell.client.removeConstraint(self._constraint)
                self._constraint = None
                self._payload_in_sensor_m = None
        self.drive()

    # -- every control tick ---------------------------------------------------------------------
    def drive(self) -> None:
        """Move the pads' servo target one tick towards the commanded opening."""
        cell = self._cell
        step = GRIPPER_SPEED_MPS / _robot.CONTROL_HZ
        self._finger_setpoint += float(
            np.clip(self._finger_target - self._finger_setpoint, -step, step)
        )
        cell.client.setJointMotorControlArray(
            cell.robot,
            cell.finger_joints,
            cell.client.POSITION_CONTROL,
            targetPositions=[self._finger_setpoint] * 2,
            forces=[GRIPPER_FORCE_N] * 2,
        )

    def update(self) -> None:
        """Make the grasp when the closing pads reach the part; unfilter opened pads."""
        cell, piece = self._cell, self._cell.piece
        client = cell.client
        if self._pending_grasp and np.all(
            np.abs(self.finger_positions() - self._finger_target) < 3e-4
        ):
            self._pending_grasp = False
            tcp_state = client.getLinkState(cell.robot, cell.tcp_link, computeForwardKinematics=1)
            tcp_pos, tcp_orn = tcp_state[4], tcp_state[5]
            part_pos, part_orn = client.getBasePositionAndOrientation(cell.part)
            inv_pos, inv_orn = client.invertTransform(tcp_pos, tcp_orn)
            rel_pos, rel_orn = client.multiplyTransforms(inv_pos, inv_orn, part_pos, part_orn)
            rel_pos, rel_orn = self._seat_in_pads(np.asarray(rel_pos), rel_orn)
            self._constraint = client.createConstraint(
                cell.robot,
                cell.tcp_link,
                cell.part,
                -1,
                cell.client.JOINT_FIXED,
                [0, 0, 0],
                parentFramePosition=rel_pos,
                childFramePosition=[0, 0, 0],
                parentFrameOrientation=rel_orn,
                childFrameOrientation=[0, 0, 0, 1],
            )
            limit = self.model.force_limit_N
            client.changeConstraint(
                self._constraint, maxForce=limit if limit is not None else _UNLIMITED_N
            )
            # payload centre of mass (the part frame origin) in the sensor frame
            self._payload_in_sensor_m = _robot.TCP_IN_SENSOR_M + np.asarray(rel_pos)
        if (
            self._pads_filtered
            and not self._closed
            and self.width_m() > piece.grasp_width_m + 0.004
        ):
            self._filter_pads(enable_collisions=True)

    def _filter_pads(self, enable_collisions: bool) -> None:
        cell = self._cell
        for link in cell.pad_links:
            for part_link in range(-1, cell.client.getNumJoints(cell.part)):
                cell.client.setCollisionFilterPair(
                    cell.robot, cell.part, link, part_link, int(enable_collisions)
                )
        self._pads_filtered = not enable_collisions

    def _seat_in_pads(self, rel_pos: np.ndarray, rel_orn) -> tuple[list, list]:
        """Where the closing pads put the part: centred between them and squeezed flush
        (upright, faces parallel to the pads). The paper mounts its pegs in square wooden
        blocks "to eliminate variance during gripping"; only the height and the position
        along the pads keep the variance of where the human closed the gripper."""
        measured = _TOOL_DOWN @ _rotation_of(rel_orn)
        yaw = math.atan2(measured[1, 0], measured[0, 0])
        period = self._cell.piece.grasp_symmetry_rad
        yaw = round(yaw / period) * period
        seated = _TOOL_DOWN @ _robot.rot_z(yaw)
        centred = np.array([0.0, rel_pos[1], rel_pos[2]])
        tilt = self.model.tilt_rad
        if tilt != 0.0:
            # a turn about the axis between the pads (the tool's x) through their centre
            turn = quaternion.to_matrix(quaternion.exp([tilt, 0.0, 0.0]))
            centred, seated = turn @ centred, turn @ seated
        return centred.tolist(), _xyzw_of_wxyz(quaternion.from_matrix(seated))
