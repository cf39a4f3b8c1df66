"""The cell's configuration, its one episode loop, controllers, monitors and the registry."""

from __future__ import annotations

import ast
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp import quaternion, sim
from segdmp.data import Demonstration, Phase
from segdmp.sim import CellConfig, CellConfigError
from segdmp.sim._cell import TOOL_DOWN

_REPO = Path(__file__).resolve().parents[1]


# -- CellConfig -----------------------------------------------------------------------------------
_finite = st.floats(-1.0, 1.0, allow_nan=False)


@settings(deadline=None, max_examples=80)
@given(
    task=st.sampled_from(sim.TASKS),
    offset=st.tuples(_finite, _finite, _finite).map(lambda v: tuple(0.2 * x for x in v)),
    yaw=st.floats(-math.pi, math.pi),
    substeps=st.integers(1, 16),
    sensor=st.tuples(*[st.floats(0.0, 1.0)] * 4),
    limit=st.one_of(st.none(), st.floats(1e-3, 1e5)),
    seed=st.integers(0, 2**63 - 1),
    execution=st.booleans(),
    visuals=st.booleans(),
    contacts=st.one_of(
        st.just(sim.BULLET_CONTACT_BREAKING_THRESHOLD_M),
        st.floats(1e-4, sim.BULLET_CONTACT_BREAKING_THRESHOLD_M),
    ),
)
def test_cell_config_round_trips_through_json(
    task, offset, yaw, substeps, sensor, limit, seed, execution, visuals, contacts
):
    config = CellConfig(
        task,
        goal_offset_m=offset,
        goal_yaw_rad=yaw,
        physics_hz=125 * substeps,
        sensor=sim.SensorModel(*sensor),
        grasp=sim.GraspModel(limit),
        gains=sim.EXECUTION_GAINS if execution else sim.TEACHING_GAINS,
        seed=seed,
        visuals=visuals,
        contact_breaking_threshold_m=contacts,
    )
    stored = json.loads(json.dumps(config.to_dict()))
    assert CellConfig.from_dict(stored) == config
    assert CellConfig.from_metadata({"cell": stored, "task": "ignored"}) == config
    # Bullet's own threshold is not written, so older recordings' metadata is unchanged
    legacy = contacts == sim.BULLET_CONTACT_BREAKING_THRESHOLD_M
    assert ("contact_breaking_threshold_m" in stored) == (not legacy)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"physics_hz": 25_000_000}, r"'physics_hz' = 25000000 Hz: .*125 Hz from 125 to 2000 Hz"),
        ({"physics_hz": 300}, r"'physics_hz' = 300 Hz"),
        ({"physics_hz": True}, r"'physics_hz'"),
        ({"goal_offset_m": [10.0, 0.0, 0.0]}, r"'goal_offset_m' = \[10.0, 0.0, 0.0\] m .*0.2 m"),
        ({"goal_offset_m": [float("nan"), 0.0, 0.0]}, r"'goal_offset_m'.*not all finite"),
        ({"goal_offset_m": [0.0, 0.0]}, r"'goal_offset_m'.*expected 3 numbers, got 2"),
        ({"goal_offset_m": "0 0 0"}, r"'goal_offset_m'.*expected 3 numbers"),
        ({"goal_yaw_rad": 90.0}, r"'goal_yaw_rad' = 90.0 rad: must be in \[-pi, pi\]"),
        ({"goal_yaw_rad": float("inf")}, r"'goal_yaw_rad'.*finite"),
        ({"seed": -1}, r"'seed' = -1"),
        ({"seed": 1.5}, r"'seed' = 1.5: expected an integer"),
        ({"task": "juggle"}, r"unknown task 'juggle'"),
        ({"colour": "red"}, r"unknown key\(s\) 'colour'"),
        ({"sensor": {"noise_force_N": 1e9}}, r"'sensor'.*noise_force_N = 1000000000.0.*0 to 10 N"),
        ({"sensor": {"noise": 0.1}}, r"unknown key\(s\) sensor.noise"),
        ({"grasp": {"force_limit_N": -3}}, r"'grasp'.*force_limit_N = -3"),
        ({"gains": {"kp_Nm_per_rad": [1.0] * 6}}, r"'gains' lacks kd_Nms_per_rad"),
        ({"gains": {"kp_Nm_per_rad": [0.0] * 6, "kd_Nms_per_rad": [1.0] * 6}}, r"in \(0, 100000\]"),
        ({"visuals": "yes"}, r"'visuals' = 'yes': expected a bool"),
        ({"contact_breaking_threshold_m": 1.0}, r"'contact_breaking_threshold_m' = 1.0 m: .*0.02"),
        ({"contact_breaking_threshold_m": 0.0}, r"'contact_breaking_threshold_m' = 0.0 m"),
        ({"contact_breaking_threshold_m": "1 mm"}, r"'contact_breaking_threshold_m'.*number"),
    ],
)
def test_cell_config_from_dict_is_strict_and_names_the_key(change, message):
    data = {**CellConfig("usb").to_dict(), **change}
    with pytest.raises(CellConfigError, match=message):
        CellConfig.from_dict(data)


