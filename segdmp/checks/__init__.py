"""Exercise checkers for the course notebooks.

Each exercise in ``solutions/`` is followed by a check cell such as::

    from segdmp.checks import dmp_basics
    dmp_basics.check_delta_rule(delta_rule_step)

Every checker returns a :class:`CheckResult` that prints a pass, or what is wrong and a hint.
Checkers live in one module per notebook: ``welcome`` (00), ``kinesthetic_demonstrations`` (01),
``dmp_basics`` (02), ``orientation_joining`` (03), ``cnn_insertion_detection`` (04),
``segmented_dmps`` (05), ``force_control`` (06), ``generalization_failures`` (07),
``comparing_demonstrations`` (08) and ``obstacle_avoidance`` (09); each
is tested in ``tests/test_checks_<module>.py`` against its reference answer and wrong answers.
"""

from segdmp.checks._core import CheckResult, Mismatch, checker

__all__ = ["CheckResult", "Mismatch", "checker"]
