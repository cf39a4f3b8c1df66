"""How an execution ended: success, or which failure (shared by teaching and replay)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from segdmp.sim._workpieces import Workpiece

FAILURES = ("stuck_on_rim", "jammed", "dropped", "collision", "force_limit", "timeout")
ROBOT_CONTACT_LIMIT_N = 5.0
"""Contact force between the robot (not the part) and the fixture or bench that counts as a
collision (a real cell would protective-stop)."""
PART_FORCE_LIMIT_N = 60.0
"""Part contact force (total normal force between part and fixture) above which an execution
fails as ``force_limit`` and the cell protective-stops. A UR5's safety system stops the arm at a
TCP force limit that the integrator sets (150 N by default, lower for collaborative work); a cell
inserting these parts sets it where they come to no harm: 60 N, under twice the 35 N a USB 2.0
plug may need to go in. ``bench/replay_success.py`` measures how far below it replays stay."""
SEAT_TOLERANCE_M = 0.0005
PLACE_TOLERANCE_M = 0.005


@dataclasses.dataclass(frozen=True)
class ExecutionOutcome:
    """The result of running a trajectory in the cell.

    Attributes
    ----------
    success : bool
        The part is fully seated (depth within 0.5 mm of full, lateral error within the fit) or,
        for pick-place / put-down, released at rest within 5 mm of the goal.
    failure : str or None
        One of ``stuck_on_rim`` (never entered the bore), ``jammed`` (entered, not seated),
        ``dropped`` (released away from the goal), ``collision`` (the robot, not the part,
        touched the fixture or bench), ``force_limit`` (the part was pressed harder than
        :data:`PART_FORCE_LIMIT_N`, 60 N: the cell protective-stopped, whatever the part's
        position; ``force_limit_time_s`` and ``force_limit_N`` say when and how hard),
        ``timeout`` (the motion ended without reaching any of these, e.g. still holding the
        part away from the goal).
    peak_force_N : float
        Largest total normal force between the part and the fixture.
    insertion_path_m : (M, 3) array
        The part frame in the fixture frame, every tick from first contact (or 5 mm above the
        entrance) to the end.
    final_depth_m, lateral_error_m, yaw_error_rad : float
        The part in the fixture frame at the end (depth below the entrance; for pick-place
        tasks depth is the height above the goal surface, negated).
    force_limit_time_s, force_limit_N : float or None
        For a ``force_limit`` failure: the episode time (s) of the first tick above the limit
        and the contact force then (N); None otherwise.
    recording : Demonstration or None
        The cell's 125 Hz log of the execution (same schema as a taught demonstration).
    """

    success: bool
    failure: str | None
    peak_force_N: float
    insertion_path_m: np.ndarray
    final_depth_m: float
    lateral_error_m: float
    yaw_error_rad: float
    duration_s: float
    recording: object = None
    force_limit_time_s: float | None = None
    force_limit_N: float | None = None

    def to_dict(self) -> dict:
        """JSON-friendly summary (no arrays); ``force_limit_time_s`` and ``force_limit_N`` only
        for a ``force_limit`` failure (a teaching's recorded outcome never has them)."""
        summary = {
            "success": bool(self.success),
            "failure": self.failure,
            "peak_force_N": round(float(self.peak_force_N), 3),
            "final_depth_mm": round(1000 * float(self.final_depth_m), 3),
            "lateral_error_mm": round(1000 * float(self.lateral_error_m), 3),
            "yaw_error_deg": round(math.degrees(float(self.yaw_error_rad)), 3),
            "duration_s": round(float(self.duration_s), 3),
        }
        if self.force_limit_time_s is not None:
            summary["force_limit_time_s"] = round(float(self.force_limit_time_s), 3)
            summary["force_limit_N"] = round(float(self.force_limit_N), 3)
        return summary


def fold_angle(angle_rad: float, period_rad: float) -> float:
    """``angle`` folded into ``[-period / 2, period / 2)``."""
    return (angle_rad + period_rad / 2) % period_rad - period_rad / 2


def yaw_error(piece: Workpiece, rotation_in_fixture: np.ndarray) -> float:
    """Yaw of the part in the fixture frame, folded by the fit's symmetry."""
    yaw = math.atan2(rotation_in_fixture[1, 0], rotation_in_fixture[0, 0])
    return float(fold_angle(yaw, piece.insertion_symmetry_rad))


def tilt_of(rotation_in_fixture: np.ndarray) -> float:
    return float(math.acos(max(-1.0, min(1.0, rotation_in_fixture[2, 2]))))


def classify(
    cell,
    collided: bool,
    peak_force: float,
    path: list,
    duration_s: float,
    recording=None,
    force_limit: tuple[float, float] | None = None,
) -> ExecutionOutcome:
    """Judge the final state of ``cell`` (see :class:`ExecutionOutcome`).

    ``force_limit`` is ``(time_s, force_N)`` of the first tick above
    :data:`PART_FORCE_LIMIT_N`, or None: a run that crossed it fails as ``force_limit`` unless
    the robot collided first."""
    piece = cell.piece
    rel_pos, rel_rot = cell.part_in_fixture()
    lateral = float(math.hypot(rel_pos[0], rel_pos[1]))
    yaw = yaw_error(piece, rel_rot)
    path_array = np.asarray(path, dtype=np.float64).reshape(-1, 3)
    if piece.insertion:
        depth = float(-rel_pos[2])
        seated = (
            abs(depth - piece.seat_depth_m) <= SEAT_TOLERANCE_M
            and lateral <= 0.5 * piece.clearance_m + 0.0003
            and tilt_of(rel_rot) < math.radians(2.0)
        )
        if collided:
            failure = "collision"
        elif force_limit is not None:
            failure = "force_limit"
        elif seated:
            failure = None
        elif lateral > 0.01 or depth < -0.005 or depth > piece.seat_depth_m + 0.002:
            failure = "timeout" if cell.holding else "dropped"
        elif depth < piece.chamfer_m + 0.0005:
            failure = "stuck_on_rim"
        else:
            failure = "jammed"
    else:
        depth = float(-rel_pos[2])
        resting = abs(rel_pos[2]) < 0.002 and tilt_of(rel_rot) < math.radians(5.0)
        if collided:
            failure = "collision"
        elif force_limit is not None:
            failure = "force_limit"
        elif cell.holding:
            failure = "timeout"
        elif resting and lateral <= PLACE_TOLERANCE_M:
            failure = None
        else:
            failure = "dropped"
    return ExecutionOutcome(
        success=failure is None,
        failure=failure,
        peak_force_N=float(peak_force),
        insertion_path_m=path_array,
        final_depth_m=depth,
        lateral_error_m=lateral,
        yaw_error_rad=yaw,
        duration_s=float(duration_s),
        recording=recording,
        force_limit_time_s=None if failure != "force_limit" else float(force_limit[0]),
        force_limit_N=None if failure != "force_limit" else float(force_limit[1]),
    )