def test_a_cell_without_a_contact_breaking_threshold_is_bullets():
    # what to_dict leaves out, and every recording made before the key existed
    bullet = sim.BULLET_CONTACT_BREAKING_THRESHOLD_M
    assert sim.recorded_contact_threshold_m({"task": "usb"}) == bullet
    assert sim.recorded_contact_threshold_m({"contact_breaking_threshold_m": 0.003}) == 0.003
    assert CellConfig.from_dict({"task": "usb"}).contact_breaking_threshold_m == bullet
    assert CellConfig.from_metadata({"task": "usb"}).contact_breaking_threshold_m == bullet
    let_go = CellConfig("usb", contact_breaking_threshold_m=sim.CONTACT_BREAKING_THRESHOLD_M)
    assert CellConfig.from_dict(let_go.to_dict()) == let_go
    # the kit's cell lets go at 1 mm and says so in every recording
    assert CellConfig("usb") == let_go
    assert let_go.to_dict()["contact_breaking_threshold_m"] == sim.CONTACT_BREAKING_THRESHOLD_M
    # teach takes it beside the other cell fields, not beside a whole config
    with pytest.raises(ValueError, match="give either config= or contact_breaking_threshold_m"):
        sim.teach(config=let_go, contact_breaking_threshold_m=0.02)


def test_dataset_recipes_teach_in_bullets_cell_unless_they_say_otherwise(monkeypatch):
    # the shipped datasets were made there; their checksums hold only in that cell
    from segdmp.datasets import _generate

    taught = []
    monkeypatch.setattr(sim, "teach", lambda task, style=None, **kwargs: taught.append(kwargs))
    _generate._sim_teach("usb", seed=3)
    _generate._sim_teach("usb", seed=3, contact_breaking_threshold_m=0.005)
    assert taught == [
        {"seed": 3, "contact_breaking_threshold_m": sim.BULLET_CONTACT_BREAKING_THRESHOLD_M},
        {"seed": 3, "contact_breaking_threshold_m": 0.005},
    ]


def test_cell_config_needs_a_task():
    with pytest.raises(CellConfigError, match="'task' is missing"):
        CellConfig.from_dict({"physics_hz": 500})
    with pytest.raises(CellConfigError, match="neither 'cell' nor 'task'"):
        CellConfig.from_metadata({"source": "a pose log"})


