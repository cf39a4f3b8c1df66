"""The machinery every exercise checker shares.

A checker is a plain function ``check_<exercise>(candidate, ...) -> CheckResult``. It calls the
student's function (or looks at the student's value) on cases where the reference answer is
known, and returns a result that prints as one clear line in a notebook: a pass, or what is
wrong and a hint. A stub that still raises ``NotImplementedError`` is reported as "not done yet"
instead of a traceback, so the rest of the notebook keeps running.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Any

__all__ = ["CheckResult", "checker", "Mismatch"]


@dataclasses.dataclass(frozen=True)
class CheckResult:
    """The outcome of one exercise check.

    Attributes
    ----------
    exercise : str
        Name of the exercise, as in the notebook heading.
    passed : bool
        True when the candidate matches the reference on every case.
    status : {"passed", "failed", "not_done"}
        ``not_done`` when the candidate still raises ``NotImplementedError``.
    message : str
        What was found (for a failure: the first case that went wrong).
    hint : str
        A pointer towards the fix; empty on a pass.
    """

    exercise: str
    passed: bool
    status: str
    message: str
    hint: str = ""

    def __str__(self) -> str:
        if self.status == "passed":
            return f"PASSED {self.exercise}: {self.message}"
        if self.status == "not_done":
            return f"NOT DONE {self.exercise}: {self.message}"
        text = f"FAILED {self.exercise}: {self.message}"
        return f"{text}\n  hint: {self.hint}" if self.hint else text

    def __repr__(self) -> str:
        return str(self)

    def _repr_pretty_(self, printer: Any, cycle: bool) -> None:
        printer.text(str(self))

    def __bool__(self) -> bool:
        return self.passed


class Mismatch(AssertionError):
    """Raised inside a checker body to report a wrong answer and a hint."""

    def __init__(self, message: str, hint: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint


def checker(exercise: str) -> Callable[[Callable[..., str]], Callable[..., CheckResult]]:
    """Turn a checker body into a function returning :class:`CheckResult`.

    The body raises :class:`Mismatch` on a wrong answer and returns a short success message. A
    ``NotImplementedError`` from the student's code becomes ``not_done``; any other exception
    from the student's code becomes a failure that names the exception.
    """

    def decorate(body: Callable[..., str]) -> Callable[..., CheckResult]:
        @functools.wraps(body)
        def run(*args: Any, **kwargs: Any) -> CheckResult:
            try:
                message = body(*args, **kwargs)
            except NotImplementedError:
                return CheckResult(
                    exercise,
                    False,
                    "not_done",
                    "replace `raise NotImplementedError()` with your code, then run this cell "
                    "again",
                )
            except Mismatch as wrong:
                return CheckResult(exercise, False, "failed", wrong.message, wrong.hint)
            except Exception as err:  # the student's code crashed: say how, not a traceback
                return CheckResult(
                    exercise,
                    False,
                    "failed",
                    f"your code raised {type(err).__name__}: {err}",
                    "run your function on a small input in a new cell to see where it fails",
                )
            return CheckResult(exercise, True, "passed", message)

        run.exercise = exercise  # type: ignore[attr-defined]
        return run

    return decorate
