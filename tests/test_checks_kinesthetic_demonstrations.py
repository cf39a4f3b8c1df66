"""The contact-onset checker of notebook 01: passes the reference, fails wrong answers usefully."""

from __future__ import annotations

import numpy as np

from segdmp.checks import kinesthetic_demonstrations as kd


def test_reference_passes():
    result = kd.check_contact_onset(kd.reference_contact_onset)
    assert result.passed, str(result)
    assert str(result).startswith("PASSED")


def test_cases_hold_their_constructed_answers():
    # the expected answers are written by hand; the library must agree with every one
    for case in kd.contact_onset_cases():
        got = kd.reference_contact_onset(case.demo, case.threshold_N, case.min_duration_s)
        assert got == case.expected, case.name


def _first_above(demo, threshold_N, min_duration_s, *, use_grasp=True, norm=True, strict=True):
    force = np.linalg.norm(demo.force_N, axis=1) if norm else np.abs(demo.force_N[:, 2])
    above = force > threshold_N if strict else force >= threshold_N
    start = int(np.argmax(demo.gripper_command == 1)) if use_grasp else 0
    hits = np.flatnonzero(above[start:])
    return int(hits[0]) + start if hits.size else None


def test_ignoring_the_duration_fails_on_the_spike():
    result = kd.check_contact_onset(_first_above)
    assert result.status == "failed"
    assert "spike" in result.message and "min_duration_s" in result.hint


def _with_duration(**options):
    def candidate(demo, threshold_N, min_duration_s):
        k = _first_above(demo, threshold_N, min_duration_s, **options)
        while k is not None:
            t = demo.t_s
            force = np.linalg.norm(demo.force_N, axis=1) if options.get("norm", True) else None
            if force is None:
                force = np.abs(demo.force_N[:, 2])
            above = force > threshold_N if options.get("strict", True) else force >= threshold_N
            m = k
            while m + 1 < len(t) and above[m + 1]:
                m += 1
            if t[m] - t[k] >= min_duration_s - 1e-9:
                return k
            later = np.flatnonzero(above[m + 1 :])
            k = int(later[0]) + m + 1 if later.size else None
        return None

    return candidate


def test_a_correct_independent_solution_passes():
    assert kd.check_contact_onset(_with_duration()).passed


def test_typical_mistakes_name_the_case_and_hint():
    no_grasp = kd.check_contact_onset(_with_duration(use_grasp=False))
    assert "before the grasp" in no_grasp.message and "grasp" in no_grasp.hint
    fz_only = kd.check_contact_onset(_with_duration(norm=False))
    assert "sideways" in fz_only.message and "norm" in fz_only.hint
    not_strict = kd.check_contact_onset(_with_duration(strict=False))
    assert "exactly at the threshold" in not_strict.message


def test_wrong_return_types_are_explained():
    as_time = kd.check_contact_onset(lambda demo, th, dur: 2.4)
    assert "type float" in as_time.message
    as_bool = kd.check_contact_onset(lambda demo, th, dur: True)
    assert as_bool.status == "failed" and "type bool" in as_bool.message


def test_stub_is_not_done_and_crash_is_a_failure():
    def stub(demo, threshold_N, min_duration_s):
        raise NotImplementedError()

    assert kd.check_contact_onset(stub).status == "not_done"
    crash = kd.check_contact_onset(lambda demo, th, dur: demo.no_such_field)
    assert crash.status == "failed" and "raised" in crash.message


def test_contact_force_reference_passes():
    result = kd.check_contact_force(kd.reference_contact_force)
    assert result.passed, str(result)


def test_contact_force_wrong_frame_and_wrong_sign_fail_with_hints():
    from segdmp import quaternion

    check = kd.check_contact_force
    assert "tool frame" in check(lambda q, reading, human: reading - human).message
    inverse = check(lambda q, r, h: quaternion.rotate(quaternion.conjugate(q), r) - h)
    assert "wrong way" in inverse.message
    assert "added" in check(lambda q, r, h: quaternion.rotate(q, r) + h).message
