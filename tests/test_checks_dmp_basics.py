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


def _euler(t, total, alpha, delay, rate):
    v = np.ones_like(t)
    for k in range(t.size - 1):
        v[k + 1] = v[k] + (t[k + 1] - t[k]) * rate(t[k], total, alpha, delay)
    return v


def _eq6(t, total, alpha, delay):
    e = np.exp(alpha * (total + delay - t))
    return -alpha * e / (1 + e) ** 2


def test_canonical_reference_and_a_plain_implementation_pass():
    assert dmp_basics.check_canonical_euler(dmp_basics.reference_canonical_euler).passed
    plain = dmp_basics.check_canonical_euler(lambda t, T, a, d: _euler(t, T, a, d, _eq6))
    assert plain.passed, str(plain)


def test_canonical_euler_converges_to_the_closed_form():
    from segdmp.dmp import SigmoidalCanonical

    t = np.linspace(0.0, 3.0, 30001)
    v = dmp_basics.reference_canonical_euler(t, 2.0, 20.0, 0.3)
    closed = SigmoidalCanonical(20.0, 0.3).value(t, 2.0)
    assert np.max(np.abs(v - closed)) < 1e-3


def test_canonical_wrong_answers_fail_with_hints():
    check = dmp_basics.check_canonical_euler
    grows = check(lambda t, T, a, d: _euler(t, T, a, d, lambda *x: -_eq6(*x)))
    assert "grows" in grows.message
    no_delay = check(lambda t, T, a, d: _euler(t, T, a, d, lambda s, T, a, d: _eq6(s, T, a, 0.0)))
    assert "T + t_delay" in no_delay.message
    no_gain = check(lambda t, T, a, d: _euler(t, T, a, d, lambda *x: _eq6(*x) / x[2]))
    assert "twice" in no_gain.hint
