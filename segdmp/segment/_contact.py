"""Contact onset: when does the wrist force rise and stay up after the grasp?

A threshold rule on the gravity-compensated wrist force,

.. math::

    k^* = \\min \\{ k \\ge k_g : \\lVert F(t_j) \\rVert > F_{th} \\;\\forall j \\in [k, m],\\;
    t_m - t_k \\ge T_{min} \\},

where :math:`k_g` is the first grasp (the first sample with the gripper closed). The duration
condition ignores spikes (sensor noise, a bump) shorter than :math:`T_{min}`.

During kinesthetic teaching under admittance control the sensor feels the guiding hand as well
as the workpieces (the paper, Sec. IV-A: "the dynamics of the demonstration and the task are
mixed"), so on the raw F/T reading the rule fires when the human pushes, not only at contact.
:func:`contact_force_N` gives the simulator's ground truth, the workpieces' force alone, to show
the difference; the CNN of :mod:`segdmp.cnn` is the detector that needs no ground truth.
"""

from __future__ import annotations

import numpy as np

from segdmp import quaternion
from segdmp.data import Demonstration, DemonstrationError
from segdmp.segment._gripper import gripper_events

__all__ = ["contact_onset", "contact_force_N"]

# Sample times are sums of 8 ms steps: 0.1 s of samples may span 0.0999999999 s.
_TIME_TOLERANCE_S = 1e-9


def contact_onset(
    demo: Demonstration, threshold_N: float = 3.0, min_duration_s: float = 0.1
) -> int | None:
    """First sample after the grasp where ``|force_N|`` exceeds a threshold long enough.

    Parameters
    ----------
    demo : Demonstration
        Needs ``force_N`` (gravity-compensated, tool frame) and ``gripper_command``.
    threshold_N : float
        :math:`F_{th}`; a sample counts when its force norm is strictly greater, N.
    min_duration_s : float
        :math:`T_{min}`; the force must stay above the threshold from sample ``k`` to a sample
        at least this much later (0: the first sample above the threshold counts), s.

    Returns
    -------
    int or None
        The sample index :math:`k^*` (at or after the first grasp), or None when the force
        never stays above the threshold that long (a run still going at the end of the
        recording but shorter than ``min_duration_s`` does not count).

    Raises
    ------
    ValueError
        Bad thresholds, a missing channel, or a demonstration without a grasp.
    """
    if not (np.isfinite(threshold_N) and threshold_N > 0):
        raise ValueError(f"threshold_N must be a positive number of newtons, got {threshold_N}")
    if not (np.isfinite(min_duration_s) and min_duration_s >= 0):
        raise ValueError(f"min_duration_s must be >= 0 seconds, got {min_duration_s}")
    if demo.force_N is None:
        raise DemonstrationError(f"{demo.source}: contact_onset needs the force_N channel")
    grasps = [event.index for event in gripper_events(demo) if event.closes]
    if demo.gripper_command[0] == 1:
        grasps.insert(0, 0)
    if not grasps:
        raise DemonstrationError(
            f"{demo.source}: gripper_command never closes, so there is no grasp to start from"
        )
    start = grasps[0]
    t = demo.t_s
    above = np.linalg.norm(demo.force_N, axis=1) > threshold_N
    above[:start] = False
    # runs of consecutive samples above the threshold: [run_start, run_stop)
    edges = np.diff(np.r_[0, above.astype(np.int8), 0])
    run_starts = np.flatnonzero(edges == 1)
    run_stops = np.flatnonzero(edges == -1)
    for a, b in zip(run_starts, run_stops, strict=True):
        if t[b - 1] - t[a] >= min_duration_s - _TIME_TOLERANCE_S:
            return int(a)
    return None


def contact_force_N(demo: Demonstration) -> np.ndarray:
    """The workpieces' force on the tool, tool frame: the F/T reading minus the human's push.

    The wrist sensor measures the sum of everything acting on the tool below it,
    :math:`F_{FT} = R^T (F_{human} + F_{contact})` (tool inertia aside), so the ground truth
    :math:`R^T F_{contact} = F_{FT} - R^T F_{human}` needs the simulator's ``human_force_N``
    (base frame); a real cell has no such channel.

    Returns
    -------
    (N, 3) array, N.
    """
    if demo.force_N is None or demo.human_force_N is None:
        raise DemonstrationError(
            f"{demo.source}: contact_force_N needs force_N and human_force_N (a simulated "
            "demonstration from segdmp.sim.teach)"
        )
    # base -> tool is the inverse rotation of the TCP orientation
    to_tool = quaternion.conjugate(demo.quaternion_wxyz)
    return demo.force_N - quaternion.rotate(to_tool, demo.human_force_N)
