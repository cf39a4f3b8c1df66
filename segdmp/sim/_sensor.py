"""The wrist force-torque sensor model (a Robotiq FT 300) on top of pybullet's joint sensor.

pybullet's ``enableJointForceTorqueSensor`` on the fixed joint between the FT 300 body and the
gripper is exact and noise-free: it returns the reaction wrench of the joint, with the torque
about the child link's centre of mass. :class:`SensorModel` turns it into what the real sensor
reports: the wrench the tool exerts on the sensor, in the tool frame, about the sensor's
measuring origin, plus seeded white noise and a constant bias, sampled at 125 Hz. Gravity
compensation removes the weight of the tool and of a grasped payload.

Defaults and their source: signal noise 0.1 N and 0.005 N m (1 sigma), the FT 300 data sheet;
a residual bias after zeroing of 0.02 N and 0.001 N m (1 sigma), a fifth of the noise, because the
sensor is zeroed before every demonstration; 125 Hz, the UR5's RTDE rate used by the paper.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.sim import _quat

__all__ = ["SensorModel", "GRAVITY_MPS2"]

GRAVITY_MPS2 = 9.81


@dataclasses.dataclass(frozen=True)
class SensorModel:
    """Noise and bias of the simulated FT 300 (see the module docstring for the sources).

    Parameters
    ----------
    noise_force_N, noise_torque_Nm : float
        Standard deviation of the white noise added to every sample.
    bias_force_N, bias_torque_Nm : float
        Standard deviation of the constant bias drawn once per recording from the seed.
    """

    noise_force_N: float = 0.1
    noise_torque_Nm: float = 0.005
    bias_force_N: float = 0.02
    bias_torque_Nm: float = 0.001

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"SensorModel.{field.name} must be finite and >= 0, got {value}")

    @classmethod
    def ideal(cls) -> SensorModel:
        """A noise- and bias-free sensor (for tests of the physics itself)."""
        return cls(0.0, 0.0, 0.0, 0.0)


def gravity_wrench(
    mass_kg: float, com_in_sensor_m: np.ndarray, rotation_tool: np.ndarray
) -> np.ndarray:
    """Wrench of a mass's weight on the sensor, tool frame: ``F = R^T m g``, ``T = c x F``."""
    force = rotation_tool.T @ np.array([0.0, 0.0, -mass_kg * GRAVITY_MPS2])
    return np.concatenate([force, _quat.cross(com_in_sensor_m, force)])
