"""The one guard against positions given in millimetres where metres are expected.

Every entry point that takes positions (a Demonstration, a pose log, a DMP fit, a trajectory to
execute in the cell) calls :func:`check_position_metres` with one limit: no arm of the course
reaches :data:`MAX_POSITION_M` (a UR5 reaches 0.85 m), while a path in millimetres passes it as
soon as it is a centimetre from the base.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_POSITION_M", "check_position_metres"]

MAX_POSITION_M = 10.0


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
