"""The wrist force-torque sensor model (a Robotiq FT 300) on top of pybullet's joint sensor.

pybullet's ``enableJointForceTorqueSensor`` on the fixed joint between the FT 300 body and the
gripper is exact and noise-free: it returns the reaction wrench of the joint, with the torque
about the child link's centre of mass. :class:`WristSensor` turns it into what the real sensor
reports: the wrench the tool exerts on the sensor, in the tool frame, about the sensor's
measuring origin, plus seeded white noise and a constant bias (:class:`SensorModel`), sampled
at 125 Hz. Gravity compensation removes the weight of the tool and of a grasped payload:
``F = R^T m g``, ``T = c x F`` for a mass ``m`` with centre ``c`` in the sensor frame.

Defaults and their source: signal noise 0.1 N and 0.005 N m (1 sigma), the FT 300 data sheet;
a residual bias after zeroing of 0.02 N and 0.001 N m (1 sigma), a fifth of the noise, because the
sensor is zeroed before every demonstration; 125 Hz, the UR5's RTDE rate used by the paper.

What a real cell adds, off by default (every field 0, so a default recording is the same sample
for sample as before they existed): a bias that drifts linearly from the zeroing on (thermal
drift), a bias step each time the gripper takes a part (the zero shifts as the part and the
cable load the sensor's mounting), a gravity compensation that assumes a wrong payload mass and
centre of mass, and the pull of a cable, a slowly varying force at the sensor's connector (an
Ornstein-Uhlenbeck process). They are drawn from a stream of their own, so switching one on
leaves the noise and the constant bias of a recording as they were; :meth:`WristSensor.draws`
gives what was drawn, and a recording stores it as ``metadata["sensor_draws"]``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from segdmp.sim._robot import cross

__all__ = ["SensorModel", "WristSensor", "GRAVITY_MPS2", "gravity_wrench"]

GRAVITY_MPS2 = 9.81

_LIMITS = {
    "noise_force_N": (10.0, " N"),
    "noise_torque_Nm": (1.0, " N m"),
    "bias_force_N": (10.0, " N"),
    "bias_torque_Nm": (1.0, " N m"),
    "drift_force_N_per_s": (1.0, " N/s"),
    "drift_torque_Nm_per_s": (0.1, " N m/s"),
    "grasp_bias_force_N": (10.0, " N"),
    "grasp_bias_torque_Nm": (1.0, " N m"),
    "payload_mass_error": (1.0, ""),
    "payload_com_error_m": (0.1, " m"),
    "cable_force_N": (10.0, " N"),
    "cable_time_constant_s": (60.0, " s"),
}
"""Largest accepted value of each field: ten times what any F/T sensor of the class shows (a
relative mass error of 100 %, a centre of mass 0.1 m off, a time constant of a minute)."""
_PAPER_FIELDS = ("noise_force_N", "noise_torque_Nm", "bias_force_N", "bias_torque_Nm")
"""The fields a recording made before the disturbances existed stores."""
_DEFAULT_CABLE_TIME_CONSTANT_S = 2.0
CABLE_ANCHOR_IN_SENSOR_M = np.array([0.04, 0.0, 0.02])
"""Where the cable pulls, sensor frame: the FT 300's connector on the side of its body."""


