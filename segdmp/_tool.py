"""The cell's tool, defined once: a Robotiq FT 300 wrist sensor and a 2F-85-sized box gripper.

:mod:`segdmp.sim` builds the robot's URDF from these boxes and masses and
:mod:`segdmp.viz` draws them (all values from the Robotiq data sheets). Frames: the sensor sits
on the UR5's flange (``tool0``), the gripper body on the sensor; its pads open along the tool's
x axis; the TCP is between the pads.
"""

from __future__ import annotations

FT300_DIAMETER_M = 0.075
FT300_THICKNESS_M = 0.0375
FT300_MASS_KG = 0.300
GRIPPER_BODY_SIZE_M = (0.085, 0.065, 0.100)
"""The 2F-85 body (x across the pads, y, z along the tool axis), m."""
GRIPPER_BODY_MASS_KG = 0.825
PAD_SIZE_M = (0.010, 0.022, 0.038)
FINGER_MASS_KG = 0.050
GRIPPER_STROKE_M = 0.085
"""2F-85 full opening between the pads."""
TCP_IN_GRIPPER_M = 0.125
"""TCP below the gripper's coupling face (between the pads, 6 mm above their tips)."""
