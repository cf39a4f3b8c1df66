"""Recordings from outside the simulator: pose logs and force/torque logs (CSV). Pure numpy.

- :func:`read_pose_log` / :func:`write_pose_log`: the pose logs of a ROS logger (the course
  report's data) as a :class:`segdmp.data.Demonstration` of time and pose.
- :func:`read_wrench_log`: a real robot's force/torque recording (time, wrench and, when
  logged, TCP pose, velocity and gripper) as a :class:`WrenchLog` on the kit's 125 Hz grid, in
  the units and frames of the simulated cell: what the insertion detector reads.

Both readers refuse what they cannot read correctly with a :class:`segdmp.data.DemonstrationError`
that names the file, the column, the line and the reason (a file that is not UTF-8 text, a bad
cell, stamps in an unexpected unit, units the values contradict); both convert time stamps with
:func:`stamps_to_seconds` and check them with :func:`check_time_scale`.
"""

from segdmp.io._pose_log import (
    MAX_POSITION_M,
    POSE_LOG_COLUMNS,
    PoseLogWarning,
    read_pose_log,
    write_pose_log,
)
from segdmp.io._text import TIME_UNITS, check_time_scale, stamps_to_seconds
from segdmp.io._wrench_log import (
    MIN_DURATION_S,
    MIN_RATE_HZ,
    UR_RTDE_COLUMNS,
    WrenchLog,
    read_wrench_log,
    resample_uniform,
)

__all__ = [
    "MAX_POSITION_M",
    "MIN_DURATION_S",
    "MIN_RATE_HZ",
    "POSE_LOG_COLUMNS",
    "PoseLogWarning",
    "TIME_UNITS",
    "UR_RTDE_COLUMNS",
    "WrenchLog",
    "check_time_scale",
    "read_pose_log",
    "read_wrench_log",
    "resample_uniform",
    "stamps_to_seconds",
    "write_pose_log",
]
