"""The 125 Hz recorder: one sample per control tick into a :class:`segdmp.data.Demonstration`."""

from __future__ import annotations

import numpy as np

from segdmp import quaternion
from segdmp.data import Demonstration, Phase

_FIELDS = (
    "t_s",
    "position_m",
    "quaternion_wxyz",
    "linear_velocity_mps",
    "angular_velocity_radps",
    "force_N",
    "torque_Nm",
    "gripper_command",
    "gripper_width_m",
    "human_force_N",
    "joint_positions_rad",
)


class Recorder:
    """Collects per-tick samples; :meth:`demonstration` builds the validated record."""

    def __init__(self) -> None:
        self._rows: dict[str, list] = {name: [] for name in _FIELDS}

    def __len__(self) -> int:
        return len(self._rows["t_s"])

    def add(
        self,
        t_s: float,
        position_m,
        rotation,
        twist,
        wrench,
        gripper_command: bool,
        gripper_width_m: float,
        human_force_N,
        q_rad,
    ) -> None:
        """One sample: TCP pose (rotation matrix), twist, wrist wrench, gripper, hand force,
        joint angles."""
        rows = self._rows
        rows["t_s"].append(t_s)
        rows["position_m"].append(np.array(position_m, dtype=np.float64))
        rows["quaternion_wxyz"].append(np.array(rotation, dtype=np.float64))  # converted at the end
        rows["linear_velocity_mps"].append(np.array(twist[:3]))
        rows["angular_velocity_radps"].append(np.array(twist[3:]))
        rows["force_N"].append(np.array(wrench[:3]))
        rows["torque_Nm"].append(np.array(wrench[3:]))
        rows["gripper_command"].append(1 if gripper_command else 0)
        rows["gripper_width_m"].append(float(gripper_width_m))
        rows["human_force_N"].append(np.array(human_force_N, dtype=np.float64))
        rows["joint_positions_rad"].append(np.array(q_rad, dtype=np.float64))

    def demonstration(self, metadata: dict, phase=None, insertion_intervals=()) -> Demonstration:
        """The recording; ``phase`` per sample (default :attr:`Phase.OTHER` throughout) and the
        ``insertion_intervals`` come from ground-truth labelling."""
        arrays = {name: np.asarray(values) for name, values in self._rows.items()}
        arrays["gripper_command"] = arrays["gripper_command"].astype(np.int8)
        n = len(self)
        arrays["phase"] = (
            np.full(n, int(Phase.OTHER), dtype=np.int8)
            if phase is None
            else np.asarray(phase).astype(np.int8)
        )
        # rotation matrices -> quaternions in one vectorised call, signs kept continuous
        # (q and -q are the same rotation)
        rotations = arrays["quaternion_wxyz"]
        arrays["quaternion_wxyz"] = quaternion.make_continuous(quaternion.from_matrix(rotations))
        intervals = np.asarray(insertion_intervals, dtype=np.int64).reshape(-1, 2)
        return Demonstration(insertion_intervals=intervals, metadata=metadata, **arrays)