def test_cell_config_from_the_metadata_of_a_shipped_demonstration():
    path = sorted((_REPO / "datasets" / "insertion-v1" / "test").glob("*.npz"))[0]
    meta = Demonstration.load(path).metadata
    config = CellConfig.from_metadata(meta)
    assert config == CellConfig.from_dict(meta["cell"])
    # a recording made before the "cell" key existed carries the same cell in its older keys
    older = {key: value for key, value in meta.items() if key != "cell"}
    assert CellConfig.from_metadata(older) == config
    assert config.task == meta["task"]
    assert list(config.goal_offset_m) == meta["goal_offset_m"]
    assert config.goal_yaw_rad == meta["goal_yaw_rad"]
    assert config.physics_hz == meta["physics_hz"]
    assert config.sensor == sim.SensorModel(**meta["sensor"])
    assert config.grasp == sim.GraspModel(meta["grasp_force_limit_N"])
    assert config.seed == meta["seed"]
    assert config.gains == sim.TEACHING_GAINS
    executed = CellConfig.from_metadata({"task": "usb", "source": "segdmp.sim.execute"})
    assert executed.gains == sim.EXECUTION_GAINS


def test_old_metadata_out_of_range_is_refused_with_the_key():
    meta = {"task": "usb", "physics_hz": 25_000_000, "source": "segdmp.sim.teach"}
    with pytest.raises(CellConfigError, match="'physics_hz' = 25000000 Hz"):
        CellConfig.from_metadata(meta)
    with pytest.raises(CellConfigError, match="'sensor'.*bias_force_N"):
        CellConfig.from_metadata({"task": "usb", "sensor": {"bias_force_N": float("nan")}})


# -- teaching and replay through the loop ---------------------------------------------------------
@pytest.fixture(scope="module")
def usb_demo() -> Demonstration:
    return sim.teach("usb", seed=0)


def test_every_recording_carries_its_cell(usb_demo):
    assert CellConfig.from_dict(usb_demo.metadata["cell"]) == CellConfig("usb", seed=0)
    outcome = sim.execute(usb_demo.slice(0, 50), [], task="usb")
    recorded = CellConfig.from_metadata(outcome.recording.metadata)
    assert recorded == CellConfig("usb", gains=sim.EXECUTION_GAINS)


def test_ground_truth_labels_are_the_ones_taught_before_the_loop(usb_demo):
    # the phases and the insertion interval of usb seed 0, as the teaching loop labelled them
    # before teaching and execution shared one loop
    assert usb_demo.insertion_intervals.tolist() == [[1590, 1921]]
    changes = np.flatnonzero(np.diff(usb_demo.phase)) + 1
    assert [(int(k), Phase(int(usb_demo.phase[k]))) for k in changes] == [
        (347, Phase.PICKUP),
        (918, Phase.INSERTION_APPROACH),
        (1590, Phase.INSERTION),
        (1921, Phase.RETRACTION),
    ]
    assert usb_demo.n_samples == 2449


def test_replay_restores_the_sensor_and_grasp_models_of_teaching(monkeypatch):
    sensor = sim.SensorModel(0.3, 0.02, 0.05, 0.002)
    grasp = sim.GraspModel(60.0)
    demo = sim.teach("usb", seed=2, sensor=sensor, grasp=grasp, physics_hz=250)
    built: list[CellConfig] = []
    real_cell = sim._execute.Cell

    def spy(config):
        built.append(config)
        return real_cell(config)

    monkeypatch.setattr(sim._execute, "Cell", spy)
    outcome = sim.replay(demo.slice(0, 200))
    (config,) = built
    assert (config.sensor, config.grasp, config.physics_hz) == (sensor, grasp, 250)
    assert config.gains == sim.EXECUTION_GAINS
    assert CellConfig.from_metadata(outcome.recording.metadata) == config


def test_run_episode_needs_one_outcome_monitor():
    with sim.Cell("usb") as cell, pytest.raises(ValueError, match="exactly one OutcomeMonitor"):
        sim.run_episode(cell, sim.HumanTeacher(sim.DemonstratorStyle(), np.random.default_rng()))


def test_protective_stop_ends_the_episode_on_a_collision():
    # straight down through the fixture: the robot hits it and the cell stops
    with sim.Cell("usb") as cell:
        fixture = cell.fixture_position_m
    t = np.arange(500) / 125
    start = fixture + [0.0, 0.0, 0.10]
    pos = start + np.outer(np.minimum(t / 2.0, 1.0), [0.0, 0.0, -0.2])
    quat = np.tile([0.0, 1.0, 0.0, 0.0], (500, 1))
    outcome = sim.execute((t, pos, quat), [], task="usb")
    assert outcome.failure == "collision"
    assert outcome.recording.n_samples < 500


