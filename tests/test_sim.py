"""Tests of the simulated UR5 cell (segdmp.sim): sensor, kinematics, teaching, replay."""

from __future__ import annotations

import json

import numpy as np
import pytest

from segdmp import quaternion, sim
from segdmp.data import Demonstration, Phase  # noqa: E402
from segdmp.dmp import ForceCoupling  # noqa: E402
from segdmp.sim import _robot  # noqa: E402
from segdmp.sim._admittance import Admittance, AdmittanceParameters  # noqa: E402
from segdmp.sim._cell import Cell  # noqa: E402
from segdmp.sim._config import CellConfig  # noqa: E402
from segdmp.sim._workpieces import workpiece_urdfs  # noqa: E402


@pytest.fixture(scope="module")
def usb_demo() -> Demonstration:
    return sim.teach("usb", seed=0)


def test_tasks_cover_every_workpiece_plus_pick_place_and_put_down():
    assert sim.TASKS == ("usb", "usb-b", "pipe", "ring", "square-peg", "pick-place", "put-down")


def test_list_tasks_prints_one_per_line(capsys):
    from segdmp.cli import main

    assert main(["teach", "--list-tasks"]) == 0
    assert capsys.readouterr().out.split() == list(sim.TASKS)


def test_unknown_task_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown task 'peg'"):
        sim.teach("peg")


def test_forward_kinematics_matches_pybullet():
    with Cell(CellConfig("usb", sensor=sim.SensorModel.ideal())) as cell:
        rng = np.random.default_rng(3)
        for _ in range(5):
            q = cell.q_home + rng.uniform(-0.4, 0.4, 6)
            cell.reset_arm(q)
            state = cell.client.getLinkState(cell.robot, cell.tcp_link, computeForwardKinematics=1)
            p, r, _ = _robot.forward_kinematics(q)
            np.testing.assert_allclose(p, state[4], atol=1e-7)
            q_pb = np.array([state[5][3], *state[5][:3]])
            q_pb /= np.linalg.norm(q_pb)  # pybullet's is unit to ~1e-8 only
            q_ours = quaternion.from_matrix(r)
            assert abs(abs(np.dot(q_pb, q_ours)) - 1.0) < 1e-12


def test_ik_reaches_target():
    p0, r0, _ = _robot.forward_kinematics(np.array([0.0, -1.5, 1.5, -1.6, -1.57, 0.0]))
    q = _robot.solve_ik(p0 + [0.02, -0.01, 0.03], r0, [0.0, -1.5, 1.5, -1.6, -1.57, 0.0], 20)
    p, r, _ = _robot.forward_kinematics(q)
    np.testing.assert_allclose(p, p0 + [0.02, -0.01, 0.03], atol=1e-7)
    np.testing.assert_allclose(r, r0, atol=1e-7)


def test_ft_at_rest_reads_tool_weight_then_zero_after_compensation():
    weight = _robot.TOOL_MASS_KG * 9.81
    with Cell(CellConfig("usb", sensor=sim.SensorModel.ideal())) as cell:
        _, r, _ = _robot.forward_kinematics(cell.joint_state()[0])
        raw = cell.read_wrench(r, compensate=False)
        compensated = cell.read_wrench(r)
    assert abs(np.linalg.norm(raw[:3]) - weight) < 0.05
    # tool pointing down: the weight acts along +z of the tool frame
    assert abs(raw[2] - weight) < 0.05
    assert np.linalg.norm(compensated[:3]) < 0.05
    assert np.linalg.norm(compensated[3:]) < 0.005


def test_ft_with_default_noise_averages_to_the_weight():
    with Cell(CellConfig("usb", seed=5)) as cell:
        _, r, _ = _robot.forward_kinematics(cell.joint_state()[0])
        samples = np.array([cell.read_wrench(r, compensate=False) for _ in range(125)])
    assert abs(samples[:, 2].mean() - _robot.TOOL_MASS_KG * 9.81) < 0.05
    assert 0.05 < samples[:, 2].std() < 0.2  # FT 300 signal noise 0.1 N


def test_admittance_is_the_exact_solution_for_a_constant_force():
    params = AdmittanceParameters(cutoff_hz=1e6, deadband_N=0.0, deadband_Nm=0.0)
    adm = Admittance(0.008, params)
    force = np.array([10.0, 0, 0, 0, 0, 0])
    x = 0.0
    for _ in range(100):
        x += adm.update(force)[0]
    t = 0.8
    m, d = params.mass_kg, params.damping_Nspm
    exact = 10.0 / d * (t - m / d * (1 - np.exp(-d * t / m)))
    # the input filter adds a (negligible here) lag of one sample at most
    assert abs(x - exact) < 10.0 / d * 0.008 + 1e-9
    assert abs(adm.velocity[0] - 10.0 / d) < 1e-3


