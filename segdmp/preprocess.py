"""Preprocessing of recorded demonstrations: the course report's gap cleaning and resampling.

A ROS pose logger stops writing while the gripper actuates, so a pose log has gaps of seconds in
its time stamps. The report (Sec. 3.3.2, Listing 2) "cleans" them before fitting a DMP: every step
longer than 0.15 s is replaced by a nominal 0.05 s step, then the trajectory is resampled to a
uniform 10 ms grid by linear interpolation.

The caveat, made visible by :class:`GapCleaning`: removing time changes velocities. Across a gap
of 3 s in which the tool moved 5 mm, the recorded speed is 1.7 mm/s; after cleaning it is
100 mm/s. A DMP fitted on cleaned time reproduces that jump, and a reproduction error must be
measured on the cleaned time base the DMP was fitted on, not on the original clock (the report's
147 mm came from comparing on two different time bases).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.data import DemonstrationError

__all__ = ["GapCleaning", "clean_gaps", "resample_uniform"]


@dataclasses.dataclass(frozen=True)
class GapCleaning:
    """The result of :func:`clean_gaps`: the new time base and what changed.

    Attributes
    ----------
    t_s : (N,) array
        Cleaned times, from 0 s.
    gap_index : (G,) int array
        Indices ``k`` of the steps ``t[k] -> t[k + 1]`` that were longer than the threshold.
    raw_step_s : (G,) array
        The original length of each of those steps, seconds.
    removed_s : float
        Total time removed, seconds.
    speed_before_mps, speed_after_mps : (G,) arrays or None
        Mean speed across each gap on the original and on the cleaned clock, m/s (only when
        positions were given): the velocity distortion cleaning introduces.
    """

    t_s: np.ndarray
    gap_index: np.ndarray
    raw_step_s: np.ndarray
    removed_s: float
    speed_before_mps: np.ndarray | None = None
    speed_after_mps: np.ndarray | None = None


def clean_gaps(
    t_s: np.ndarray,
    position_m: np.ndarray | None = None,
    *,
    gap_threshold_s: float = 0.15,
    nominal_step_s: float = 0.05,
) -> GapCleaning:
    """Replace every time step longer than ``gap_threshold_s`` by ``nominal_step_s``.

    .. math:: t'_0 = 0,\\qquad t'_{k+1} = t'_k + \\begin{cases} \\Delta_s & t_{k+1} - t_k > \\theta
              \\\\ t_{k+1} - t_k & \\text{otherwise}\\end{cases}

    with :math:`\\theta` = ``gap_threshold_s`` (the report: 0.15 s) and :math:`\\Delta_s` =
    ``nominal_step_s`` (0.05 s), as in the report's Listing 2.

    Parameters
    ----------
    t_s : (N,) array
        Strictly increasing sample times, seconds.
    position_m : (N, D) array, optional
        Positions; when given, the speed across each gap before and after cleaning is reported.
    gap_threshold_s, nominal_step_s : float
        See the equation; both positive.
    """
    t = _times(t_s)
    if not gap_threshold_s > 0 or not nominal_step_s > 0:
        raise DemonstrationError(
            f"clean_gaps: gap_threshold_s ({gap_threshold_s}) and nominal_step_s "
            f"({nominal_step_s}) must be positive"
        )
    step = np.diff(t)
    is_gap = step > gap_threshold_s
    cleaned_step = np.where(is_gap, nominal_step_s, step)
    cleaned = np.concatenate([[0.0], np.cumsum(cleaned_step)])
    gap_index = np.flatnonzero(is_gap)
    before = after = None
    if position_m is not None:
        pos = _values(position_m, t.shape[0], "position_m")
        moved_m = np.linalg.norm(pos[gap_index + 1] - pos[gap_index], axis=-1)
        before = moved_m / step[gap_index]
        after = moved_m / nominal_step_s
    return GapCleaning(
        t_s=cleaned,
        gap_index=gap_index,
        raw_step_s=step[gap_index],
        removed_s=float(np.sum(step[gap_index] - nominal_step_s)),
        speed_before_mps=before,
        speed_after_mps=after,
    )


def resample_uniform(
    t_s: np.ndarray, values: np.ndarray, *, step_s: float = 0.01, min_samples: int = 100
) -> tuple[np.ndarray, np.ndarray]:
    """Linear interpolation onto a uniform grid from ``t_s[0]`` to ``t_s[-1]``.

    The grid has ``n = max(round(T / step_s) + 1, min_samples)`` points, ``T = t_s[-1] - t_s[0]``,
    so both end points are kept and the step is ``T / (n - 1)`` (equal to ``step_s`` up to the
    rounding of ``T``). The report used ``max(int(T / dt), 100)`` points with ``linspace``, which
    makes the step slightly longer than ``dt``; the kit keeps the step honest.

    Parameters
    ----------
    t_s : (N,) array
        Strictly increasing times, seconds.
    values : (N,) or (N, D) array
        Samples to interpolate (each column independently).
    step_s : float
        Target step, seconds (the report: 0.01 s).
    min_samples : int
        Fewest grid points (the report: 100).

    Returns
    -------
    t_uniform : (n,) array
    values_uniform : (n,) or (n, D) array
    """
    t = _times(t_s)
    vals = _values(values, t.shape[0], "values")
    if not step_s > 0 or min_samples < 2:
        raise DemonstrationError(
            "resample_uniform: step_s must be > 0 and min_samples >= 2, got "
            f"{step_s}, {min_samples}"
        )
    duration = t[-1] - t[0]
    n = max(int(round(duration / step_s)) + 1, int(min_samples))
    grid = np.linspace(t[0], t[-1], n)
    flat = vals.reshape(t.shape[0], -1)
    out = np.column_stack([np.interp(grid, t, flat[:, d]) for d in range(flat.shape[1])])
    return grid, out.reshape((n,) + vals.shape[1:])


def _times(t_s: np.ndarray) -> np.ndarray:
    t = np.asarray(t_s, dtype=np.float64)
    if t.ndim != 1 or t.shape[0] < 2:
        raise DemonstrationError(f"t_s must be 1-D with at least 2 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise DemonstrationError(f"t_s has NaN or inf at sample {int(np.argmax(~np.isfinite(t)))}")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise DemonstrationError(
            f"t_s must strictly increase; samples {k} and {k + 1} are {t[k]!r}, {t[k + 1]!r}"
        )
    return t


def _values(values: np.ndarray, n: int, name: str) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    if v.ndim not in (1, 2) or v.shape[0] != n:
        raise DemonstrationError(f"{name} must have shape ({n},) or ({n}, D), got {v.shape}")
    if not np.all(np.isfinite(v)):
        k = int(np.argwhere(~np.isfinite(v))[0][0])
        raise DemonstrationError(f"{name} has NaN or inf at sample {k}")
    return v
