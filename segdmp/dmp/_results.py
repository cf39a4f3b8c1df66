"""Rollout results: plain frozen dataclasses of read-only arrays."""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["Trajectory", "PoseTrajectory"]


def _freeze(*arrays: np.ndarray) -> None:
    for arr in arrays:
        arr.setflags(write=False)


@dataclasses.dataclass(frozen=True, eq=False)
class Trajectory:
    """A rollout of a :class:`~segdmp.dmp.DMP` (or :class:`~segdmp.dmp.IjspeertDMP`).

    Attributes
    ----------
    t : (N,) array
        Sample times, s (the times asked for).
    y : (N, D) array
        Positions (in the demonstration's units, metres for Cartesian positions).
    velocities : (N, D) array
        Time derivatives of ``y`` (exact states of the integrator, not finite differences).
    """

    t: np.ndarray
    y: np.ndarray
    velocities: np.ndarray

    def __post_init__(self) -> None:
        _freeze(self.t, self.y, self.velocities)


@dataclasses.dataclass(frozen=True, eq=False)
class PoseTrajectory:
    """A rollout of a :class:`~segdmp.dmp.CartesianDMP` or :class:`~segdmp.dmp.QuaternionDMP`.

    Attributes
    ----------
    t : (N,) array
        Sample times, s.
    positions : (N, 3) array or None
        TCP positions, m (``None`` for a :class:`~segdmp.dmp.QuaternionDMP`).
    quaternions : (N, 4) array
        Unit quaternions ``[w, x, y, z]``, sign-continuous.
    velocities : (N, 3) array or None
        Linear velocities, m/s (``None`` for a :class:`~segdmp.dmp.QuaternionDMP`).
    angular_velocities : (N, 3) array
        Angular velocities in the base frame, rad/s.
    """

    t: np.ndarray
    positions: np.ndarray | None
    quaternions: np.ndarray
    velocities: np.ndarray | None
    angular_velocities: np.ndarray

    def __post_init__(self) -> None:
        _freeze(*(a for f in dataclasses.fields(self) if (a := getattr(self, f.name)) is not None))

    @property
    def poses(self) -> np.ndarray:
        """(N, 7) ``[x, y, z, qw, qx, qy, qz]`` (positions required)."""
        if self.positions is None:
            raise ValueError("poses: this trajectory has orientations only")
        return np.hstack([self.positions, self.quaternions])
