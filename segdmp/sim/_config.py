"""What a cell is made of: one frozen, validated value, recorded in every Demonstration.

:class:`CellConfig` holds everything that decides a cell: the task (which workpieces), where the
goal fixture is, the physics rate, the sensor and grasp models, the arm's joint gains, the seed
of the sensor noise, and whether the arm's visual meshes are loaded. ``Cell(config)`` builds
that world; :meth:`CellConfig.to_dict` is stored as ``metadata["cell"]`` of every recording made
by :func:`segdmp.sim.teach` and :func:`segdmp.sim.execute`, and :meth:`CellConfig.from_metadata`
rebuilds it, also from recordings made before the key existed (their ``task``,
``goal_offset_m``, ``goal_yaw_rad``, ``physics_hz``, ``sensor`` and ``grasp_force_limit_N``).

Every value is range-checked once, here: a recording's metadata is input like any other, and a
``physics_hz`` of 25 MHz would make a replay run for days.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from segdmp.sim._grasp import GraspModel
from segdmp.sim._robot import CONTROL_HZ
from segdmp.sim._sensor import SensorModel
from segdmp.sim._workpieces import WORKPIECES

__all__ = [
    "CellConfig",
    "CellConfigError",
    "JointGains",
    "TEACHING_GAINS",
    "EXECUTION_GAINS",
    "MAX_GOAL_OFFSET_M",
    "MAX_PHYSICS_HZ",
    "BULLET_CONTACT_BREAKING_THRESHOLD_M",
    "CONTACT_BREAKING_THRESHOLD_M",
    "recorded_contact_threshold_m",
]

MAX_GOAL_OFFSET_M = 0.2
"""Largest shift of the goal fixture along each axis: the bench in front of the robot."""
MAX_PHYSICS_HZ = 2000
"""Fastest physics rate accepted (16 substeps per control tick; 500 Hz is the default)."""
MAX_GAIN = 1e5
"""Largest joint gain accepted (N m/rad and N m s/rad; the stiffest preset uses 6000)."""
BULLET_CONTACT_BREAKING_THRESHOLD_M = 0.02
"""Bullet's own contact breaking threshold (see :class:`CellConfig`): the cell of recordings
without the key, and of the shipped datasets ``insertion-v1`` and ``pick-place-v1``."""
CONTACT_BREAKING_THRESHOLD_M = 0.001
"""The cell's contact breaking threshold, below the parts' features (clearances of 0.15-0.5 mm,
chamfers of 0.3-1 mm are the scale; a part sliding at 500 mm/s moves 1 mm a 500 Hz step): with
it a contact found on a chamfer is let go once the part has slid past it (see
:class:`CellConfig`)."""


def recorded_contact_threshold_m(record: Mapping[str, Any]) -> Any:
    """The ``contact_breaking_threshold_m`` a record names (a cell's :meth:`CellConfig.to_dict`,
    a report, a Table II file): Bullet's own when it names none, as everything recorded before
    the key existed was made with it (unchecked; :class:`CellConfig` checks the value)."""
    return record.get("contact_breaking_threshold_m", BULLET_CONTACT_BREAKING_THRESHOLD_M)


class CellConfigError(ValueError):
    """A cell configuration value is missing, unknown or out of range (the message names it)."""


def _numbers(value: Any, key: str, count: int) -> tuple[float, ...]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (Sequence, np.ndarray)):
        raise CellConfigError(f"cell config: '{key}' = {value!r}: expected {count} numbers")
    if len(value) != count:
        raise CellConfigError(
            f"cell config: '{key}' = {list(value)!r}: expected {count} numbers, got {len(value)}"
        )
    out = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, (int, float, np.integer, np.floating)):
            raise CellConfigError(f"cell config: '{key}' = {list(value)!r}: not all numbers")
        if not math.isfinite(item):
            raise CellConfigError(f"cell config: '{key}' = {list(value)!r}: not all finite")
        out.append(float(item))
    return tuple(out)


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise CellConfigError(f"cell config: '{key}' = {value!r}: expected a number")
    if not math.isfinite(value):
        raise CellConfigError(f"cell config: '{key}' = {value!r}: must be finite")
    return float(value)


def _integer(value: Any, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, (float, np.floating)) and math.isfinite(value) and value == int(value):
            return int(value)
        raise CellConfigError(f"cell config: '{key}' = {value!r}: expected an integer")
    return int(value)


@dataclasses.dataclass(frozen=True)
class JointGains:
    """The arm's joint PD gains, ``tau = Kp (q_ref - q) + Kd (qd_ref - qd) + g(q)``.

    Parameters
    ----------
    kp_Nm_per_rad : 6 floats
        Stiffness per joint (shoulder pan to wrist 3), N m/rad.
    kd_Nms_per_rad : 6 floats
        Damping per joint, N m s/rad.
    """

    kp_Nm_per_rad: tuple[float, ...]
    kd_Nms_per_rad: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("kp_Nm_per_rad", "kd_Nms_per_rad"):
            values = _numbers(getattr(self, name), f"gains.{name}", 6)
            for value in values:
                if not 0.0 < value <= MAX_GAIN:
                    raise CellConfigError(
                        f"cell config: 'gains.{name}' = {list(values)}: every gain must be in "
                        f"(0, {MAX_GAIN:g}]"
                    )
            object.__setattr__(self, name, values)


TEACHING_GAINS = JointGains(
    (6000.0, 6000.0, 3000.0, 500.0, 500.0, 300.0), (120.0, 120.0, 60.0, 10.0, 10.0, 6.0)
)
"""Joint gains while teaching: ~4.5 kN/m at the TCP and ~500 N m/rad at the wrist, so the
admittance loop through the arm's own stiffness stays stable in rigid contact."""
EXECUTION_GAINS = JointGains(
    (6000.0, 6000.0, 3000.0, 2000.0, 2000.0, 1000.0), (120.0, 120.0, 60.0, 14.0, 14.0, 10.0)
)
"""Joint gains for executing trajectories: the wrist four times stiffer, as a position-
controlled UR5 is; a soft wrist lets a peg landing on the rim tilt and walk into the bore."""


