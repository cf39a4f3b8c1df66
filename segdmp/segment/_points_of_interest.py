"""Points of interest: height minima where the tool nearly stops (the report, Sec. 2, Fig. 3).

Without a gripper channel, the report finds the moments of grasping and releasing as the lowest
points of the motion where the hand slowed down to actuate: a sample is a point of interest when
its height is the lowest within ``window_s`` on either side and the speed there is below
``max_speed_mps``. The report used 20 samples (1 s at its 20 Hz log) and 0.05 m/s; windows here
are in seconds, so the rule does not change with the sampling rate, and the speed is the
central difference over +-``speed_half_window_s`` on the recorded clock (robust to irregular
samples, and honest across gaps: a pause reads as slow).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.data import Demonstration

__all__ = ["PointOfInterest", "points_of_interest", "speed_mps"]


@dataclasses.dataclass(frozen=True)
class PointOfInterest:
    """A low, slow sample: a likely grasp or release.

    Attributes
    ----------
    index : int
        Sample index.
    t_s : float
        Time, seconds.
    z_m : float
        Height, metres.
    speed_mps : float
        Speed there, m/s.
    """

    index: int
    t_s: float
    z_m: float
    speed_mps: float


def speed_mps(t_s: np.ndarray, position_m: np.ndarray, half_window_s: float = 0.1) -> np.ndarray:
    """Speed at each sample: :math:`\\lVert p(t+h) - p(t-h) \\rVert / 2h`, positions interpolated.

    Near the ends the window is cut to the recorded range (and ``2h`` to its length).
    """
    t = np.asarray(t_s, dtype=np.float64)
    pos = np.asarray(position_m, dtype=np.float64)
    lo = np.maximum(t - half_window_s, t[0])
    hi = np.minimum(t + half_window_s, t[-1])
    p_lo = np.column_stack([np.interp(lo, t, pos[:, d]) for d in range(pos.shape[1])])
    p_hi = np.column_stack([np.interp(hi, t, pos[:, d]) for d in range(pos.shape[1])])
    return np.linalg.norm(p_hi - p_lo, axis=1) / np.maximum(hi - lo, 1e-12)


def points_of_interest(
    demo: Demonstration,
    *,
    window_s: float = 1.0,
    max_speed_mps: float = 0.05,
    speed_half_window_s: float = 0.1,
) -> list[PointOfInterest]:
    """Height minima with low speed.

    Sample :math:`k` is a point of interest when :math:`z_k \\le z_j` for every earlier sample
    with :math:`t_k - t_j \\le w`, :math:`z_k < z_j` for every later one with :math:`t_j - t_k
    \\le w` (so a flat bottom yields its last sample, once), and its speed is below
    ``max_speed_mps``. Each side always includes the adjacent sample, so a minimum next to a
    logging gap is found too; the first and last samples never are.

    Parameters
    ----------
    demo : Demonstration
        Needs ``t_s`` and ``position_m``.
    window_s : float
        Half-width :math:`w` of the neighbourhood, seconds (the report: 20 samples = 1 s).
    max_speed_mps : float
        Speed limit, m/s (the report: 0.05).
    speed_half_window_s : float
        See :func:`speed_mps`.
    """
    t, z = demo.t_s, demo.position_m[:, 2]
    speed = speed_mps(t, demo.position_m, speed_half_window_s)
    # Neighbourhoods always hold at least the adjacent samples, so a minimum beside a logging
    # gap (no samples within window_s on that side) is still compared with its neighbour.
    idx = np.arange(len(t))
    left = np.minimum(np.searchsorted(t, t - window_s, side="left"), idx - 1)
    right = np.maximum(np.searchsorted(t, t + window_s, side="right"), idx + 2)
    found = []
    for k in range(1, len(t) - 1):  # interior samples only: a minimum needs both sides
        if z[k] <= z[left[k] : k].min() and z[k] < z[k + 1 : right[k]].min():
            if speed[k] < max_speed_mps:
                found.append(PointOfInterest(k, float(t[k]), float(z[k]), float(speed[k])))
    return found