def test_teaching_records_a_complete_demonstration(usb_demo):
    d = usb_demo
    assert d.metadata["task"] == "usb" and d.metadata["outcome"]["success"]
    assert np.allclose(np.diff(d.t_s), 1 / 125)
    for name in ("force_N", "torque_Nm", "linear_velocity_mps", "human_force_N", "phase"):
        assert getattr(d, name) is not None
    phases = set(np.unique(d.phase).tolist())
    assert {int(Phase.INITIAL_APPROACH), int(Phase.PICKUP), int(Phase.INSERTION)} <= phases
    ((start, end),) = d.insertion_intervals.tolist()
    assert np.all(d.phase[start:end] == Phase.INSERTION)
    assert d.gripper_command[start] == 1 and d.gripper_command[end + 10] == 0
    # the human pressed close before the insertion and open after it
    events = sim.gripper_events_of(d)
    assert [a for _, a in events] == ["close", "open"]


def test_human_force_and_ft_agree_in_free_space(usb_demo):
    d = usb_demo
    free = np.flatnonzero(d.phase == Phase.INITIAL_APPROACH)
    rot = quaternion.to_matrix(d.quaternion_wxyz[free])
    ft_base = np.einsum("nij,nj->ni", rot, d.force_N[free])
    error = np.linalg.norm(ft_base - d.human_force_N[free], axis=1)
    peak = np.max(np.linalg.norm(d.human_force_N[free], axis=1))
    assert peak > 3.0  # the human really pushed
    assert np.sqrt(np.mean(error**2)) < 0.5  # noise 0.1 N x 3 plus the tool's inertia


def test_no_force_spike_when_the_gripper_closes_or_opens(usb_demo):
    # the hand's velocity is taken at one compliance centre: the centre's jump from the TCP to
    # the part's tip at the grasp (and back at the release) once gave 30-100 N kicks. What is
    # left is the release of a part pressed into its seat: over usb, pipe and ring seeds 0-3 the
    # largest wrist force in the 0.6 s after an event is 0.6-1.2 N, and 8.3 N in one sample at
    # this demonstration's release (the seat's reaction let go at once)
    d = usb_demo
    force = np.linalg.norm(d.force_N, axis=1)
    for time_s, _ in sim.gripper_events_of(d):
        k = int(round(time_s * 125))
        around = force[k : k + 75]
        assert around.max() < 10.0, (time_s, around.max())
        assert np.sort(around)[-2] < 3.0, (time_s, np.sort(around)[-2])  # one sample at most
        assert np.linalg.norm(d.human_force_N[k : k + 75], axis=1).max() < 8.0


def test_detent_profile_resists_then_clicks():
    detent = sim.Detent(crest_depth_m=0.010, peak_force_N=3.0, width_m=0.001)
    assert detent.resistance_N(0.0085) == 0.0
    assert detent.resistance_N(0.0095) == pytest.approx(1.5)
    assert detent.resistance_N(0.010) == pytest.approx(3.0)
    assert detent.resistance_N(0.0101) == 0.0 and detent.pull_in_N(0.0101) > 0.0
    assert detent.pull_in_N(0.0106) == 0.0
    # pushed through the ramp the sticking spring saturates at the resistance...
    anchor, force = None, 0.0
    for depth in np.linspace(0.0088, 0.0098, 200):
        force, anchor = detent.step(depth, anchor)
    assert force == pytest.approx(detent.resistance_N(0.0098))
    # ...and backing off 0.1 mm relaxes it: a released part is held, never pushed out
    back, _ = detent.step(0.0098 - 0.0001, anchor)
    assert 0.0 < back < force - 0.4
    relaxed, _ = detent.step(0.0098 - 0.001, anchor)
    assert relaxed <= 0.0
    with pytest.raises(ValueError, match="crest_depth_m > width_m"):
        sim.Detent(crest_depth_m=0.001, peak_force_N=3.0, width_m=0.002)


def test_usb_plug_clicks_in(usb_demo):
    d = usb_demo
    detent = sim.workpiece("usb").detent
    assert d.metadata["workpiece"]["detent"]["peak_force_N"] == detent.peak_force_N
    # the human feels the latch: the hand pushes harder in the ramp than in the free bore
    ((start, end),) = d.insertion_intervals.tolist()
    push = -d.human_force_N[start:end, 2]
    depth = d.position_m[start, 2] - d.position_m[start:end, 2]
    assert push.max() > detent.peak_force_N
    assert np.median(push[depth < 0.004]) < 0.5 * detent.peak_force_N


