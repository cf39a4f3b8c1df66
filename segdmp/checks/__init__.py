"""Exercise checkers for the course notebooks.

Each exercise in ``solutions/`` is followed by a check cell such as::

    from segdmp.checks import dmp_basics
    dmp_basics.check_delta_rule(delta_rule_step)

Every checker returns a :class:`CheckResult` that prints a pass, or what is wrong and a hint.
Checkers live in one module per notebook; :data:`ALL_CHECKERS` lists them for the tests.
"""

from segdmp.checks._core import CheckResult, Mismatch, checker

__all__ = ["CheckResult", "Mismatch", "checker"]
