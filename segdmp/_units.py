"""The one guard against lengths and times given in the wrong unit.

Every entry point that takes positions (a Demonstration, a pose log, a DMP fit, a trajectory to
execute in the cell) calls :func:`check_position_metres` with one limit: no arm of the course
reaches :data:`MAX_POSITION_M` (a UR5 reaches 0.85 m), while a path in millimetres passes it as
soon as it is a centimetre from the base.

Every entry point that takes the sample times of a recording (a Demonstration, a pose or wrench
log, a DMP fit) calls :func:`check_time_scale`: a demonstration is sampled at least once a
second (:data:`MAX_STEP_S`), at most at :data:`MAX_RATE_HZ`, and lasts at most
:data:`MAX_DURATION_S`. Milliseconds, microseconds or nanoseconds read as seconds give a step
of 1 s or more (a 125 Hz log in ms steps by 8), and an epoch stamp in those units does too
(epoch *seconds* pass: the times need not start at 0). The error names the unit that would
make the times plausible.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "MAX_POSITION_M",
    "MAX_STEP_S",
    "MAX_RATE_HZ",
    "MAX_DURATION_S",
    "TIME_UNITS",
    "check_position_metres",
    "check_time_scale",
]

MAX_POSITION_M = 10.0
MAX_STEP_S = 1.0
"""Longest median sample step of a recording (a rate of 1 Hz)."""
MAX_RATE_HZ = 100_000.0
"""Highest median sample rate (F/T sensors log at up to ~7 kHz, the cell's physics at 2 kHz)."""
MAX_DURATION_S = 24 * 3600.0
"""Longest recording."""
TIME_UNITS = {"s": 1.0, "ms": 1e3, "us": 1e6, "ns": 1e9}
"""Stamp units and how many of them make a second."""
_SLOWER_UNITS = {"min": 1 / 60.0, "h": 1 / 3600.0}


def check_position_metres(values_m, what: str, error: type[Exception] = ValueError) -> None:
    """Raise ``error`` naming ``what`` when a finite position is beyond :data:`MAX_POSITION_M`.

    Parameters
    ----------
    values_m : array
        Positions (any shape), assumed finite.
    what : str
        What holds them, e.g. ``"demo.npz: field 'position_m'"``; starts the message.
    error : exception class
        The caller's error type (its constructor takes the message).
    """
    values = np.asarray(values_m, dtype=np.float64)
    if values.size == 0:
        return
    worst = float(np.max(np.abs(values)))
    if worst > MAX_POSITION_M:
        raise error(
            f"{what} reaches {worst:.1f}: positions must be in metres, and no arm of the course "
            f"reaches {MAX_POSITION_M:g} m (were millimetres given? divide by 1000)"
        )


def _plausible_unit(step: float, units: dict[str, float]) -> str | None:
    """The unit in which a median step of ``step`` would be a plausible sample period."""
    for unit, per_second in units.items():
        if 1.0 / MAX_RATE_HZ <= step / per_second <= MAX_STEP_S:
            return unit
    return None


def check_time_scale(
    t_s, what: str, error: type[Exception] = ValueError, unit_option: str | None = None
) -> None:
    """Raise ``error`` naming ``what`` when sample times are not a recording's time scale.

    The median step must be in ``[1 / MAX_RATE_HZ, MAX_STEP_S]`` and the whole duration at
    most :data:`MAX_DURATION_S` (module docstring).

    Parameters
    ----------
    t_s : (N,) array
        Sample times, assumed finite and increasing, said to be in seconds.
    what : str
        What holds them, e.g. ``"demo.npz: field 't_s'"``; starts the message.
    error : exception class
        The caller's error type (its constructor takes the message).
    unit_option : str, optional
        The caller's option that reads stamps in another unit (``"time_unit"``): named in the
        hint as ``time_unit='ms'``.
    """
    t = np.asarray(t_s, dtype=np.float64)
    if t.size < 2:
        return
    step = float(np.median(np.diff(t)))
    duration = float(t[-1] - t[0])
    if 1.0 / MAX_RATE_HZ <= step <= MAX_STEP_S and duration <= MAX_DURATION_S:
        return
    if step > MAX_STEP_S or duration > MAX_DURATION_S:
        guess = _plausible_unit(step, TIME_UNITS)
        if guess in (None, "s"):
            hint = "check the times"
        else:
            hint = f"they look like {guess}: divide by {TIME_UNITS[guess]:g}"
            if unit_option:
                hint += f" (or pass {unit_option}={guess!r})"
    else:
        guess = _plausible_unit(step, _SLOWER_UNITS)
        hint = (
            "check the times"
            if guess is None
            else f"they look like {'minutes' if guess == 'min' else 'hours'}: multiply by "
            f"{1 / _SLOWER_UNITS[guess]:g}"
        )
    raise error(
        f"{what}: a median step of {step:.6g} s ({1 / step:.3g} Hz) over {duration:.6g} s is no "
        f"demonstration's time scale (1 Hz to {MAX_RATE_HZ:g} Hz, at most 24 h, in seconds); {hint}"
    )