# -- controllers ----------------------------------------------------------------------------------
HALF_SPEED = '''
"""A controller in one file: replay the recorded path at half its speed."""

from segdmp import sim


class HalfSpeed:
    """Follow the recorded path at half speed (every pose for two ticks)."""

    def __init__(self, reference):
        self.reference = reference
        self.k = 0
        self.n = 2 * len(reference.t_s) + 62  # then hold the last pose for 0.5 s

    def reset(self, cell):
        return sim.TrajectoryTracker(self.reference).reset(cell)  # rest at the first pose

    def done(self):
        return self.k >= self.n

    def act(self, observation):
        ref = self.reference
        i = min(self.k // 2, len(ref.t_s) - 1)
        t_s = ref.t_s[0] + self.k / 2 / 125.0  # how far along the recorded clock we are
        pressed = [event.closes for event in ref.gripper_events if event.t_s <= t_s + 1e-9]
        self.k += 1
        return sim.Command(
            ref.position_m[i], ref.rotation[i], gripper_closed=pressed[-1] if pressed else None
        )


sim.register_controller("half-speed", HalfSpeed, replace=True)
'''


def test_a_controller_in_one_file_runs_through_segdmp_replay(usb_demo, tmp_path):
    plugin = tmp_path / "half_speed.py"
    plugin.write_text(HALF_SPEED, encoding="utf-8")
    demo_path = usb_demo.save(tmp_path / "demo.npz")
    command = [sys.executable, "-m", "segdmp", "replay", str(demo_path), "--plugin", str(plugin)]
    listed = subprocess.run([*command, "--list-controllers"], capture_output=True, text=True)
    assert listed.returncode == 0, listed.stderr
    names = [line.split()[0] for line in listed.stdout.splitlines()]
    assert {"track", "force-control", "half-speed"} <= set(names)
    runs = {}
    for name in ("track", "half-speed"):
        result = subprocess.run(
            [*command, "--controller", name, "--json"], capture_output=True, text=True
        )
        assert result.returncode in (0, 1), result.stderr
        runs[name] = json.loads(result.stdout)
    assert runs["track"]["success"] and runs["half-speed"]["success"], runs
    # the recorded clock at half speed: twice the demonstration, plus the 0.5 s hold
    seconds = usb_demo.duration_s
    assert runs["half-speed"]["duration_s"] == pytest.approx(2 * seconds + 0.5, abs=0.02)
    assert runs["track"]["duration_s"] == pytest.approx(seconds + 0.5, abs=0.02)


def test_replay_refuses_an_unknown_controller_and_a_broken_plugin(usb_demo, tmp_path, capsys):
    from segdmp.cli import main

    demo_path = usb_demo.save(tmp_path / "demo.npz")
    assert main(["replay", str(demo_path), "--controller", "nope"]) == 2
    assert "'nope' is not registered; registered: " in capsys.readouterr().err
    broken = tmp_path / "broken.py"
    broken.write_text("raise RuntimeError('half-written')\n", encoding="utf-8")
    assert main(["replay", str(demo_path), "--plugin", str(broken)]) == 2
    assert "--plugin" in capsys.readouterr().err
    # a searching controller is force control: it cannot replay stiffly
    stiff_search = ["--no-force-control", "--controller", "spiral-search"]
    assert main(["replay", str(demo_path), *stiff_search]) == 2
    assert "cannot run with force_control=False" in capsys.readouterr().err


def test_register_controller_checks_its_input():
    with pytest.raises(ValueError, match="already registered"):
        sim.register_controller("track", sim.TrajectoryTracker)
    with pytest.raises(ValueError, match="lower-case letters"):
        sim.register_controller("Bad Name", sim.TrajectoryTracker)
    with pytest.raises(ValueError, match="must be callable"):
        sim.register_controller("not-callable", 3)
    with pytest.raises(ValueError, match="unknown controller 'nope'"):
        sim.controller_factory("nope")


