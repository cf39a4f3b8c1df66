"""Contact onset (segdmp.segment._contact): the threshold rule and the ground-truth force."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp import quaternion
from segdmp.data import Demonstration, DemonstrationError
from segdmp.segment._contact import contact_force_N, contact_onset

RATE_HZ = 125.0


def _demo(force_norm, grasp_index=0, t_s=None, quaternion_wxyz=None, human_force_N=None):
    n = len(force_norm)
    t = np.arange(n) / RATE_HZ if t_s is None else np.asarray(t_s, dtype=float)
    force = np.zeros((n, 3))
    force[:, 2] = force_norm
    gripper = np.zeros(n, dtype=np.int8)
    if grasp_index is not None:
        gripper[grasp_index:] = 1
    q = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)) if quaternion_wxyz is None else quaternion_wxyz
    return Demonstration(
        t_s=t,
        position_m=np.zeros((n, 3)),
        quaternion_wxyz=q,
        force_N=force,
        gripper_command=gripper,
        human_force_N=human_force_N,
    )


def _brute_force(t, norm, grasp, threshold, min_duration):
    """The definition read literally: every k, every later m."""
    for k in range(grasp, len(norm)):
        for m in range(k, len(norm)):
            if norm[m] <= threshold:
                break
            if t[m] - t[k] >= min_duration - 1e-9:
                return k
    return None


def test_sustained_rise_after_grasp_is_found():
    norm = np.zeros(300)
    norm[100:200] = 5.0
    assert contact_onset(_demo(norm, grasp_index=50), 3.0, 0.1) == 100


def test_force_before_the_grasp_is_ignored_but_a_run_through_it_counts_from_the_grasp():
    norm = np.zeros(300)
    norm[10:40] = 9.0  # pushing before the grasp
    norm[60:120] = 9.0  # still pushing when the gripper closes at 80
    assert contact_onset(_demo(norm, grasp_index=80), 3.0, 0.1) == 80


def test_short_spike_is_ignored_and_threshold_is_strict():
    norm = np.zeros(400)
    norm[100:105] = 20.0  # 32 ms spike
    norm[150:300] = 3.0  # exactly the threshold: not above
    norm[320:360] = 4.0
    assert contact_onset(_demo(norm), 3.0, 0.1) == 320


def test_run_cut_off_by_the_end_does_not_count():
    norm = np.zeros(200)
    norm[190:] = 10.0  # 72 ms left in the recording
    assert contact_onset(_demo(norm), 3.0, 0.1) is None
    assert contact_onset(_demo(norm), 3.0, 0.072) == 190


def test_zero_duration_takes_the_first_sample_above():
    norm = np.zeros(50)
    norm[[20, 30]] = 4.0
    assert contact_onset(_demo(norm), 3.0, 0.0) == 20


def test_duration_uses_time_not_sample_count():
    t = np.r_[np.arange(10) * 0.01, 0.09 + np.arange(1, 11) * 0.1]  # 100 Hz, then 10 Hz
    norm = np.zeros(20)
    norm[12:15] = 5.0  # three samples spanning 0.2 s
    assert contact_onset(_demo(norm, t_s=t), 3.0, 0.2) == 12


def test_bad_input_is_named():
    norm = np.zeros(20)
    with pytest.raises(ValueError, match="threshold_N"):
        contact_onset(_demo(norm), -1.0, 0.1)
    with pytest.raises(ValueError, match="min_duration_s"):
        contact_onset(_demo(norm), 1.0, float("nan"))
    with pytest.raises(DemonstrationError, match="never closes"):
        contact_onset(_demo(norm, grasp_index=None), 1.0, 0.1)
    bare = Demonstration(np.arange(3.0), np.zeros((3, 3)), np.tile([1.0, 0, 0, 0], (3, 1)))
    with pytest.raises(DemonstrationError, match="force_N"):
        contact_onset(bare, 1.0, 0.1)


@settings(deadline=None, max_examples=60)
@given(
    st.lists(st.sampled_from([0.0, 1.0, 2.5, 4.0, 8.0]), min_size=2, max_size=60),
    st.integers(0, 59),
    st.sampled_from([0.0, 0.008, 0.02, 0.05]),
)
def test_matches_the_definition(norms, grasp, min_duration):
    norm = np.asarray(norms)
    grasp = min(grasp, len(norm) - 1)
    demo = _demo(norm, grasp_index=grasp)
    want = _brute_force(demo.t_s, norm, grasp, 2.0, min_duration)
    assert contact_onset(demo, 2.0, min_duration) == want


def test_contact_force_removes_the_human_push_in_the_tool_frame():
    rng = np.random.default_rng(0)
    n = 40
    q = quaternion.normalize(rng.normal(size=(n, 4)))
    human_base = rng.normal(size=(n, 3)) * 5
    contact_base = rng.normal(size=(n, 3))
    to_tool = quaternion.conjugate(q)
    reading_tool = quaternion.rotate(to_tool, human_base + contact_base)
    demo = _demo(np.zeros(n), quaternion_wxyz=q, human_force_N=human_base).replace(
        force_N=reading_tool
    )
    np.testing.assert_allclose(
        contact_force_N(demo), quaternion.rotate(to_tool, contact_base), atol=1e-12
    )
    with pytest.raises(DemonstrationError, match="human_force_N"):
        contact_force_N(_demo(np.zeros(n)))


@pytest.mark.slow
def test_on_a_taught_usb_demonstration_the_reading_fires_on_a_push_the_contact_in_the_insertion():
    from segdmp import sim
    from segdmp.data import Phase

    demo = sim.teach("usb", seed=0)
    (start, stop), grasp = demo.insertion_intervals[0], int(np.argmax(demo.gripper_command))
    on_reading = contact_onset(demo, 2.0, 0.1)
    on_contact = contact_onset(demo.replace(force_N=contact_force_N(demo)), 2.0, 0.1)
    # the hand's push through the sensor fires long before any contact with the socket
    assert grasp <= on_reading < start and demo.phase[on_reading] != Phase.INSERTION
    # the workpiece's own force rises only inside the insertion (at the socket's latch)
    assert start <= on_contact < stop
    # in free space, carrying the plug, the sensor reads the hand's force
    carrying = demo.phase == Phase.INSERTION_APPROACH
    assert np.sqrt(np.mean(np.sum(contact_force_N(demo)[carrying] ** 2, axis=1))) < 1.0