@dataclasses.dataclass(frozen=True)
class SensorModel:
    """Noise, bias and disturbances of the simulated FT 300 (see the module docstring).

    Every field is a standard deviation (1 sigma) of a quantity drawn from the recording's
    seed, except the cable's time constant.

    Parameters
    ----------
    noise_force_N, noise_torque_Nm : float
        White noise added to every sample (at most 10 N, 1 N m).
    bias_force_N, bias_torque_Nm : float
        The constant bias drawn once per recording (at most 10 N, 1 N m).
    drift_force_N_per_s, drift_torque_Nm_per_s : float
        A drift rate per axis drawn once per recording; the bias grows by ``rate * t`` from
        the episode's start (at most 1 N/s, 0.1 N m/s).
    grasp_bias_force_N, grasp_bias_torque_Nm : float
        A bias step per axis drawn each time the gripper takes a part (at most 10 N, 1 N m).
    payload_mass_error : float
        Relative error of the payload mass the gravity compensation assumes, drawn once per
        recording: it subtracts ``max(0, 1 + e) m`` for a part of mass ``m`` (at most 1).
    payload_com_error_m : float
        Error per axis of the payload's centre of mass the compensation assumes, drawn once
        per recording (at most 0.1 m).
    cable_force_N : float
        Stationary standard deviation per base-frame axis of the cable's pull, an
        Ornstein-Uhlenbeck process ``dF = -F dt / tau + sigma sqrt(2 / tau) dW``, measured at
        :data:`CABLE_ANCHOR_IN_SENSOR_M` (at most 10 N). The arm does not feel it, the sensor
        does: under teaching's admittance it moves the arm as a real cable's reading would.
    cable_time_constant_s : float
        ``tau`` of the cable's pull, s (default 2 s; in (0, 60]).
    """

    noise_force_N: float = 0.1
    noise_torque_Nm: float = 0.005
    bias_force_N: float = 0.02
    bias_torque_Nm: float = 0.001
    drift_force_N_per_s: float = 0.0
    drift_torque_Nm_per_s: float = 0.0
    grasp_bias_force_N: float = 0.0
    grasp_bias_torque_Nm: float = 0.0
    payload_mass_error: float = 0.0
    payload_com_error_m: float = 0.0
    cable_force_N: float = 0.0
    cable_time_constant_s: float = _DEFAULT_CABLE_TIME_CONSTANT_S

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            limit, unit = _LIMITS[field.name]
            positive = field.name == "cable_time_constant_s"
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float, np.floating, np.integer))
                or not math.isfinite(value)
                or not 0.0 <= value <= limit
                or (positive and value == 0.0)
            ):
                low = "above 0" if positive else "from 0"
                raise ValueError(
                    f"SensorModel.{field.name} = {value!r}: must be a number {low} to "
                    f"{limit:g}{unit}"
                )

    @property
    def disturbed(self) -> bool:
        """Is any of the disturbances (drift, grasp bias, payload error, cable) switched on?"""
        # every field past the paper's four is a disturbance's size, but the cable's time constant
        return any(
            getattr(self, f.name) > 0.0
            for f in dataclasses.fields(self)
            if f.name not in _PAPER_FIELDS and f.name != "cable_time_constant_s"
        )

    def to_dict(self) -> dict[str, float]:
        """JSON-ready; the fields of the disturbances only where they differ from the default
        (so a recording without them stores what it stored before they existed)."""
        out = {}
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name in _PAPER_FIELDS or value != field.default:
                out[field.name] = value
        return out

    @classmethod
    def ideal(cls) -> SensorModel:
        """A noise- and bias-free sensor (for tests of the physics itself)."""
        return cls(0.0, 0.0, 0.0, 0.0)


def gravity_wrench(
    mass_kg: float, com_in_sensor_m: np.ndarray, rotation_tool: np.ndarray
) -> np.ndarray:
    """Wrench of a mass's weight on the sensor, tool frame: ``F = R^T m g``, ``T = c x F``."""
    force = rotation_tool.T @ np.array([0.0, 0.0, -mass_kg * GRAVITY_MPS2])
    return np.concatenate([force, cross(com_in_sensor_m, force)])


