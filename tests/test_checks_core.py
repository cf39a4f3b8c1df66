"""The checker machinery: pass, failure with a hint, a stub reported as not done, a crash."""

from segdmp.checks import CheckResult, Mismatch, checker


@checker("double")
def check_double(candidate):
    if candidate(2) != 4:
        raise Mismatch(f"double(2) returned {candidate(2)!r}, expected 4", "multiply by 2")
    return "double(2) == 4"


def stub(x):
    raise NotImplementedError()


def test_pass_fail_not_done_and_crash():
    passed = check_double(lambda x: 2 * x)
    assert isinstance(passed, CheckResult) and passed and passed.status == "passed"
    assert str(passed) == "PASSED double: double(2) == 4"

    failed = check_double(lambda x: x + 1)
    assert not failed and failed.status == "failed"
    assert str(failed) == "FAILED double: double(2) returned 3, expected 4\n  hint: multiply by 2"

    not_done = check_double(stub)
    assert not not_done and not_done.status == "not_done"
    assert str(not_done).startswith("NOT DONE double: replace `raise NotImplementedError()`")

    crashed = check_double(lambda x: 1 / 0)
    assert crashed.status == "failed" and "ZeroDivisionError" in crashed.message