def test_same_seed_same_recording_bit_for_bit(usb_demo):
    again = sim.teach("usb", seed=0)
    assert again.equals(usb_demo)


def test_recording_survives_save_and_load(usb_demo, tmp_path):
    path = usb_demo.save(tmp_path / "demo.npz")
    assert Demonstration.load(path).equals(usb_demo)


@pytest.fixture(scope="module")
def usb_replay(usb_demo) -> sim.ExecutionOutcome:
    return sim.replay(usb_demo, force_control=False)


def test_replay_of_own_demonstration_succeeds(usb_replay):
    outcome = usb_replay
    assert outcome.success, outcome.to_dict()
    assert outcome.insertion_path_m.shape[1] == 3 and len(outcome.insertion_path_m) > 10
    assert outcome.recording is not None


def test_force_control_with_zero_gains_is_position_control(usb_demo, usb_replay):
    zero = sim.replay(usb_demo, force_control=ForceCoupling(gain_m_per_N=0.0, gain_rad_per_Nm=0.0))
    # same samples bit for bit; only the metadata records the (zero) controller
    same_meta = zero.recording.replace(metadata=usb_replay.recording.metadata)
    assert same_meta.equals(usb_replay.recording)


def test_force_control_replay_succeeds(usb_demo):
    outcome = sim.replay(usb_demo, force_control=ForceCoupling())
    assert outcome.success, outcome.to_dict()


def test_default_force_control_removes_force_at_the_original_goal(usb_demo, usb_replay):
    # usb seed 0: the stiff replay peaks at 37.5 N, the default execution at 27.6 N
    # (bench/replay_success.py prints the rate over many seeds)
    controlled = sim.replay(usb_demo, controller="force-control")
    assert controlled.success and usb_replay.success, controlled.to_dict()
    assert controlled.recording.metadata["controller"] == "force-control"
    assert controlled.peak_force_N < 0.85 * usb_replay.peak_force_N, (
        controlled.peak_force_N,
        usb_replay.peak_force_N,
    )


def test_force_control_outside_its_window_is_position_control(usb_demo, usb_replay):
    # a window after the trajectory ends: the controller never acts
    late = ForceCoupling(start_s=float(usb_demo.t_s[-1]) + 10.0)
    outcome = sim.replay(usb_demo, force_control=late)
    same_meta = outcome.recording.replace(metadata=usb_replay.recording.metadata)
    assert same_meta.equals(usb_replay.recording)


def test_execute_runs_a_dmp_pose_trajectory_like_a_replay(usb_demo, usb_replay):
    from segdmp.dmp import PoseTrajectory

    rollout = PoseTrajectory(
        t=usb_demo.t_s,
        positions=usb_demo.position_m,
        quaternions=usb_demo.quaternion_wxyz,
        velocities=usb_demo.linear_velocity_mps,
        angular_velocities=usb_demo.angular_velocity_radps,
    )
    outcome = sim.execute(rollout, sim.gripper_events_of(usb_demo), task="usb")
    assert np.array_equal(outcome.recording.position_m, usb_replay.recording.position_m)
    assert outcome.success


def test_replay_shifted_one_mm_sideways_fails_on_the_rim(usb_demo):
    offset = np.array(usb_demo.metadata["goal_offset_m"]) + [0.0, 0.001, 0.0]
    outcome = sim.replay(usb_demo, goal_offset_m=offset, force_control=False)
    assert not outcome.success
    assert outcome.failure in ("stuck_on_rim", "jammed", "force_limit"), outcome.to_dict()


def test_execute_rejects_bad_trajectories():
    t = np.arange(10) / 125
    pos = np.tile([0.4, 0.0, 0.3], (10, 1))
    quat = np.tile([0.0, 1.0, 0.0, 0.0], (10, 1))
    bad = pos.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        sim.execute((t, bad, quat), [], task="usb")
    with pytest.raises(ValueError, match="strictly increasing"):
        sim.execute((t[::-1], pos, quat), [], task="usb")
    with pytest.raises(ValueError, match="metres"):
        sim.execute((t, pos * 1000, quat), [], task="usb")
    with pytest.raises(ValueError, match="'close' or 'open'"):
        sim.execute((t, pos, quat), [(0.01, "grab")], task="usb")
    with pytest.raises(ValueError, match="metres"):
        sim.execute((t, pos, quat), [], task="usb", goal_offset_m=(5.0, 0, 0))