def test_the_trackers_satisfy_the_protocol(usb_demo):
    reference = sim.ReferenceTrajectory.of(usb_demo, sim.gripper_events_of(usb_demo))
    for name, factory in sim.CONTROLLERS.items():
        assert isinstance(factory(reference), sim.Controller), name
    assert isinstance(sim.HumanTeacher(sim.DemonstratorStyle(), None), sim.Controller)
    assert isinstance(sim.OutcomeMonitor(), sim.Monitor)
    assert isinstance(sim.GroundTruthLabels(), sim.Monitor)


# -- command line: bad input at parse time --------------------------------------------------------
@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--goal-offset-mm", "nan", "0", "0"],
            "must be a finite number in [-200, 200] mm, got nan",
        ),
        (["--goal-offset-mm", "1e9", "0", "0"], "in [-200, 200] mm, got 1e9"),
        (
            ["--goal-yaw-deg", "1e6"],
            "--goal-yaw-deg must be a finite number in [-180, 180] degrees",
        ),
        (["--seed", "-3"], "--seed must be in [0, 9223372036854775807], got -3"),
    ],
)
def test_teach_refuses_bad_numbers_at_parse_time(argv, message, capsys):
    from segdmp.cli import main

    with pytest.raises(SystemExit) as exit_info:
        main(["teach", "--task", "usb", "--out", "x.npz", *argv])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


def test_teach_refuses_an_unwritable_out_before_teaching(monkeypatch, capsys):
    from segdmp.cli import main

    def never(*args, **kwargs):
        raise AssertionError("taught before checking --out")

    monkeypatch.setattr(sim, "teach", never)
    assert main(["teach", "--task", "usb", "--out", "/proc/x.npz"]) == 2
    assert "--out /proc/x.npz: cannot write there" in capsys.readouterr().err


