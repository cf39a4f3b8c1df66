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
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from segdmp.sim._robot import cross

__all__ = ["SensorModel", "WristSensor", "GRAVITY_MPS2", "gravity_wrench"]

GRAVITY_MPS2 = 9.81

_LIMITS = {
    "noise_force_N": 10.0,
    "noise_torque_Nm": 1.0,
    "bias_force_N": 10.0,
    "bias_torque_Nm": 1.0,
}
"""Largest accepted value of each field: ten times what any F/T sensor of the class shows."""


@dataclasses.dataclass(frozen=True)
class SensorModel:
    """Noise and bias of the simulated FT 300 (see the module docstring for the sources).

    Parameters
    ----------
    noise_force_N, noise_torque_Nm : float
        Standard deviation of the white noise added to every sample (at most 10 N, 1 N m).
    bias_force_N, bias_torque_Nm : float
        Standard deviation of the constant bias drawn once per recording from the seed (at most
        10 N, 1 N m).
    """

    noise_force_N: float = 0.1
    noise_torque_Nm: float = 0.005
    bias_force_N: float = 0.02
    bias_torque_Nm: float = 0.001

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            limit = _LIMITS[field.name]
            unit = field.name.rsplit("_", 1)[1].replace("Nm", "N m")
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float, np.floating, np.integer))
                or not math.isfinite(value)
                or not 0.0 <= value <= limit
            ):
                raise ValueError(
                    f"SensorModel.{field.name} = {value!r}: must be a number from 0 to "
                    f"{limit:g} {unit}"
                )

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
        Seeds the bias (drawn here) and the noise of every sample.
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

    def sample(self, exact_wrench: np.ndarray) -> np.ndarray:
        """One noisy, biased sample of the exact wrench ``[F; T]`` (tool frame, N and N m)."""
        wrench = exact_wrench + self._bias
        noise = self._rng.standard_normal(6)
        wrench[:3] += self.model.noise_force_N * noise[:3]
        wrench[3:] += self.model.noise_torque_Nm * noise[3:]
        return wrench
