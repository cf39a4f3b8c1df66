"""The delta-rule checker of notebook 02: passes the reference, fails wrong answers usefully."""

from __future__ import annotations

import numpy as np

from segdmp.checks import dmp_basics


def test_reference_passes():
    result = dmp_basics.check_delta_rule(dmp_basics.reference_delta_rule_step)
    assert result.passed, str(result)
    assert str(result).startswith("PASSED")


def test_wrong_sign_fails_with_a_hint():
    result = dmp_basics.check_delta_rule(lambda w, yd, y, mu: w - mu * (yd - y))
    assert result.status == "failed"
    assert "wrong sign" in result.message


def test_missing_rate_and_change_only_fail():
    assert "learning rate" in dmp_basics.check_delta_rule(lambda w, yd, y, mu: w + (yd - y)).message
    assert "change only" in dmp_basics.check_delta_rule(lambda w, yd, y, mu: mu * (yd - y)).message


def test_in_place_update_is_reported():
    def in_place(w, yd, y, mu):
        w += mu * (yd - y)
        return w

    assert "changed its inputs" in dmp_basics.check_delta_rule(in_place).message


def test_stub_is_not_done_and_crash_is_a_failure():
    def stub(w, yd, y, mu):
        raise NotImplementedError()

    assert dmp_basics.check_delta_rule(stub).status == "not_done"
    crash = dmp_basics.check_delta_rule(lambda w, yd, y, mu: np.linalg.inv(w))
    assert crash.status == "failed" and "raised" in crash.message
