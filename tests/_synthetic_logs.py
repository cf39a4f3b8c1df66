"""A small synthetic pick-and-place pose log, shared by the segmentation and comparison tests.

Minimum-jerk legs home -> above the pick -> pick, a logging pause at the grasp, pick -> above ->
above the place -> place, the release, then up (and home). Options add what real logs have:
scattered pick and place positions, speed differences, noise, irregular steps, and a release
written as ``logging_active = 0`` rows instead of a gap (both happen with ROS loggers).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.data import Demonstration

HOME_M = np.array([0.3, 0.0, 0.25])
PICK_M = np.array([0.25, -0.20, 0.03])
PLACE_M = np.array([0.55, 0.20, 0.03])
LIFT_M = np.array([0.0, 0.0, 0.10])


def min_jerk(p0, p1, n: int) -> np.ndarray:
    """``n`` points from ``p0`` to ``p1`` on ``s = 10 u^3 - 15 u^4 + 6 u^5``."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    return np.asarray(p0) + (np.asarray(p1) - np.asarray(p0)) * (10 * s**3 - 15 * s**4 + 6 * s**5)


@dataclasses.dataclass(frozen=True)
class SyntheticLog:
    """Rows of a synthetic pose log: time (s), position (m), logging_active, gripper command."""

    t_s: np.ndarray
    position_m: np.ndarray
    active: np.ndarray
    gripper: np.ndarray

    def demonstration(
        self, with_gripper: bool = False, quaternion_wxyz=(1.0, 0.0, 0.0, 0.0)
    ) -> Demonstration:
        """The logged (active) rows as a Demonstration with a constant orientation."""
        keep = self.active == 1
        n = int(keep.sum())
        return Demonstration(
            t_s=self.t_s[keep],
            position_m=self.position_m[keep],
            quaternion_wxyz=np.tile(np.asarray(quaternion_wxyz, dtype=float), (n, 1)),
            gripper_command=self.gripper[keep] if with_gripper else None,
        )


def pick_place_log(
    seed: int | None = None,
    *,
    rate_hz: float = 20.0,
    pause_s: float = 2.0,
    pause_motion_m: float = 0.0,
    transfer_s: float = 3.0,
    scatter_m: float = 0.0,
    demo_speed: tuple[float, float] | None = None,
    leg_speed: tuple[float, float] | None = None,
    noise_m: float = 0.0,
    step_jitter_s: float = 0.0,
    inactive_release_rows: int = 0,
    return_home: bool = True,
) -> SyntheticLog:
    """A pick-and-place log whose logger stops at the grasp (and the release).

    Parameters
    ----------
    seed : int, optional
        Seeds every random option (needed when one is used).
    rate_hz : float
        Nominal logging rate; the regular step is ``1 / rate_hz``.
    pause_s : float
        Time the logger adds on top of one regular step at each pause.
    pause_motion_m : float
        The tool moves this far in x across the grasp pause.
    transfer_s : float
        Duration of the transfer leg (above pick to above place).
    scatter_m : float
        1-sigma scatter of the pick and place positions in x and y.
    demo_speed, leg_speed : (low, high), optional
        Uniform ranges of a duration factor for the whole log, or per leg.
    noise_m : float
        1-sigma position noise per sample.
    step_jitter_s : float
        Each regular step is ``1 / rate_hz`` plus a uniform draw in ``+-step_jitter_s``.
    inactive_release_rows : int
        When > 0, the release writes this many ``logging_active = 0`` rows at the last
        position instead of a pause.
    return_home : bool
        End with the move back home.
    """
    rng = np.random.default_rng(seed)
    step = 1 / rate_hz
    pick, place = PICK_M, PLACE_M
    if scatter_m:
        pick = PICK_M + np.r_[rng.normal(0, scatter_m, 2), 0]
        place = PLACE_M + np.r_[rng.normal(0, scatter_m, 2), 0]
    speed = rng.uniform(*demo_speed) if demo_speed else 1.0
    legs = [
        (HOME_M, pick + LIFT_M, 2.0),
        (pick + LIFT_M, pick, 1.5),
        "grasp",
        (pick + [pause_motion_m, 0, 0], pick + LIFT_M, 1.5),
        (pick + LIFT_M, place + LIFT_M, transfer_s),
        (place + LIFT_M, place, 1.5),
        "release",
        (place, place + LIFT_M, 1.5),
    ]
    if return_home:
        legs.append((place + LIFT_M, HOME_M, 2.0))
    t, pos, active, grip = [], [], [], []
    now, closed = 0.0, 0
    for leg in legs:
        if leg == "release" and inactive_release_rows:
            for _ in range(inactive_release_rows):
                t.append(now)
                pos.append(pos[-1])
                active.append(0)
                grip.append(closed)
                now += step
            closed = 0
            continue
        if isinstance(leg, str):
            now += pause_s
            closed = 1 if leg == "grasp" else 0
            continue
        a, b, duration = leg
        factor = speed * (rng.uniform(*leg_speed) if leg_speed else 1.0)
        points = min_jerk(a, b, int(duration * factor * rate_hz))
        for p in points[1:] if t else points:
            t.append(now)
            pos.append(p + rng.normal(scale=noise_m, size=3) if noise_m else p)
            active.append(1)
            grip.append(closed)
            now += step + rng.uniform(-step_jitter_s, step_jitter_s) if step_jitter_s else step
    return SyntheticLog(np.array(t), np.array(pos), np.array(active), np.array(grip, dtype=np.int8))
