"""segdmp.sim: a headless PyBullet UR5 assembly cell for kinesthetic teaching and replay.

The cell (issue 4): a torque-controlled UR5 (from ``example-robot-data``) with a Robotiq FT 300
wrist sensor and a 2F-85-sized box gripper; workpieces after the paper's Figs. 4-5 built from box
primitives (tight transition fits); a simulated human who teaches by pushing the tool under
admittance control; a 125 Hz recorder into :class:`segdmp.data.Demonstration`; and execution of
pose trajectories with gripper events and the force P-controller of eqs. 13-14.

>>> from segdmp import sim
>>> demo = sim.teach("usb", seed=0)                # doctest: +SKIP
>>> sim.replay(demo).success                       # doctest: +SKIP
True

Quaternions are ``[w, x, y, z]``; pybullet's ``[x, y, z, w]`` never leaves this package.
"""

from segdmp.sim._cell import Cell, GraspModel
from segdmp.sim._execute import execute, gripper_events_of, replay
from segdmp.sim._outcome import FAILURES, PART_FORCE_LIMIT_N, ExecutionOutcome
from segdmp.sim._render import render_still
from segdmp.sim._sensor import SensorModel
from segdmp.sim._teach import DemonstratorStyle, teach
from segdmp.sim._workpieces import (
    WORKPIECES,
    Detent,
    Workpiece,
    workpiece,
    write_workpiece_urdfs,
)

TASKS: tuple[str, ...] = tuple(WORKPIECES)
"""Every task ``segdmp teach --task`` accepts: each workpiece, then pick-place and put-down."""

__all__ = [
    "TASKS",
    "FAILURES",
    "PART_FORCE_LIMIT_N",
    "Cell",
    "DemonstratorStyle",
    "ExecutionOutcome",
    "GraspModel",
    "SensorModel",
    "Detent",
    "Workpiece",
    "WORKPIECES",
    "execute",
    "gripper_events_of",
    "render_still",
    "replay",
    "teach",
    "workpiece",
    "write_workpiece_urdfs",
]
