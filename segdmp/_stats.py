"""Small statistics shared by the kit's evaluations: the Wilson interval of a success rate."""

from __future__ import annotations

import math

__all__ = ["wilson_interval"]


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion ``successes / n``.

    Parameters
    ----------
    successes, n : int
        Successes out of ``n`` trials, ``0 <= successes <= n``.
    z : float
        The normal quantile; 1.96 gives the 95 % interval.

    Returns
    -------
    low, high : float
        Within ``[0, 1]``; ``(0, 1)`` when ``n == 0`` (no trials say nothing).
    """
    if isinstance(successes, bool) or isinstance(n, bool):
        raise TypeError("successes and n are counts, not booleans")
    if int(successes) != successes or int(n) != n or not 0 <= successes <= n:
        raise ValueError(f"need integers 0 <= successes <= n, got {successes!r} of {n!r}")
    if not (math.isfinite(z) and z > 0):
        raise ValueError(f"z must be a positive finite number, got {z!r}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    z2 = z * z
    denominator = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denominator
    half = z / denominator * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # At 0 or n successes the exact bound is 0 or 1; rounding must not move it.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high
