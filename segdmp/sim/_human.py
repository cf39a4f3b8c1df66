"""Kinesthetic teaching by a simulated human: a controller for :func:`segdmp.sim.run_episode`.

The human is a spring-damper hand (3000 N/m, 20 N s/m; 150 N m/rad, 0.5 N m s/rad) attached at
the compliance centre (the grasped part's leading point, else the TCP) and pulled along a
human-like path while the robot runs admittance control (:mod:`segdmp.sim._admittance`): the
F/T sensor feels the hand, and the robot yields. The path is built on the fly, as a person
watching the part would: minimum-jerk moves through waypoints (``s = 10 u^3 - 15 u^4 + 6 u^5``),
slower in the last centimetres before contact, random hesitations, a small physiological
tremor (8-12 Hz), visual re-aiming above the hole, a firm push during the insertion and a small
wiggle when it sticks. The human presses the gripper button to close and open.

:class:`HumanTeacher` is the controller: each tick it moves the hand one step along the path
(:class:`SimulatedHuman`), computes the hand's wrench on the tool (applied by the cell on every
physics step) and the pose the admittance law commands from the F/T reading.

The demonstrator's style (speed, smoothness, accuracy, push force, hesitation) is drawn from the
seed unless given, so one task has many different demonstrations.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator

import numpy as np

from segdmp import quaternion
from segdmp.data import Phase
from segdmp.sim import _robot
from segdmp.sim._admittance import Admittance
from segdmp.sim._cell import CONTROL_HZ, TOOL_DOWN, Cell
from segdmp.sim._episode import Command, Observation
from segdmp.sim._outcome import fold_angle
from segdmp.sim._robot import cross, rot_z

__all__ = ["DemonstratorStyle", "HumanTeacher", "SimulatedHuman", "minimum_jerk"]

HAND_STIFFNESS_NPM = 3000.0
HAND_DAMPING_NSPM = 20.0
HAND_ROT_STIFFNESS_NMPR = 150.0
HAND_ROT_DAMPING_NMSPR = 0.5
MAX_DURATION_S = 90.0
"""The human gives up pressing or lowering a part after this much time in the episode."""


@dataclasses.dataclass(frozen=True)
class DemonstratorStyle:
    """How a simulated human demonstrates.

    Parameters
    ----------
    speed : float
        Multiplies every move's speed (1 = 0.12 m/s mean transfer speed); 0.5 to 1.6.
    smoothness : float
        0 (shaky) to 1 (smooth): scales tremor and the number of hesitations.
    accuracy_m : float
        1-sigma error of the human's aim at the hole, after visual re-aiming, m.
    push_force_N : float
        How hard the human presses during the insertion.
    hesitation : float
        Probability of a pause before each move.
    hold_in_hole_s : float
        How long the human keeps the seated part pressed in the hole before letting go, s
        (0 to 10; default 0, and :meth:`random` never draws it): the insertion's end is then
        not the release (see :class:`segdmp.sim.GroundTruthLabels`, ``insertion_end``).
    """

    speed: float = 1.0
    smoothness: float = 0.7
    accuracy_m: float = 0.0001
    push_force_N: float = 8.0
    hesitation: float = 0.2
    hold_in_hole_s: float = 0.0

    def __post_init__(self) -> None:
        checks = {
            "speed": 0.2 <= self.speed <= 3.0,
            "smoothness": 0.0 <= self.smoothness <= 1.0,
            "accuracy_m": 0.0 <= self.accuracy_m <= 0.003,
            "push_force_N": 1.0 <= self.push_force_N <= 40.0,
            "hesitation": 0.0 <= self.hesitation <= 1.0,
            "hold_in_hole_s": 0.0 <= self.hold_in_hole_s <= 10.0,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(
                    f"DemonstratorStyle.{name} = {getattr(self, name)} is out of range"
                )

    def to_dict(self) -> dict[str, float]:
        """JSON-ready; ``hold_in_hole_s`` only when set (a recording without it stores what it
        stored before the field existed)."""
        out = dataclasses.asdict(self)
        if self.hold_in_hole_s == 0.0:
            del out["hold_in_hole_s"]
        return out

    @classmethod
    def random(cls, rng: np.random.Generator) -> DemonstratorStyle:
        """A style drawn from the ranges a class of students shows."""
        return cls(
            speed=float(rng.uniform(0.7, 1.4)),
            smoothness=float(rng.uniform(0.3, 1.0)),
            accuracy_m=float(rng.uniform(0.00003, 0.0002)),
            push_force_N=float(rng.uniform(6.0, 12.0)),
            hesitation=float(rng.uniform(0.0, 0.4)),
        )


def minimum_jerk(u: float) -> float:
    """``s(u) = 10 u^3 - 15 u^4 + 6 u^5`` for ``u`` in [0, 1] (zero velocity and acceleration
    at both ends)."""
    u = min(max(u, 0.0), 1.0)
    # rounding lifts the polynomial 1e-15 above 1 just below u = 1: clip (monotone, exact ends)
    return min(1.0, u * u * u * (10.0 + u * (-15.0 + 6.0 * u)))


class SimulatedHuman:
    """The hand's path as a generator, one target per control tick, reacting to the cell
    (it watches the part and the fixture: their true poses)."""

    def __init__(self, cell: Cell, style: DemonstratorStyle, rng: np.random.Generator) -> None:
        self.cell = cell
        self.style = style
        self.rng = rng
        self.dt = 1.0 / CONTROL_HZ
        self.phase = Phase.INITIAL_APPROACH
        self.button_closed = False
        q, _ = cell.joint_state()
        p, r, _ = _robot.forward_kinematics(q)
        self.hand_p = p.copy()
        self.hand_yaw = math.atan2(r[1, 0], r[0, 0])
        self.target_p = p.copy()
        self.target_yaw = self.hand_yaw
        # tremor: three 8-12 Hz components and two slow drift components, amplitude by style
        shaky = 1.0 - style.smoothness
        self._tremor = [
            (rng.uniform(8, 12), rng.uniform(0, 2 * np.pi, 3), 2e-5 + 6e-5 * shaky)
            for _ in range(3)
        ] + [(rng.uniform(0.3, 1.2), rng.uniform(0, 2 * np.pi, 3), 1e-4 * shaky) for _ in range(2)]
        self.t = 0.0
        self.wiggle_count = 0

    # -- what the hand pulls towards this tick ----------------------------------------------
    def hand_target(self) -> tuple[np.ndarray, np.ndarray]:
        offset = np.zeros(3)
        for freq, phases, amp in self._tremor:
            offset += amp * np.sin(2 * np.pi * freq * self.t + phases)
        return self.target_p + offset, rot_z(self.target_yaw) @ TOOL_DOWN

    # -- building blocks ------------------------------------------------------------------
    def _move(self, goal_p, goal_yaw, speed_mps: float, min_s: float = 0.4) -> Iterator[None]:
        start_p = self.target_p.copy()
        start_yaw = self.target_yaw
        goal_p = np.asarray(goal_p, dtype=np.float64)
        distance = float(np.linalg.norm(goal_p - start_p))
        turn = abs(goal_yaw - start_yaw)
        # minimum-jerk peak speed is 1.875 x the mean speed
        duration = max(min_s, distance / (speed_mps * self.style.speed), turn / 0.8)
        n = max(1, int(round(duration * CONTROL_HZ)))
        for k in range(1, n + 1):
            s = minimum_jerk(k / n)
            self.target_p = start_p + s * (goal_p - start_p)
            self.target_yaw = start_yaw + s * (goal_yaw - start_yaw)
            yield

    def _hold(self, seconds: float) -> Iterator[None]:
        for _ in range(max(1, int(round(seconds * CONTROL_HZ)))):
            yield

    def _maybe_hesitate(self) -> Iterator[None]:
        if self.rng.random() < self.style.hesitation:
            yield from self._hold(self.rng.uniform(0.2, 0.8))

    def _scatter(self, scale_m: float) -> np.ndarray:
        return self.rng.normal(0.0, scale_m, 3) * np.array([1.0, 1.0, 0.3])

    def _tcp(self) -> tuple[np.ndarray, np.ndarray]:
        q, _ = self.cell.joint_state()
        p, r, _ = _robot.forward_kinematics(q)
        return p, r

    # -- the demonstration -------------------------------------------------------------------
    def plan(self) -> Iterator[None]:
        cell, piece = self.cell, self.cell.piece
        yield from self._hold(self.rng.uniform(0.3, 0.8))
        # initial approach: above the part, yawed roughly like it
        part_pos, part_rot = cell.part_pose()
        grasp = part_pos + part_rot @ np.asarray(piece.grasp_in_part_m)
        grasp_yaw = self.rng.normal(0.0, math.radians(2.0))
        above = grasp + np.array([0, 0, 0.08]) + self._scatter(0.004)
        self.phase = Phase.INITIAL_APPROACH
        yield from self._maybe_hesitate()
        yield from self._move(above, grasp_yaw, 0.12)
        # pickup: descend (slowing), close, wait for the fingers, lift
        self.phase = Phase.PICKUP
        yield from self._maybe_hesitate()
        aim = grasp + np.array([*self.rng.normal(0, 0.0005, 2), self.rng.normal(0, 0.0005)])
        yield from self._move(aim + [0, 0, 0.02], grasp_yaw, 0.08)
        yield from self._move(aim, grasp_yaw, 0.02)
        yield from self._hold(self.rng.uniform(0.2, 0.5))
        self.button_closed = True
        yield from self._hold(0.6 + self.rng.uniform(0.1, 0.4))
        lift = self.target_p + np.array([0, 0, 0.08])
        yield from self._move(lift, self.target_yaw, 0.08)
        if piece.insertion:
            yield from self._insert()
            if self.style.hold_in_hole_s > 0.0:
                # keeps pressing the seated part (the hand stays at its push depth)
                yield from self._hold(self.style.hold_in_hole_s)
        else:
            yield from self._place()
        # retraction: let go of the push, open, lift away
        self.phase = Phase.RETRACTION
        tcp, _ = self._tcp()
        self.target_p = tcp.copy()
        yield from self._hold(self.rng.uniform(0.2, 0.4))
        self.button_closed = False
        yield from self._hold(0.6 + self.rng.uniform(0.1, 0.3))
        yield from self._move(self.target_p + [0, 0, 0.08], self.target_yaw, 0.06)
        yield from self._maybe_hesitate()
        home = np.array([0.40, 0.0, 0.30]) + self._scatter(0.01)
        yield from self._move(home, 0.0, 0.12)
        yield from self._hold(self.rng.uniform(0.3, 0.6))

    def _align(self, height_m: float, gain: float = 1.0) -> tuple[np.ndarray, float]:
        """Hand target that puts the part's leading point ``height_m`` above the entrance,
        re-aimed from what the human sees (the part's true pose), with the style's error."""
        cell = self.cell
        part_pos, part_rot = cell.part_pose()
        entrance = cell.fixture_position_m
        part_yaw = math.atan2(part_rot[1, 0], part_rot[0, 0])
        fixture_yaw = cell.goal_yaw_rad
        yaw_fix = fold_angle(fixture_yaw - part_yaw, cell.piece.insertion_symmetry_rad)
        tcp, _ = self._tcp()
        # rotating the tool about the TCP swings the part: aim after the rotation
        lever = part_pos - tcp
        rot = rot_z(yaw_fix)
        part_after = tcp + rot @ lever
        error = self._aim_error
        goal_tip = entrance + np.array([error[0], error[1], height_m])
        correction = goal_tip - part_after
        target = self.target_p + gain * np.array([correction[0], correction[1], 0.0])
        target[2] = tcp[2] + correction[2]
        return target, self.target_yaw + gain * yaw_fix

    def _insert(self) -> Iterator[None]:
        cell, piece = self.cell, self.cell.piece
        self.phase = Phase.INSERTION_APPROACH
        self._aim_error = self.rng.normal(0.0, self.style.accuracy_m, 2)
        yield from self._maybe_hesitate()
        target, yaw = self._align(0.03)
        yield from self._move(target + self._scatter(0.003), yaw, 0.12)
        target, yaw = self._align(0.008)
        yield from self._move(target, yaw, 0.05)
        # look closely and re-aim twice while hovering
        for _ in range(2):
            yield from self._hold(0.25)
            target, yaw = self._align(0.004)
            yield from self._move(target, yaw, 0.01, min_s=0.25)
        yield from self._hold(0.2)
        # slow descent into contact and through the insertion, pushing
        push = self.style.push_force_N / HAND_STIFFNESS_NPM
        bottom = self.target_p[2] - 0.004 - piece.seat_depth_m - push
        speed = 0.006 * self.style.speed
        last_depth, stall_ticks, seated_ticks = -1.0, 0, 0
        while self.cell.tick < MAX_DURATION_S * CONTROL_HZ:
            self.target_p = self.target_p.copy()
            self.target_p[2] = max(bottom, self.target_p[2] - speed * self.dt)
            yield
            rel, _ = cell.part_in_fixture()
            depth = -rel[2]
            if depth >= piece.seat_depth_m - 0.0002:
                seated_ticks += 1
                if seated_ticks > 0.3 * CONTROL_HZ:
                    break
                continue
            # the part bounced off the seat (a snap fit drives it there hard): it has to rest
            # there for 0.3 s in a row before the human lets go
            seated_ticks = 0
            if depth > last_depth + 0.0002:
                last_depth, stall_ticks = depth, 0
            else:
                stall_ticks += 1
            if stall_ticks > 0.4 * CONTROL_HZ and self.target_p[2] <= bottom + 1e-6:
                yield from self._wiggle()
                stall_ticks = 0
        yield from self._hold(0.2)

    def _wiggle(self) -> Iterator[None]:
        """Small circles and a little yaw when the insertion sticks, then re-aim."""
        self.wiggle_count += 1
        # ease off first: a part pressed hard into the rim cannot slide sideways
        tcp, _ = self._tcp()
        pressed_z = self.target_p[2]
        self.target_p = np.array([self.target_p[0], self.target_p[1], tcp[2] + 0.0003])
        yield from self._hold(0.15)
        centre = self.target_p.copy()
        yaw0 = self.target_yaw
        radius = 0.0003 + 0.0002 * self.rng.random()
        freq = self.rng.uniform(1.5, 3.0)
        n = int(round(1.0 * CONTROL_HZ))
        for k in range(n):
            angle = 2 * np.pi * freq * k / CONTROL_HZ
            ramp = min(1.0, k / 20, (n - k) / 20)
            self.target_p = centre + ramp * radius * np.array([np.cos(angle), np.sin(angle), 0.0])
            self.target_yaw = yaw0 + ramp * math.radians(0.3) * np.sin(angle * 0.7)
            yield
        self.target_p = centre
        self.target_yaw = yaw0
        target, yaw = self._align(0.0, gain=0.7)
        # re-aimed, press again (the insertion loop lowers the hand back to its push depth)
        self.target_p = np.array([target[0], target[1], max(centre[2] - 0.001, pressed_z)])
        self.target_yaw = yaw

    def _place(self) -> Iterator[None]:
        """Pick-place: lower the part gently onto the shelf; put-down: set it down firmly."""
        cell, piece = self.cell, self.cell.piece
        self.phase = Phase.OTHER
        self._aim_error = self.rng.normal(0.0, 0.001, 2)
        yield from self._maybe_hesitate()
        target, yaw = self._align(0.03)
        yield from self._move(target + self._scatter(0.003), yaw, 0.12)
        target, yaw = self._align(0.008)  # look again before setting it down
        yield from self._move(target, yaw, 0.05)
        gentle = piece.name == "pick-place"
        speed = (0.01 if gentle else 0.03) * self.style.speed
        push = (1.5 if gentle else self.style.push_force_N) / HAND_STIFFNESS_NPM
        bottom = None  # set at the touch: press ``push`` further, then stop
        while self.cell.tick < MAX_DURATION_S * CONTROL_HZ:
            self.target_p = self.target_p.copy()
            floor = -np.inf if bottom is None else bottom
            self.target_p[2] = max(floor, self.target_p[2] - speed * self.dt)
            yield
            touching = cell.contact_force_N(cell.part, cell.fixture) > 0 or (
                cell.contact_force_N(cell.part, cell.bench) > 0
            )
            if bottom is None and touching:
                bottom = self.target_p[2] - push
            if bottom is not None and self.target_p[2] <= bottom + 1e-9:
                break
        yield from self._hold(0.3)


class HumanTeacher:
    """The simulated human's hand on the tool, with the robot under admittance control.

    Parameters
    ----------
    style : DemonstratorStyle
    rng : numpy.random.Generator
        The demonstrator's randomness (path scatter, tremor, hesitations).

    The command of every tick: the pose the admittance law ``M v' + D v = F`` moves the
    compliance centre to (from the F/T reading at that centre, base frame), the hand's wrench,
    the human's gripper button and task phase.
    """

    def __init__(self, style: DemonstratorStyle, rng: np.random.Generator) -> None:
        self.style = style
        self._rng = rng
        self.human: SimulatedHuman | None = None

    @property
    def wiggle_count(self) -> int:
        """How often the human wiggled a stuck part."""
        return 0 if self.human is None else self.human.wiggle_count

    def reset(self, cell: Cell) -> None:
        self._cell = cell
        self.human = SimulatedHuman(cell, self.style, self._rng)
        self._admittance = Admittance(1.0 / CONTROL_HZ)
        q, _ = cell.joint_state()
        self._p_cmd, self._r_cmd, _ = _robot.forward_kinematics(q)
        self._plan = self.human.plan()
        self._prev_hand: tuple[np.ndarray, np.ndarray] | None = None  # last tick's hand pose
        return None

    def done(self) -> bool:
        """Move the hand's path on by one tick; True once the human has finished."""
        try:
            next(self._plan)
        except StopIteration:
            return True
        return False

    def act(self, observation: Observation) -> Command:
        cell, human = self._cell, self.human
        p, r, twist = observation.position_m, observation.rotation, observation.twist
        # compliance centre: the part's leading point when holding, else the TCP
        if cell.holding:
            part_pos, _ = cell.part_pose()
            centre_offset = r.T @ (part_pos - p)
        else:
            centre_offset = np.zeros(3)
        centre = p + r @ centre_offset
        centre_velocity = twist[:3] + cross(twist[3:], r @ centre_offset)
        hand_p, hand_r = human.hand_target()
        hand_centre = hand_p + hand_r @ centre_offset
        # the hand's own motion, at this tick's centre: the centre jumps from the TCP to
        # the part's tip at the grasp (and back at the release), which is no hand motion
        if self._prev_hand is None:
            hand_velocity = np.zeros(3)
        else:
            before = self._prev_hand[0] + self._prev_hand[1] @ centre_offset
            hand_velocity = (hand_centre - before) * CONTROL_HZ
        self._prev_hand = (hand_p, hand_r)
        force = HAND_STIFFNESS_NPM * (hand_centre - centre) + HAND_DAMPING_NSPM * (
            hand_velocity - centre_velocity
        )
        torque = (
            HAND_ROT_STIFFNESS_NMPR * quaternion.log(quaternion.from_matrix(hand_r @ r.T))
            - HAND_ROT_DAMPING_NMSPR * twist[3:]
        )
        # admittance: the wrench at the compliance centre, base frame
        wrench = observation.wrench
        force_base = r @ wrench[:3]
        sensor_origin = p - r @ _robot.TCP_IN_SENSOR_M
        torque_base = r @ wrench[3:] + cross(sensor_origin - centre, force_base)
        step = self._admittance.update(np.concatenate([force_base, torque_base]))
        centre_cmd = self._p_cmd + self._r_cmd @ centre_offset + step[:3]
        self._r_cmd = quaternion.to_matrix(quaternion.exp(step[3:])) @ self._r_cmd
        self._p_cmd = centre_cmd - self._r_cmd @ centre_offset
        human.t += 1.0 / CONTROL_HZ
        return Command(
            self._p_cmd,
            self._r_cmd,
            gripper_closed=human.button_closed,
            hand_force_N=force,
            hand_point_m=centre,
            hand_torque_Nm=torque,
            phase=human.phase,
        )
