"""Checkers for notebook 00, the welcome: reading the cell's dimensions from the scene."""

from __future__ import annotations

import numpy as np

from segdmp.checks._core import Mismatch, checker

__all__ = ["check_carry_distance", "reference_carry_distance"]


def reference_carry_distance(pick_m, place_m) -> tuple[float, float]:
    """Horizontal distance (m) from ``pick_m`` to ``place_m``, and how much higher the place is."""
    pick, place = np.asarray(pick_m, dtype=float), np.asarray(place_m, dtype=float)
    return float(np.linalg.norm(place[:2] - pick[:2])), float(place[2] - pick[2])


_CASES = (
    ((0.40, -0.10, 0.02), (0.40, 0.20, 0.05)),
    ((0.35, 0.15, 0.10), (0.50, -0.05, 0.00)),
    ((-0.20, 0.30, 0.00), (0.10, -0.10, 0.12)),
)


@checker("how far the part travels")
def check_carry_distance(carry_distance) -> str:
    """Check ``carry_distance(pick_m, place_m) -> (horizontal_m, rise_m)``.

    ``horizontal_m`` is the distance seen from above (x and y only), ``rise_m`` the height of
    the place over the pick (negative when the place is lower), both in metres.
    """
    for n, (pick, place) in enumerate(_CASES):
        got = carry_distance(np.array(pick), np.array(place))
        if got is None or np.ndim(got) != 1 or len(got) != 2:
            raise Mismatch(
                f"case {n}: returned {got!r}",
                "return two numbers: (horizontal distance, rise), e.g. `return h, dz`",
            )
        horizontal, rise = (float(v) for v in got)
        want_h, want_rise = reference_carry_distance(pick, place)
        if np.isclose(horizontal, 1000 * want_h, rtol=1e-9):
            raise Mismatch(f"case {n}: {horizontal:.1f} is in millimetres", "keep metres (SI)")
        if np.isclose(horizontal, np.linalg.norm(np.subtract(place, pick)), rtol=1e-9):
            raise Mismatch(
                f"case {n}: {horizontal:.4f} m is the straight-line (3-D) distance",
                "seen from above means x and y only: leave z out of the horizontal distance",
            )
        if not np.isclose(horizontal, want_h, rtol=1e-9, atol=1e-12):
            raise Mismatch(
                f"case {n}: horizontal distance {horizontal:.4f} m, expected {want_h:.4f} m",
                "sqrt((x_place - x_pick)^2 + (y_place - y_pick)^2)",
            )
        if np.isclose(rise, -want_rise, rtol=1e-9) and want_rise != 0:
            raise Mismatch(
                f"case {n}: the rise has the wrong sign ({rise:+.3f} m)",
                "rise = z of the place minus z of the pick: positive when the place is higher",
            )
        if not np.isclose(rise, want_rise, rtol=1e-9, atol=1e-12):
            raise Mismatch(
                f"case {n}: rise {rise:+.4f} m, expected {want_rise:+.4f} m",
                "rise = place_m[2] - pick_m[2]",
            )
    return f"both distances right on {len(_CASES)} cases"
