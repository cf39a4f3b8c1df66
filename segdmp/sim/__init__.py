"""segdmp.sim: a headless PyBullet UR5 assembly cell for kinesthetic teaching and replay.

The cell: a torque-controlled UR5 (from ``example-robot-data``) with a Robotiq FT 300 wrist
sensor and a 2F-85-sized box gripper; workpieces after the paper's Figs. 4-5 built from box
primitives (clearance fits of 0.15-0.5 mm); a simulated human who teaches by pushing the tool under
admittance control; a 125 Hz recorder into :class:`segdmp.data.Demonstration`; and execution of
pose trajectories with gripper events and the force P-controller of eqs. 13-14.

>>> from segdmp import sim
>>> demo = sim.teach("usb", seed=0)                # doctest: +SKIP
>>> sim.replay(demo).success                       # doctest: +SKIP
True

What a cell is made of is one value, :class:`CellConfig` (task, goal pose, physics rate, sensor
and grasp models, joint gains, seed, contact breaking threshold), recorded as
``metadata["cell"]`` of every recording; ``replay(demo)`` rebuilds the cell the demonstration
was taught in from it.

Every episode, taught or executed, runs in one loop, :func:`run_episode`: each 125 Hz tick a
:class:`Controller` turns an :class:`Observation` (joint state, TCP pose and twist, the F/T
reading) into a :class:`Command` (a TCP pose target, the gripper button, optionally a hand's
wrench on the tool); the loop solves the IK and steps the physics, :class:`Monitor` objects
watch the ground truth (:class:`OutcomeMonitor` the contact, peak force, path and collisions,
:class:`GroundTruthLabels` the task phases and the insertion), and the outcome is judged at the
end. The simulated human is one controller (:class:`HumanTeacher`), the trajectory tracker
another (:class:`TrajectoryTracker`), the force P-controller a wrapper around it
(:class:`ForceControlled`), optionally with an :class:`InsertionGuard` that slows the path's
clock while the part pushes back (``--controller guarded-force-control``). When an insertion
stalls on the rim, :class:`SpiralSearch` and :class:`TiltSearch` (``--controller
spiral-search`` / ``tilt-search``) search for the hole under force control on top of it
(:class:`StallDetector` says when).

Writing a controller
--------------------
A controller is any object with three methods; a *factory* makes one from the
:class:`ReferenceTrajectory` (``t_s``, ``position_m``, ``quaternion_wxyz``, ``rotation``,
``gripper_events``) it is to follow. Register the factory and replay with it::

    from segdmp import sim

    class Hover:
        '''Follow the path, but stay 5 mm above it.'''

        def __init__(self, reference):
            self.tracker = sim.TrajectoryTracker(reference)

        def reset(self, cell):          # before the first tick; returns the IK start (or None)
            return self.tracker.reset(cell)

        def done(self):                 # at the start of every tick
            return self.tracker.done()

        def act(self, observation):     # once per tick -> sim.Command
            command = self.tracker.act(observation)
            return sim.Command(command.position_m + [0.0, 0.0, 0.005], command.rotation,
                               gripper_closed=command.gripper_closed)

    sim.register_controller("hover", Hover)
    outcome = sim.replay(demo, controller="hover")

From the command line, put the class and the ``register_controller`` call in one file and run
``segdmp replay demo.npz --plugin hover.py --controller hover`` (``--list-controllers`` lists
the registered names; ``tests/test_sim_episode.py`` runs such a file). A command's ``rotation``
is a rotation matrix (``segdmp.quaternion.to_matrix`` of a ``[w, x, y, z]`` quaternion);
positions are metres in the robot base frame. The tracker presses the gripper at the start of
a tick, before it is sensed (its ``scheduled_gripper`` method); a command's
``gripper_closed`` takes effect after the tick was sensed.

Quaternions are ``[w, x, y, z]``; pybullet's ``[x, y, z, w]`` never leaves this package.
"""

from segdmp.sim._cell import Cell
from segdmp.sim._config import (
    BULLET_CONTACT_BREAKING_THRESHOLD_M,
    CONTACT_BREAKING_THRESHOLD_M,
    EXECUTION_GAINS,
    TEACHING_GAINS,
    CellConfig,
    CellConfigError,
    JointGains,
    recorded_contact_threshold_m,
)
from segdmp.sim._controllers import (
    CONTROLLERS,
    WINDOW_LEAD_S,
    ControllerFactory,
    ForceControlled,
    InsertionGuard,
    ReferenceTrajectory,
    TrajectoryTracker,
    controller_factory,
    filter_factor,
    force_controlled,
    force_loop_gain,
    force_ringing_N,
    guarded_force_control,
    register_controller,
    tcp_stiffness,
)
from segdmp.sim._episode import Command, Controller, Monitor, Observation, run_episode
from segdmp.sim._execute import (
    REPLAY_CONTROLLER,
    compliance_centre_in_tool,
    execute,
    gripper_events_of,
    insertion_window_of,
    replay,
)
from segdmp.sim._grasp import GraspModel
from segdmp.sim._human import DemonstratorStyle, HumanTeacher
from segdmp.sim._monitors import GroundTruthLabels, OutcomeMonitor
from segdmp.sim._outcome import FAILURES, PART_FORCE_LIMIT_N, ExecutionOutcome
from segdmp.sim._render import render_still
from segdmp.sim._search import (
    SpiralSearch,
    StallDetector,
    TiltSearch,
    guarded_spiral_search,
    guarded_tilt_search,
    spiral_offsets,
    spiral_search,
    tilt_search,
)
from segdmp.sim._sensor import SensorModel
from segdmp.sim._teach import teach
from segdmp.sim._workpieces import (
    WORKPIECES,
    Detent,
    Workpiece,
    workpiece,
    write_workpiece_urdfs,
)

TASKS: tuple[str, ...] = tuple(WORKPIECES)
"""Every task ``segdmp teach --task`` accepts: each workpiece, then pick-place and put-down."""

__all__ = [
    "TASKS",
    "FAILURES",
    "PART_FORCE_LIMIT_N",
    "Cell",
    "CellConfig",
    "CellConfigError",
    "BULLET_CONTACT_BREAKING_THRESHOLD_M",
    "CONTACT_BREAKING_THRESHOLD_M",
    "recorded_contact_threshold_m",
    "JointGains",
    "TEACHING_GAINS",
    "EXECUTION_GAINS",
    "Observation",
    "Command",
    "Controller",
    "Monitor",
    "run_episode",
    "HumanTeacher",
    "TrajectoryTracker",
    "ForceControlled",
    "InsertionGuard",
    "ReferenceTrajectory",
    "ControllerFactory",
    "CONTROLLERS",
    "register_controller",
    "controller_factory",
    "force_controlled",
    "guarded_force_control",
    "StallDetector",
    "SpiralSearch",
    "TiltSearch",
    "spiral_offsets",
    "spiral_search",
    "tilt_search",
    "guarded_spiral_search",
    "guarded_tilt_search",
    "tcp_stiffness",
    "filter_factor",
    "force_loop_gain",
    "force_ringing_N",
    "WINDOW_LEAD_S",
    "compliance_centre_in_tool",
    "OutcomeMonitor",
    "GroundTruthLabels",
    "DemonstratorStyle",
    "ExecutionOutcome",
    "GraspModel",
    "SensorModel",
    "Detent",
    "Workpiece",
    "WORKPIECES",
    "REPLAY_CONTROLLER",
    "execute",
    "gripper_events_of",
    "insertion_window_of",
    "render_still",
    "replay",
    "teach",
    "workpiece",
    "write_workpiece_urdfs",
]