class WristSensor:
    """One recording's sensor: a :class:`SensorModel` with its bias and noise drawn from a seed.

    Parameters
    ----------
    model : SensorModel
    seed : int
        Seeds the bias (drawn here) and the noise of every sample; the disturbances come
        from a second stream of the same seed.
    """

    def __init__(self, model: SensorModel, seed: int) -> None:
        self.model = model
        self._rng = np.random.default_rng(np.random.SeedSequence([int(seed), 4242]))
        self._bias = np.concatenate(
            [
                self._rng.normal(0.0, model.bias_force_N, 3),
                self._rng.normal(0.0, model.bias_torque_Nm, 3),
            ]
        )
        self._disturbance_rng = np.random.default_rng(np.random.SeedSequence([int(seed), 4243]))
        rng = self._disturbance_rng
        self.drift_per_s = np.concatenate(
            [
                rng.normal(0.0, model.drift_force_N_per_s, 3),
                rng.normal(0.0, model.drift_torque_Nm_per_s, 3),
            ]
        )
        self.payload_mass_factor = max(0.0, 1.0 + float(rng.normal(0.0, model.payload_mass_error)))
        self.payload_com_error_m = rng.normal(0.0, model.payload_com_error_m, 3)
        self.grasp_steps: list[tuple[float, np.ndarray]] = []
        self._cable_N = rng.normal(0.0, model.cable_force_N, 3)
        self._cable_time_s: float | None = None

    def sample(
        self,
        exact_wrench: np.ndarray,
        time_s: float = 0.0,
        rotation_tool: np.ndarray | None = None,
    ) -> np.ndarray:
        """One noisy, biased sample of the exact wrench ``[F; T]`` (tool frame, N and N m).

        ``time_s`` is the time since the episode's start (the drift's and the cable's clock);
        ``rotation_tool`` the tool's orientation, which turns the cable's base-frame pull into
        the tool frame (needed only with a cable).
        """
        wrench = exact_wrench + self._bias
        noise = self._rng.standard_normal(6)
        wrench[:3] += self.model.noise_force_N * noise[:3]
        wrench[3:] += self.model.noise_torque_Nm * noise[3:]
        if self.model.disturbed:
            wrench += self.drift_per_s * float(time_s)
            for _, step in self.grasp_steps:
                wrench += step
            if self.model.cable_force_N > 0.0:
                if rotation_tool is None:
                    raise ValueError("a sensor with a cable needs the tool's rotation")
                force = np.asarray(rotation_tool).T @ self._cable_at(float(time_s))
                wrench += np.concatenate([force, cross(CABLE_ANCHOR_IN_SENSOR_M, force)])
        return wrench

    def _cable_at(self, time_s: float) -> np.ndarray:
        """The cable's pull at ``time_s`` (base frame, N): the exact OU transition from the
        last sample's time, so a second sample in the same tick draws nothing."""
        if self._cable_time_s is not None and time_s > self._cable_time_s:
            decay = math.exp(-(time_s - self._cable_time_s) / self.model.cable_time_constant_s)
            spread = self.model.cable_force_N * math.sqrt(1.0 - decay * decay)
            kick = self._disturbance_rng.standard_normal(3)
            self._cable_N = decay * self._cable_N + spread * kick
        if self._cable_time_s is None or time_s > self._cable_time_s:
            self._cable_time_s = time_s
        return self._cable_N

    def grasped(self, time_s: float) -> None:
        """The gripper took a part at ``time_s``: the bias steps (with a grasp bias)."""
        model = self.model
        if model.grasp_bias_force_N > 0.0 or model.grasp_bias_torque_Nm > 0.0:
            rng = self._disturbance_rng
            step = np.concatenate(
                [
                    rng.normal(0.0, model.grasp_bias_force_N, 3),
                    rng.normal(0.0, model.grasp_bias_torque_Nm, 3),
                ]
            )
            self.grasp_steps.append((float(time_s), step))

    def assumed_payload(
        self, mass_kg: float, com_in_sensor_m: np.ndarray
    ) -> tuple[float, np.ndarray]:
        """The payload mass and centre of mass the gravity compensation subtracts."""
        return (
            self.payload_mass_factor * float(mass_kg),
            np.asarray(com_in_sensor_m, dtype=np.float64) + self.payload_com_error_m,
        )

    def draws(self) -> dict | None:
        """What the disturbances drew (JSON-ready), or None when the model has none."""
        if not self.model.disturbed:
            return None
        return {
            "drift_per_s": [float(v) for v in self.drift_per_s],
            "grasp_bias_steps": [
                {"time_s": t, "step": [float(v) for v in step]} for t, step in self.grasp_steps
            ],
            "payload_mass_factor": self.payload_mass_factor,
            "payload_com_error_m": [float(v) for v in self.payload_com_error_m],
            "last_cable_force_N": [float(v) for v in self._cable_N],
        }