@dataclasses.dataclass(frozen=True)
class CellConfig:
    """Everything that decides one cell (see the module docstring).

    Parameters
    ----------
    task : str
        A workpiece / task name (:data:`segdmp.sim.TASKS`).
    goal_offset_m : 3 floats
        Shift of the goal fixture from its nominal place, base frame, each within +-0.2 m.
    goal_yaw_rad : float
        Turn of the goal fixture about the vertical, in [-pi, pi].
    physics_hz : int
        Physics rate: an integer multiple of 125 Hz (the control rate), at most 2000 Hz.
    sensor : SensorModel
        Noise and bias of the wrist F/T sensor.
    grasp : GraspModel
        How the gripper holds a part (stiff, or giving way above a force).
    gains : JointGains
        The arm's joint PD gains: :data:`TEACHING_GAINS` (the default) or
        :data:`EXECUTION_GAINS` (what :func:`segdmp.sim.execute` uses), or your own.
    seed : int
        Seeds the sensor's bias and noise, in [0, 2**63).
    visuals : bool
        Load the arm's visual meshes (only images need them).
    contact_breaking_threshold_m : float
        Bullet's contact breaking threshold, m: a contact point is kept from step to step
        (Bullet's persistent manifold) until its bodies move this far apart or along each
        other. Default :data:`CONTACT_BREAKING_THRESHOLD_M` (1 mm). Bullet's own 20 mm
        (:data:`BULLET_CONTACT_BREAKING_THRESHOLD_M`) is more than any feature of these parts:
        a point found while a part slid down a chamfer stays after the part has passed it and
        pushes back at a penetration the geometry does not have. A guarded replay of pipe seed 3
        taught with it is held that way at the bore's entry (``jammed`` about 1 mm deep, over
        40 N of contact) and seats with 1 mm (both in ``tests/test_sim_force_control.py``;
        ``bench/replay_success.py --contact-breaking-threshold-m`` measures every task). In
        [0.1 mm, 20 mm]; recorded in :meth:`to_dict` only when it is not Bullet's, so
        recordings made before the key existed read back as what they were.
    """

    task: str
    goal_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    goal_yaw_rad: float = 0.0
    physics_hz: int = 500
    sensor: SensorModel = SensorModel()
    grasp: GraspModel = GraspModel()
    gains: JointGains = TEACHING_GAINS
    seed: int = 0
    visuals: bool = False
    contact_breaking_threshold_m: float = CONTACT_BREAKING_THRESHOLD_M

    def __post_init__(self) -> None:
        if not isinstance(self.task, str) or self.task not in WORKPIECES:
            raise CellConfigError(
                f"cell config: 'task': unknown task {self.task!r}; choose one of "
                f"{', '.join(WORKPIECES)}"
            )
        offset = _numbers(self.goal_offset_m, "goal_offset_m", 3)
        if max(abs(v) for v in offset) > MAX_GOAL_OFFSET_M:
            raise CellConfigError(
                f"cell config: 'goal_offset_m' = {list(offset)} m moves the goal more than "
                f"{MAX_GOAL_OFFSET_M:g} m along an axis (each component must be within "
                f"+-{MAX_GOAL_OFFSET_M:g} m; metres, not millimetres)"
            )
        object.__setattr__(self, "goal_offset_m", offset)
        yaw = _number(self.goal_yaw_rad, "goal_yaw_rad")
        if abs(yaw) > math.pi:
            raise CellConfigError(
                f"cell config: 'goal_yaw_rad' = {yaw!r} rad: must be in [-pi, pi] rad "
                "(radians, not degrees)"
            )
        object.__setattr__(self, "goal_yaw_rad", yaw)
        hz = self.physics_hz
        if (
            isinstance(hz, bool)
            or not isinstance(hz, (int, float, np.integer, np.floating))
            or not math.isfinite(hz)
            or hz != int(hz)
            or int(hz) % int(CONTROL_HZ) != 0
            or not CONTROL_HZ <= hz <= MAX_PHYSICS_HZ
        ):
            raise CellConfigError(
                f"cell config: 'physics_hz' = {hz!r} Hz: must be an integer multiple of "
                f"{CONTROL_HZ:g} Hz from {CONTROL_HZ:g} to {MAX_PHYSICS_HZ} Hz"
            )
        object.__setattr__(self, "physics_hz", int(hz))
        for key, kind in (("sensor", SensorModel), ("grasp", GraspModel), ("gains", JointGains)):
            if not isinstance(getattr(self, key), kind):
                raise CellConfigError(
                    f"cell config: '{key}' = {getattr(self, key)!r}: expected a {kind.__name__}"
                )
        seed = _integer(self.seed, "seed")
        if not 0 <= seed < 2**63:
            raise CellConfigError(f"cell config: 'seed' = {seed}: must be in [0, 2**63)")
        object.__setattr__(self, "seed", seed)
        if not isinstance(self.visuals, (bool, np.bool_)):
            raise CellConfigError(f"cell config: 'visuals' = {self.visuals!r}: expected a bool")
        object.__setattr__(self, "visuals", bool(self.visuals))
        threshold = _number(self.contact_breaking_threshold_m, "contact_breaking_threshold_m")
        if not 1e-4 <= threshold <= BULLET_CONTACT_BREAKING_THRESHOLD_M:
            raise CellConfigError(
                f"cell config: 'contact_breaking_threshold_m' = {threshold!r} m: must be in "
                f"[0.0001, {BULLET_CONTACT_BREAKING_THRESHOLD_M:g}] m (metres, not millimetres)"
            )
        object.__setattr__(self, "contact_breaking_threshold_m", threshold)

    def replace(self, **changes: Any) -> CellConfig:
        """A copy with some fields replaced (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def substeps(self) -> int:
        """Physics steps per 125 Hz control tick."""
        return self.physics_hz // int(CONTROL_HZ)

    # -- serialisation --------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the form stored as ``metadata["cell"]`` (see :meth:`from_dict`)."""
        out = {
            "task": self.task,
            "goal_offset_m": list(self.goal_offset_m),
            "goal_yaw_rad": self.goal_yaw_rad,
            "physics_hz": self.physics_hz,
            "sensor": self.sensor.to_dict(),
            "grasp": self.grasp.to_dict(),
            "gains": {
                "kp_Nm_per_rad": list(self.gains.kp_Nm_per_rad),
                "kd_Nms_per_rad": list(self.gains.kd_Nms_per_rad),
            },
            "seed": self.seed,
            "visuals": self.visuals,
        }
        if self.contact_breaking_threshold_m != BULLET_CONTACT_BREAKING_THRESHOLD_M:
            out["contact_breaking_threshold_m"] = self.contact_breaking_threshold_m
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> CellConfig:
        """The config of :meth:`to_dict` output. Strict: an unknown key, a missing ``task`` or a
        bad value raises :class:`CellConfigError` naming the key; missing keys take defaults, but
        a missing ``contact_breaking_threshold_m`` is Bullet's (what :meth:`to_dict` leaves out)."""
        if not isinstance(data, Mapping):
            raise CellConfigError(f"cell config: expected a mapping, got {type(data).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise CellConfigError(
                f"cell config: unknown key(s) {', '.join(map(repr, unknown))}; known keys are "
                f"{', '.join(sorted(known))}"
            )
        if "task" not in data:
            raise CellConfigError("cell config: 'task' is missing")
        kwargs: dict[str, Any] = {k: v for k, v in data.items() if k not in _NESTED}
        kwargs["contact_breaking_threshold_m"] = recorded_contact_threshold_m(data)
        for key, kind in _NESTED.items():
            if key in data:
                kwargs[key] = _nested(kind, data[key], key)
        return cls(**kwargs)

    @classmethod
    def from_metadata(cls, metadata: Mapping[str, Any]) -> CellConfig:
        """The cell a recording was made in, from its ``metadata``.

        Uses ``metadata["cell"]`` (:meth:`from_dict`) when present; otherwise the keys that
        recordings carried before it: ``task``, ``goal_offset_m``, ``goal_yaw_rad``,
        ``physics_hz``, ``sensor``, ``grasp_force_limit_N`` and ``seed``, with the teaching
        gains for a taught demonstration and the execution gains for an execution
        (``metadata["source"] == "segdmp.sim.execute"``).
        """
        if not isinstance(metadata, Mapping):
            raise CellConfigError(f"metadata: expected a mapping, got {type(metadata).__name__}")
        if "cell" in metadata:
            return cls.from_dict(metadata["cell"])
        if "task" not in metadata:
            raise CellConfigError("metadata has neither 'cell' nor 'task': not made in the cell")
        kwargs: dict[str, Any] = {
            "task": metadata["task"],
            "contact_breaking_threshold_m": BULLET_CONTACT_BREAKING_THRESHOLD_M,
        }
        for key in ("goal_offset_m", "goal_yaw_rad", "physics_hz", "seed"):
            if key in metadata:
                kwargs[key] = metadata[key]
        if "sensor" in metadata:
            kwargs["sensor"] = _nested(SensorModel, metadata["sensor"], "sensor")
        if "grasp_force_limit_N" in metadata:
            kwargs["grasp"] = _nested(
                GraspModel, {"force_limit_N": metadata["grasp_force_limit_N"]}, "grasp"
            )
        if metadata.get("source") == "segdmp.sim.execute":
            kwargs["gains"] = EXECUTION_GAINS
        return cls(**kwargs)


_NESTED = {"sensor": SensorModel, "grasp": GraspModel, "gains": JointGains}


def _nested(kind: type, value: Any, key: str):
    """A nested config value from its dict, strictly (unknown and missing keys named)."""
    if isinstance(value, kind):
        return value
    if not isinstance(value, Mapping):
        raise CellConfigError(f"cell config: '{key}' = {value!r}: expected a mapping")
    fields = {f.name for f in dataclasses.fields(kind)}
    unknown = sorted(set(value) - fields)
    if unknown:
        raise CellConfigError(
            f"cell config: unknown key(s) {', '.join(f'{key}.{u}' for u in unknown)}; "
            f"'{key}' has {', '.join(sorted(fields))}"
        )
    if kind is JointGains and set(value) != fields:
        missing = sorted(fields - set(value))
        raise CellConfigError(f"cell config: '{key}' lacks {', '.join(missing)}")
    try:
        return kind(**value)
    except CellConfigError:
        raise
    except (TypeError, ValueError) as err:
        raise CellConfigError(f"cell config: '{key}': {err}") from err