def test_workpiece_urdfs_in_assets_match_the_generator():
    from segdmp._paths import assets_dir

    folder = assets_dir() / "workpieces"
    for name, text in workpiece_urdfs().items():
        path = folder / name
        assert path.is_file(), f"{path} missing: run segdmp.sim.write_workpiece_urdfs()"
        assert path.read_text(encoding="utf-8") == text, f"{path} is stale"


@pytest.mark.slow
def test_same_seed_same_recording_in_a_child_process(usb_demo, tmp_path):
    import subprocess
    import sys

    out = tmp_path / "child.npz"
    code = f"from segdmp import sim; sim.teach('usb', seed=0).save({str(out)!r})"
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    assert Demonstration.load(out).equals(usb_demo)


def test_render_still_shows_the_cell():
    image = sim.render_still("usb", width=96, height=72)
    assert image.shape == (72, 96, 3) and image.dtype == np.uint8
    assert image.std() > 10  # not a blank canvas


def test_cli_teach_and_replay(tmp_path, capsys):
    from segdmp.cli import main

    out = tmp_path / "demo.npz"
    assert main(["teach", "--task", "usb", "--seed", "0", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["replay", str(out), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["success"] is True and result["failure"] is None


_MATRIX = [
    (task, seed)
    for task in ("usb", "usb-b", "pipe", "ring", "square-peg", "pick-place", "put-down")
    for seed in (0, 1, 2)
]


@pytest.mark.slow
@pytest.mark.parametrize(("task", "seed"), _MATRIX)
def test_every_task_replays_its_own_demonstration(task, seed):
    demo = sim.teach(task, seed=seed)
    assert demo.metadata["outcome"]["success"], demo.metadata["outcome"]
    outcome = sim.replay(demo)
    assert outcome.success, outcome.to_dict()


@pytest.mark.slow
def test_a_replay_that_presses_past_the_force_limit_fails_as_force_limit():
    # usb seed 5: the human pressed the plug in at over 100 N of contact before it gave way; the
    # stiff replay presses past the limit, and the cell stops it there
    demo = sim.teach("usb", seed=5)
    assert demo.metadata["outcome"]["peak_force_N"] > 100.0
    outcome = sim.replay(demo, force_control=False)
    assert outcome.failure == "force_limit", outcome.to_dict()
    assert outcome.force_limit_N > sim.PART_FORCE_LIMIT_N
    start, end = sim.insertion_window_of(demo)
    assert start - 0.5 <= outcome.force_limit_time_s <= end
    # the cell stopped there: nothing was recorded after the tick above the limit
    assert outcome.recording.t_s[-1] <= outcome.force_limit_time_s + 1e-9
    # eqs. 13-14 alone follow the recorded plunge into the rim as well; the replay's own
    # controller waits for the part instead and seats it well under the limit
    plain = sim.replay(demo, controller="force-control")
    assert plain.failure == "force_limit", plain.to_dict()
    default = sim.replay(demo)
    assert default.recording.metadata["controller"] == sim.REPLAY_CONTROLLER
    # (the guard holds the push near its 25 N stop; contact peaks move by newtons with the
    # last bit, so the bound is three quarters of the limit, not the 25 N seen here)
    assert default.success and default.peak_force_N < 0.75 * sim.PART_FORCE_LIMIT_N, (
        default.to_dict()
    )


@pytest.mark.slow
def test_the_human_lets_go_only_once_the_part_rests_on_the_seat():
    # insertion-v1 train demonstration 24: the ring clicked on, bounced off the seat and back
    # over the snap's crest; counting seated ticks that were not in a row, the human let go
    # with the ring 1.8 mm short of the seat
    demo = sim.teach(
        "ring", seed=599372, goal_offset_m=(0.005722, 0.016003, 0.0), goal_yaw_rad=-0.11813
    )
    outcome = demo.metadata["outcome"]
    assert outcome["success"], outcome
    assert abs(outcome["final_depth_mm"] - 20.0) < 0.5


@pytest.mark.slow
def test_pipe_shifted_one_mm_fails():
    demo = sim.teach("pipe", seed=0)
    offset = np.array(demo.metadata["goal_offset_m"]) + [0.0, 0.001, 0.0]
    outcome = sim.replay(demo, goal_offset_m=offset, force_control=False)
    assert outcome.failure in ("stuck_on_rim", "jammed", "force_limit"), outcome.to_dict()
