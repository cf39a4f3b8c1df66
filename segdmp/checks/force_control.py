"""Checkers for notebook 06, force control: eq. 13's rotated force, eq. 14's turn, a stable gain.

>>> from segdmp.checks import force_control
>>> force_control.check_force_offset(force_offset)  # doctest: +SKIP
>>> force_control.check_torque_turn(torque_turn)  # doctest: +SKIP
>>> force_control.check_stable_gain(stable_gain)  # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from segdmp import quaternion
from segdmp.checks._core import Mismatch, checker

__all__ = ["check_force_offset", "check_torque_turn", "check_stable_gain"]


@checker("the setpoint shift of eq. 13")
def check_force_offset(force_offset: Callable) -> str:
    """Check ``force_offset(q_wxyz, force_tool_N, gain_m_per_N) -> (3,)``.

    Eq. 13 of the paper: ``K_F q {0, F} q^-1``, the tool-frame force rotated into the base frame
    by the tool's orientation ``q`` and scaled by ``K_F``. The reference is
    :meth:`segdmp.dmp.ForceCoupling.offset`, on random orientations, forces and gains.
    """
    from segdmp.dmp import ForceCoupling

    rng = np.random.default_rng(13)
    for case in range(20):
        q = quaternion.normalize(rng.normal(size=4)) if case else np.array([0.0, 1.0, 0.0, 0.0])
        force = rng.uniform(-20.0, 20.0, 3)
        gain = float(rng.choice([1e-5, 8e-5, 3e-4]))
        want, _ = ForceCoupling(gain, 0.0).offset(q, force, np.zeros(3))
        got = np.asarray(force_offset(q.copy(), force.copy(), gain), dtype=float)
        if got.shape != (3,):
            raise Mismatch(
                f"you returned shape {got.shape}, expected (3,)",
                "return the base-frame shift in metres: K_F times the rotated force",
            )
        if not np.allclose(got, want, rtol=1e-9, atol=1e-15):
            raise Mismatch(
                f"q = {np.round(q, 3).tolist()}, F = {np.round(force, 2).tolist()} N, "
                f"K_F = {gain:g} m/N: got {np.round(got * 1e3, 5).tolist()} mm, expected "
                f"{np.round(want * 1e3, 5).tolist()} mm",
                _offset_hint(got, q, force, gain),
            )
    return "matches K_F q {0, F} q^-1 on 20 orientations, forces and gains"


def _offset_hint(got: np.ndarray, q: np.ndarray, force: np.ndarray, gain: float) -> str:
    if np.allclose(got, gain * force):
        return "F is measured in the tool frame: rotate it into the base frame with q"
    if np.allclose(got, gain * quaternion.rotate(quaternion.conjugate(q), force)):
        return "q {0, F} q^-1 rotates from the tool into the base frame; you used q^-1 F q"
    if np.allclose(got, quaternion.rotate(q, force)):
        return "scale the rotated force by K_F (metres per newton)"
    return "rotate F by q (segdmp.quaternion.rotate) and multiply by K_F"


@checker("the turn of eq. 14")
def check_torque_turn(torque_turn: Callable) -> str:
    """Check ``torque_turn(q_wxyz, torque_tool_Nm, gain_rad_per_Nm) -> (4,)``.

    Eq. 14 of the paper adds ``K_M q {0, M} q^-1`` to the orientation: the tool-frame torque
    rotated into the base frame and scaled by ``K_M``, a rotation vector. As a turn it is the
    unit quaternion ``exp(K_M q M q^-1)`` (:func:`segdmp.quaternion.exp`), put in front of
    the DMP's orientation. The reference is :meth:`segdmp.dmp.ForceCoupling.offset`; ``-q``
    is the same turn as ``q`` and is accepted. The gains are large enough (turns up to about
    a radian) that half and double angles are told apart.
    """
    from segdmp.dmp import ForceCoupling

    rng = np.random.default_rng(15)
    for case in range(20):
        q = quaternion.normalize(rng.normal(size=4)) if case else np.array([0.0, 1.0, 0.0, 0.0])
        torque = rng.uniform(-3.0, 3.0, 3)
        gain = float(rng.choice([1e-3, 0.05, 0.3]))
        _, want = ForceCoupling(0.0, gain).offset(q, np.zeros(3), torque)
        got = np.asarray(torque_turn(q.copy(), torque.copy(), gain), dtype=float)
        if got.shape != (4,):
            hint = (
                "that is the rotation vector K_M q M q^-1: return it as a unit quaternion "
                "(segdmp.quaternion.exp)"
                if got.shape == (3,)
                else "return one unit quaternion [w, x, y, z]"
            )
            raise Mismatch(f"you returned shape {got.shape}, expected (4,)", hint)
        if not (np.allclose(got, want, atol=1e-12) or np.allclose(got, -want, atol=1e-12)):
            raise Mismatch(
                f"q = {np.round(q, 3).tolist()}, M = {np.round(torque, 2).tolist()} N m, "
                f"K_M = {gain:g} rad/(N m): got {np.round(got, 6).tolist()}, expected "
                f"{np.round(want, 6).tolist()}",
                _turn_hint(got, q, torque, gain),
            )
    return "matches exp(K_M q {0, M} q^-1) on 20 orientations, torques and gains"


def _turn_hint(got: np.ndarray, q: np.ndarray, torque: np.ndarray, gain: float) -> str:
    rotated = quaternion.rotate(q, torque)

    def same_turn(candidate) -> bool:
        candidate = np.asarray(candidate, dtype=float)
        return np.allclose(got, candidate, atol=1e-9) or np.allclose(got, -candidate, atol=1e-9)

    if same_turn(quaternion.exp(gain * torque)):
        return "M is measured in the tool frame: rotate it into the base frame with q"
    if same_turn(quaternion.exp(gain * quaternion.rotate(quaternion.conjugate(q), torque))):
        return "q {0, M} q^-1 rotates from the tool into the base frame; you used q^-1 M q"
    if same_turn(np.concatenate([[0.0], gain * rotated])):
        return (
            "{0, K_M M} is a pure quaternion, not a turn: make the rotation vector a unit "
            "quaternion with segdmp.quaternion.exp"
        )
    if same_turn(quaternion.exp(rotated)):
        return "scale the rotated torque by K_M (radians per newton metre)"
    if same_turn(quaternion.exp(2.0 * gain * rotated)) or same_turn(
        quaternion.exp(0.5 * gain * rotated)
    ):
        return (
            "the turn's angle is K_M |M|, and a unit quaternion holds half of it: "
            "[cos(angle / 2), sin(angle / 2) axis] (segdmp.quaternion.exp does this)"
        )
    if same_turn(quaternion.to_xyzw(quaternion.exp(gain * rotated))):
        return "quaternions are [w, x, y, z] here, w first"
    return "rotate M by q, scale by K_M, and take segdmp.quaternion.exp of the result"


@checker("a stable gain from a measured loop")
def check_stable_gain(stable_gain: Callable) -> str:
    """Check ``stable_gain(stiffness_N_per_m, alpha, g_max) -> K_F``.

    The setpoint loop's gain per control period is ``g = K_F k alpha`` for an arm of stiffness
    ``k`` behind a low-pass filter whose per-sample factor is ``alpha``; the arm's stiffness
    differs along its axes and the loop must hold along every one, so the largest stable gain
    is ``g_max / (max(k) alpha)``.
    """
    rng = np.random.default_rng(14)
    for _ in range(12):
        stiffness = np.sort(rng.uniform(3e3, 7e4, 3))
        rng.shuffle(stiffness)
        alpha = float(rng.uniform(0.05, 0.7))
        g_max = float(rng.choice([0.3, 0.5, 1.0]))
        want = g_max / (stiffness.max() * alpha)
        got = float(stable_gain(stiffness.copy(), alpha, g_max))
        if not np.isclose(got, want, rtol=1e-9):
            raise Mismatch(
                f"k = {np.round(stiffness / 1e3, 1).tolist()} kN/m, alpha = {alpha:.3f}, "
                f"g_max = {g_max:g}: got K_F = {got:.3e} m/N, expected {want:.3e} m/N",
                _gain_hint(got, stiffness, alpha, g_max),
            )
    return "the largest K_F with K_F k alpha <= g_max along the stiffest axis, in 12 loops"


def _gain_hint(got: float, stiffness: np.ndarray, alpha: float, g_max: float) -> str:
    if np.isclose(got, g_max / stiffness.max()):
        return "the filter slows the loop: divide by alpha too"
    if np.isclose(got, g_max / (stiffness.min() * alpha)):
        return "the softest axis is not the limit: the loop rings first along the stiffest"
    if np.isclose(got, g_max / (stiffness.mean() * alpha)):
        return "not the mean stiffness: the loop must hold along every axis (the stiffest)"
    return "K_F = g_max / (max(k) * alpha)"