def test_replay_of_metadata_out_of_range_is_a_clear_error(usb_demo, tmp_path, capsys):
    from segdmp.cli import main

    meta = {k: v for k, v in usb_demo.metadata.items() if k != "cell"}
    fast = usb_demo.replace(metadata={**meta, "physics_hz": 25_000_000})
    path = fast.save(tmp_path / "fast.npz")
    assert main(["replay", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: metadata: cell config: 'physics_hz' = 25000000 Hz" in err


# -- one implementation --------------------------------------------------------------------------
def test_the_simulator_has_no_quaternion_code_of_its_own():
    """segdmp.quaternion is the one implementation; sim keeps only pybullet's order helpers."""
    assert not (_REPO / "segdmp" / "sim" / "_quat.py").exists()
    allowed = {"_wxyz_of_xyzw", "_xyzw_of_wxyz"}
    quaternion_names = {
        "multiply", "to_matrix", "from_matrix", "exp", "log", "slerp", "from_rotation_vector",
        "rotation_vector_of_matrix", "rpy_matrix", "rpy_to_matrix", "rpy_of", "to_rpy",
        "conjugate", "normalize", "from_axis_angle",
    }  # fmt: skip
    for folder in ("sim", "viz"):
        for path in sorted((_REPO / "segdmp" / folder).glob("*.py")):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                if isinstance(node, ast.FunctionDef) and node.name not in allowed:
                    name = node.name.lstrip("_")
                    assert name not in quaternion_names and "quat" not in name, (
                        f"{path.name} defines {node.name}: use segdmp.quaternion"
                    )


# -- where an insertion ends ----------------------------------------------------------------------
def test_the_insertion_end_rule_and_the_hold_are_checked_and_stored_only_when_set():
    with pytest.raises(ValueError, match="insertion_end must be one of release, seated"):
        sim.GroundTruthLabels("gripper")
    with pytest.raises(ValueError, match="insertion_end must be one of"):
        sim.teach("usb", insertion_end="contact")
    with pytest.raises(ValueError, match="hold_in_hole_s = 11"):
        sim.DemonstratorStyle(hold_in_hole_s=11.0)
    assert "hold_in_hole_s" not in sim.DemonstratorStyle().to_dict()
    assert sim.DemonstratorStyle(hold_in_hole_s=2.0).to_dict()["hold_in_hole_s"] == 2.0


@pytest.mark.slow
def test_a_human_who_holds_the_seated_part_ends_the_insertion_before_the_release():
    style = sim.DemonstratorStyle(hold_in_hole_s=2.0)
    seated = sim.teach("usb", seed=1, style=style, insertion_end="seated")
    released = sim.teach("usb", seed=1, style=style)
    assert seated.metadata["outcome"]["success"], seated.metadata["outcome"]
    assert seated.metadata["insertion_end"] == "seated" and "insertion_end" not in released.metadata
    assert seated.metadata["style"]["hold_in_hole_s"] == 2.0
    # the same teaching, labelled two ways
    np.testing.assert_array_equal(seated.force_N, released.force_N)
    ((start, end),) = seated.insertion_intervals.tolist()
    ((start_r, release),) = released.insertion_intervals.tolist()
    assert start == start_r
    assert released.gripper_command[release - 1] == 1 and released.gripper_command[release] == 0
    # the insertion ended when the plug came to rest, at least the 2 s hold before the release
    assert release - end >= 2.0 * 125
    assert np.all(seated.phase[start:end] == Phase.INSERTION)
    assert seated.phase[end] != Phase.INSERTION


# -- the part's tilt in the pads ------------------------------------------------------------------
def test_a_tilted_grasp_turns_the_part_about_the_axis_between_the_pads():
    from types import SimpleNamespace

    from segdmp.sim._bullet import _wxyz_of_xyzw
    from segdmp.sim._grasp import Gripper

    piece = sim.workpiece("usb")
    upright_rel = np.array([0.001, 0.002, 0.03])
    measured = quaternion.from_matrix(TOOL_DOWN.T)  # the part upright under a tool pointing down
    seated = {}
    for tilt in (0.0, 0.05):
        fake = SimpleNamespace(
            model=sim.GraspModel(20.0, tilt_rad=tilt), _cell=SimpleNamespace(piece=piece)
        )
        pos, orn = Gripper._seat_in_pads(fake, upright_rel, measured[[1, 2, 3, 0]])
        seated[tilt] = (np.asarray(pos), quaternion.to_matrix(_wxyz_of_xyzw(orn)))
    (p0, r0), (p1, r1) = seated[0.0], seated[0.05]
    turn = quaternion.to_matrix(quaternion.exp([0.05, 0.0, 0.0]))
    # centred between the pads, then turned about the tool's x through the pads' centre
    assert p0[0] == 0.0
    np.testing.assert_allclose(p1, turn @ p0, atol=1e-15)
    np.testing.assert_allclose(r1, turn @ r0, atol=1e-12)
    angle = np.degrees(np.arccos(np.clip((np.trace(r0.T @ r1) - 1) / 2, -1, 1)))
    assert angle == pytest.approx(np.degrees(0.05))


def test_a_grasp_tilt_is_checked_and_stored_only_when_set():
    with pytest.raises(ValueError, match="GraspModel.tilt_rad = 0.2: must be a number of at most"):
        sim.GraspModel(tilt_rad=0.2)
    with pytest.raises(ValueError, match="GraspModel.tilt_rad"):
        sim.GraspModel(tilt_rad=float("nan"))
    assert sim.GraspModel(30.0).to_dict() == {"force_limit_N": 30.0}
    assert sim.GraspModel(tilt_rad=-0.01).to_dict() == {"force_limit_N": None, "tilt_rad": -0.01}
    config = CellConfig("usb", grasp=sim.GraspModel(tilt_rad=-0.01))
    assert CellConfig.from_dict(json.loads(json.dumps(config.to_dict()))) == config
