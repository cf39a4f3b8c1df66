"""A fast synthetic demonstrator with the interface of ``segdmp.sim.teach``.

It makes F/T and velocity signals with the signature the paper's CNN keys on, without any
physics: it exists so the dataset machinery and the CNN can be tested (and tried in a lecture)
in milliseconds. It is *not* the simulated cell, and data made with it must never be published as
the ``insertion-v1`` dataset (its metadata says ``"generator": "synthetic"``).

Model of one demonstration at 125 Hz (admittance-guided kinesthetic teaching):

- free moves follow minimum-jerk paths; the guiding hand's force is what the admittance law
  ``M v' + D v = F`` needs (``M`` = 2 kg, ``D`` = 50 N s/m), plus tremor, so the force tracks the
  velocity, as on the real robot;
- an insertion (tasks in :data:`INSERTION_DEPTH_M`) is a contact spike on touching the hole,
  a sliding phase (slow descent, lateral forces and torques from the chamfer, stick-slip), and a
  seating spike (10-23 N) when the peg reaches the bottom;
- ``put-down`` lowers the object onto the bench: a single contact spike and a short press, no
  sliding (the look-alike negative); ``pick-place`` sets it down gently on a fixture;
- the wrench passes a 20 Hz low-pass and gets sensor noise (0.1 N, 0.005 N m).

Forces and torques are in the tool frame (z along the tool, pointing down into the work); the
tool frame is the base frame turned by pi about x and then by the current yaw about the base z.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from typing import Any

import numpy as np
import scipy.signal

from segdmp.data import SAMPLE_RATE_HZ, Demonstration, Phase

__all__ = ["synthetic_teach", "SYNTHETIC_TASKS", "INSERTION_DEPTH_M"]

INSERTION_DEPTH_M = {
    "square-peg": 0.025,
    "usb": 0.012,
    "usb-b": 0.012,
    "pipe": 0.020,
    "ring": 0.020,
}
"""Insertion (seat) depth of each workpiece, metres, as the workpieces of ``segdmp.sim``."""

SYNTHETIC_TASKS = (*INSERTION_DEPTH_M, "pick-place", "put-down")

_DT_S = 1.0 / SAMPLE_RATE_HZ
_MASS_KG = 2.0
_DAMPING_NSPM = 50.0
_HOME_M = np.array([0.40, 0.00, 0.30])
_PICK_M = np.array([0.30, -0.20, 0.03])
_GOAL_M = np.array([0.50, 0.20, 0.03])
_HOVER_M = 0.06  # height above pick / goal where the slow final descent starts


def synthetic_teach(
    task: str,
    seed: int = 0,
    goal_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
    goal_yaw_rad: float = 0.0,
    style: Mapping[str, Any] | None = None,
) -> Demonstration:
    """One synthetic demonstration of ``task`` (same call as ``segdmp.sim.teach``).

    Parameters
    ----------
    task : str
        One of :data:`SYNTHETIC_TASKS`.
    seed : int
        The demonstrator seed: style (when not given), timing and noise.
    goal_offset_m : (3,) floats
        Offset of the goal (hole, place or put-down spot) from its nominal place, metres.
    goal_yaw_rad : float
        Yaw of the goal about the base z axis, radians.
    style : mapping, optional
        ``speed_scale`` (> 0, 1 = nominal), ``tremor_N`` (hand tremor std, N) and
        ``contact_gain`` (scales contact forces); drawn from ``seed`` when omitted.

    Returns
    -------
    Demonstration
        With every signal field, ``phase`` and ``insertion_intervals`` (none for non-insertion
        tasks).
    """
    if task not in SYNTHETIC_TASKS:
        raise ValueError(f"unknown task {task!r}; synthetic tasks are {list(SYNTHETIC_TASKS)}")
    offset = np.asarray(goal_offset_m, dtype=float)
    if offset.shape != (3,) or not np.all(np.isfinite(offset)) or np.max(np.abs(offset)) > 0.5:
        raise ValueError(f"goal_offset_m must be 3 finite values in metres, got {goal_offset_m!r}")
    rng = np.random.default_rng([int(seed), zlib.crc32(task.encode())])
    if style is None:
        style = {
            "speed_scale": float(rng.uniform(0.7, 1.4)),
            "tremor_N": float(rng.uniform(0.1, 0.6)),
            "contact_gain": float(rng.uniform(0.7, 1.3)),
        }
    style = {k: float(v) for k, v in style.items()}
    speed = style.get("speed_scale", 1.0)
    if speed <= 0:
        raise ValueError(f"style['speed_scale'] must be > 0, got {speed}")

    def seconds(low: float, high: float) -> int:
        return max(2, int(round(rng.uniform(low, high) / speed * SAMPLE_RATE_HZ)))

    pick = _PICK_M + rng.uniform(-0.02, 0.02, 3) * [1, 1, 0]
    goal = _GOAL_M + offset
    b = _Builder(_HOME_M + rng.uniform(-0.03, 0.03, 3), rng)
    b.hold(seconds(0.5, 1.5), Phase.OTHER)
    if rng.random() < 0.3:  # an extra free move ("other moves")
        b.move(b.position + rng.uniform(-0.08, 0.08, 3), seconds(1.0, 2.0), Phase.OTHER)
    b.move(pick + [0, 0, _HOVER_M], seconds(2.0, 3.5), Phase.INITIAL_APPROACH)
    b.move(pick, seconds(0.8, 1.4), Phase.PICKUP)
    b.grip(close=True, n=seconds(0.4, 0.8))
    b.move(pick + [0, 0, _HOVER_M + 0.05], seconds(0.8, 1.5), Phase.PICKUP)
    b.move(goal + [0, 0, _HOVER_M], seconds(2.5, 4.5), Phase.INSERTION_APPROACH, yaw=goal_yaw_rad)
    b.move(goal + [0, 0, 0.004], seconds(1.0, 2.0), Phase.INSERTION_APPROACH)
    gain = style.get("contact_gain", 1.0)
    if task in INSERTION_DEPTH_M:
        b.insert(INSERTION_DEPTH_M[task], seconds(1.0, 3.0), gain)
    elif task == "put-down":
        b.touch_down(rng.uniform(8.0, 20.0) * gain, press_n=seconds(0.2, 0.6))
    else:
        b.touch_down(rng.uniform(1.0, 4.0) * gain, press_n=seconds(0.1, 0.3))
    b.grip(close=False, n=seconds(0.3, 0.6))
    b.move(b.position + [0, 0, 0.10], seconds(1.0, 2.0), Phase.RETRACTION)
    b.move(_HOME_M + rng.uniform(-0.03, 0.03, 3), seconds(2.0, 3.0), Phase.RETRACTION)
    b.hold(seconds(0.5, 1.5), Phase.OTHER)
    return b.finish(
        tremor_N=style.get("tremor_N", 0.3),
        metadata={
            "task": task,
            "seed": int(seed),
            "generator": "synthetic",
            "style": style,
            "goal_offset_m": [float(v) for v in offset],
            "goal_yaw_rad": float(goal_yaw_rad),
        },
    )


class _Builder:
    """Appends segments of samples; the position path is kept and differentiated at the end."""

    def __init__(self, start_m: np.ndarray, rng: np.random.Generator) -> None:
        self.rng = rng
        self.positions = [np.asarray(start_m, dtype=float)[None, :]]
        self.yaws = [np.zeros(1)]
        self.phases = [np.array([Phase.OTHER], dtype=np.int8)]
        self.gripper = [np.zeros(1, dtype=np.int8)]
        self.contact_force = [np.zeros((1, 3))]  # on the tool, base frame, N
        self.contact_torque = [np.zeros((1, 3))]  # base frame, N m
        self.insertions: list[tuple[int, int]] = []

    @property
    def position(self) -> np.ndarray:
        return self.positions[-1][-1]

    @property
    def n(self) -> int:
        return sum(len(p) for p in self.positions)

    def _append(self, pos, phase, yaw=None, force=None, torque=None) -> None:
        k = len(pos)
        self.positions.append(pos)
        self.yaws.append(np.full(k, self.yaws[-1][-1]) if yaw is None else yaw)
        self.phases.append(np.full(k, int(phase), dtype=np.int8))
        self.gripper.append(np.full(k, self.gripper[-1][-1], dtype=np.int8))
        self.contact_force.append(np.zeros((k, 3)) if force is None else force)
        self.contact_torque.append(np.zeros((k, 3)) if torque is None else torque)

    def hold(self, n: int, phase: Phase) -> None:
        self._append(np.repeat(self.position[None, :], n, axis=0), phase)

    def move(self, target, n: int, phase: Phase, yaw: float | None = None) -> None:
        tau = np.arange(1, n + 1) / n
        shape = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        start = self.position
        pos = start + (np.asarray(target, dtype=float) - start) * shape[:, None]
        yaw0 = self.yaws[-1][-1]
        yaws = None if yaw is None else yaw0 + (yaw - yaw0) * shape
        self._append(pos, phase, yaw=yaws)

    def grip(self, close: bool, n: int) -> None:
        self.hold(n, self.phases[-1][-1])
        self.gripper[-1][n // 4 :] = 1 if close else 0

    def insert(self, depth_m: float, slide_n: int, gain: float) -> None:
        rng = self.rng
        start = self.n
        # Contact spike on touching the chamfer: ~0.1 s.
        spike_n = max(3, int(0.1 * SAMPLE_RATE_HZ))
        spike = np.zeros((spike_n, 3))
        spike[:, 2] = rng.uniform(5.0, 15.0) * gain * np.hanning(spike_n + 2)[1:-1]
        pos = np.repeat(self.position[None, :], spike_n, axis=0)
        self._append(pos, Phase.INSERTION, force=spike)
        # Sliding: slow descent through the depth with stick-slip and chamfer side forces.
        tau = np.arange(1, slide_n + 1) / slide_n
        stick = np.cumsum(rng.uniform(0.3, 1.7, slide_n))
        stick /= stick[-1]
        pos = self.position + np.outer(0.5 * (tau + stick), [0.0, 0.0, -depth_m])
        t = np.arange(slide_n) * _DT_S
        freq = rng.uniform(3.0, 8.0)
        side = rng.uniform(0.3, 1.5, 2) * gain
        lateral = np.stack(
            [
                side[0] * np.sin(2 * np.pi * freq * t + rng.uniform(0, 2 * np.pi)),
                side[1] * np.sin(2 * np.pi * freq * 1.3 * t + rng.uniform(0, 2 * np.pi)),
            ],
            axis=1,
        ) + np.cumsum(rng.normal(0.0, 0.05, (slide_n, 2)), axis=0)
        pos[:, :2] += 2e-4 * lateral / max(side.max(), 1e-9)
        force = np.zeros((slide_n, 3))
        force[:, :2] = lateral
        force[:, 2] = rng.uniform(3.0, 8.0) * gain + rng.normal(0.0, 0.3, slide_n)
        torque = np.zeros((slide_n, 3))
        torque[:, 0] = -0.15 * lateral[:, 1]
        torque[:, 1] = 0.15 * lateral[:, 0]
        self._append(pos, Phase.INSERTION, force=force, torque=torque)
        # Seating spike when the peg reaches the bottom: ~0.15 s.
        seat_n = max(3, int(0.15 * SAMPLE_RATE_HZ))
        seat = np.zeros((seat_n, 3))
        seat[:, 2] = rng.uniform(10.0, 23.0) * gain * np.hanning(seat_n + 2)[1:-1]
        self._append(np.repeat(self.position[None, :], seat_n, axis=0), Phase.INSERTION, force=seat)
        self.insertions.append((start, self.n))

    def touch_down(self, peak_N: float, press_n: int) -> None:
        target = self.position - [0.0, 0.0, 0.004]
        self.move(target, max(3, int(0.3 * SAMPLE_RATE_HZ)), Phase.OTHER)
        spike_n = max(3, int(0.12 * SAMPLE_RATE_HZ))
        force = np.zeros((spike_n + press_n, 3))
        force[:spike_n, 2] = peak_N * np.hanning(spike_n + 2)[1:-1]
        force[spike_n:, 2] = 0.2 * peak_N
        force[:, :2] = self.rng.normal(0.0, 0.1, (spike_n + press_n, 2))
        pos = np.repeat(self.position[None, :], spike_n + press_n, axis=0)
        self._append(pos, Phase.OTHER, force=force)

    def finish(self, tremor_N: float, metadata: dict) -> Demonstration:
        rng = self.rng
        pos = np.concatenate(self.positions)
        yaw = np.concatenate(self.yaws)
        n = len(pos)
        vel = np.gradient(pos, _DT_S, axis=0)
        acc = np.gradient(vel, _DT_S, axis=0)
        yaw_rate = np.gradient(yaw, _DT_S)
        contact_f = np.concatenate(self.contact_force)
        contact_t = np.concatenate(self.contact_torque)
        tremor = _low_pass(rng.normal(0.0, tremor_N, (n, 3)), 5.0)
        # The hand supplies what admittance needs to move, and pushes against contacts.
        human_f = _MASS_KG * acc + _DAMPING_NSPM * vel + tremor + contact_f
        sensed_f = _low_pass(human_f, 20.0) + rng.normal(0.0, 0.1, (n, 3))
        sensed_t = _low_pass(contact_t, 20.0) + rng.normal(0.0, 0.005, (n, 3))
        # Base -> tool frame: R = Rz(yaw) Rx(pi); f_tool = R^T f_base.
        c, s = np.cos(yaw), np.sin(yaw)
        fx, fy, fz = sensed_f.T
        force_tool = np.stack([c * fx + s * fy, s * fx - c * fy, -fz], axis=1)
        tx, ty, tz = sensed_t.T
        torque_tool = np.stack([c * tx + s * ty, s * tx - c * ty, -tz], axis=1)
        quat = np.stack([np.zeros(n), np.cos(yaw / 2), np.sin(yaw / 2), np.zeros(n)], axis=1)
        gripper = np.concatenate(self.gripper)
        width = _low_pass(np.where(gripper == 1, 0.03, 0.085).astype(float), 4.0)
        phases = np.concatenate(self.phases)
        return Demonstration(
            t_s=np.arange(n) * _DT_S,
            position_m=pos,
            quaternion_wxyz=quat,
            linear_velocity_mps=vel,
            angular_velocity_radps=np.stack([np.zeros(n), np.zeros(n), yaw_rate], axis=1),
            force_N=force_tool,
            torque_Nm=torque_tool,
            gripper_command=gripper,
            gripper_width_m=width,
            phase=phases,
            insertion_intervals=np.array(self.insertions, dtype=np.int64).reshape(-1, 2),
            human_force_N=human_f,
            metadata=metadata,
            source=f"<synthetic {metadata['task']} seed {metadata['seed']}>",
        )


def _low_pass(x: np.ndarray, cutoff_hz: float) -> np.ndarray:
    """First-order low-pass along axis 0 (exact discretisation), at rest on the first sample."""
    alpha = 1.0 - np.exp(-2.0 * np.pi * cutoff_hz * _DT_S)
    b, a = [alpha], [1.0, alpha - 1.0]
    x = np.asarray(x, dtype=float)
    zi = scipy.signal.lfilter_zi(b, a).reshape((1,) * x.ndim) * x[:1]
    return scipy.signal.lfilter(b, a, x, axis=0, zi=zi)[0]
