"""The pick-and-place test trajectory of the benchmark and the notebooks (``peers.md``).

A 3-D minimum-jerk pick-and-place at 125 Hz over 12 s: a 2 s pause (the gripper closes at its
end), a 2 s lift of 15 cm, a 4 s transfer of (+25, +35) cm, a 2 s lowering of 15 cm, and a 2 s
pause (the gripper opened at its start), so the start and goal heights are equal. Optionally
the tool yaws by ``yaw_deg`` about the base z axis during the transfer. It is analytic, so
tests and benchmarks need no data files.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp import quaternion as quat

__all__ = ["PickAndPlace", "pick_and_place"]


@dataclasses.dataclass(frozen=True, eq=False)
class PickAndPlace:
    """The trajectory and where its phases begin and end.

    Attributes
    ----------
    t_s : (N,) array
        Sample times from 0, s.
    positions_m : (N, 3) array
    quaternions_wxyz : (N, 4) array
        Tool pointing down (a half turn about x), yawing during the transfer.
    phase_bounds_s : (6,) array
        ``[0, 2, 4, 8, 10, 12]``: pause, lift, transfer, lower, pause.
    phase_names : tuple of str
    gripper_events_s : (2,) array
        Close at 2 s (end of the first pause), open at 10 s (start of the last pause).
    """

    t_s: np.ndarray
    positions_m: np.ndarray
    quaternions_wxyz: np.ndarray
    phase_bounds_s: np.ndarray
    phase_names: tuple[str, ...]
    gripper_events_s: np.ndarray

    def segment_indices(self) -> np.ndarray:
        """Sample index of every phase boundary (the first and last sample included)."""
        return np.searchsorted(self.t_s, self.phase_bounds_s - 1e-9)


def _minimum_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def pick_and_place(
    sample_rate_hz: float = 125.0,
    yaw_deg: float = 0.0,
    start_m=(0.40, -0.20, 0.10),
) -> PickAndPlace:
    """Build the benchmark's pick-and-place trajectory (see the module docstring)."""
    if not np.isfinite(sample_rate_hz) or sample_rate_hz <= 0:
        raise ValueError(f"sample_rate_hz: must be > 0, got {sample_rate_hz!r}")
    n = int(round(12.0 * sample_rate_hz)) + 1
    t = np.arange(n) / sample_rate_hz
    bounds = np.array([0.0, 2.0, 4.0, 8.0, 10.0, 12.0])
    lift = _minimum_jerk((t - bounds[1]) / (bounds[2] - bounds[1]))
    transfer = _minimum_jerk((t - bounds[2]) / (bounds[3] - bounds[2]))
    lower = _minimum_jerk((t - bounds[3]) / (bounds[4] - bounds[3]))
    start = np.asarray(start_m, dtype=np.float64)
    positions = np.empty((n, 3))
    positions[:, 0] = start[0] + 0.25 * transfer
    positions[:, 1] = start[1] + 0.35 * transfer
    positions[:, 2] = start[2] + 0.15 * lift - 0.15 * lower
    down = np.array([0.0, 1.0, 0.0, 0.0])  # a half turn about x: the tool points down
    yaw = np.deg2rad(yaw_deg) * transfer
    quaternions = quat.multiply(quat.from_axis_angle([0.0, 0.0, 1.0], yaw), down)
    return PickAndPlace(
        t_s=t,
        positions_m=positions,
        quaternions_wxyz=quaternions,
        phase_bounds_s=bounds,
        phase_names=("pause", "lift", "transfer", "lower", "pause"),
        gripper_events_s=np.array([2.0, 10.0]),
    )
