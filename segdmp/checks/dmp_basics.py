"""Checkers for notebook 02, DMP basics."""

from __future__ import annotations

import numpy as np

from segdmp.checks._core import Mismatch, checker

__all__ = [
    "check_delta_rule",
    "reference_delta_rule_step",
    "check_canonical_euler",
    "reference_canonical_euler",
]


def reference_delta_rule_step(weights, y_demo_at_centres, y_at_centres, learning_rate):
    """One iteration of the paper's eq. 9: ``w_i + mu (y_d(k_i) - y(k_i))``."""
    return np.asarray(weights, dtype=float) + learning_rate * (
        np.asarray(y_demo_at_centres, dtype=float) - np.asarray(y_at_centres, dtype=float)
    )


def _cases():
    rng = np.random.default_rng(2)
    cases = [
        # (weights, y_demo at the centres, rollout at the centres, mu)
        (np.zeros(4), np.array([0.0, 0.1, 0.2, 0.3]), np.zeros(4), 400.0),
        (np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.3, 0.3]), np.array([0.31, 0.29, 0.3]), 50.0),
    ]
    for _ in range(3):
        shape = (6, 3)
        cases.append(
            (
                rng.normal(size=shape),
                rng.normal(size=shape) * 0.1,
                rng.normal(size=shape) * 0.1,
                float(rng.uniform(1.0, 500.0)),
            )
        )
    return cases


@checker("delta rule (eq. 9)")
def check_delta_rule(delta_rule_step) -> str:
    """Check ``delta_rule_step(weights, y_demo_at_centres, y_at_centres, learning_rate)``.

    It must return the new weights ``w + mu (y_d(k) - y(k))`` with the shape of ``weights``,
    and leave its inputs unchanged.
    """
    for n, (w, yd, y, mu) in enumerate(_cases()):
        inputs = (w.copy(), yd.copy(), y.copy())
        got = delta_rule_step(inputs[0], inputs[1], inputs[2], mu)
        if got is None:
            raise Mismatch("your function returned None", "return the new weights array")
        got = np.asarray(got, dtype=float)
        want = reference_delta_rule_step(w, yd, y, mu)
        if got.shape != want.shape:
            raise Mismatch(
                f"case {n}: returned shape {got.shape}, expected {want.shape}",
                "the new weights have the shape of the old ones",
            )
        if not all(np.array_equal(a, b) for a, b in zip(inputs, (w, yd, y), strict=True)):
            raise Mismatch(
                f"case {n}: your function changed its inputs",
                "compute a new array (w + ...) instead of updating w in place",
            )
        if np.allclose(got, want, rtol=1e-10, atol=1e-12):
            continue
        if np.allclose(got, w - mu * (yd - y), rtol=1e-10, atol=1e-12):
            raise Mismatch(
                f"case {n}: the update has the wrong sign",
                "eq. 9 adds mu (y_d - y): where the rollout is below the demonstration, "
                "the weight must grow",
            )
        if np.allclose(got, w + (yd - y), rtol=1e-10, atol=1e-12):
            raise Mismatch(f"case {n}: the learning rate is missing", "multiply the error by mu")
        if np.allclose(got, mu * (yd - y), rtol=1e-10, atol=1e-12):
            raise Mismatch(
                f"case {n}: you returned the change only",
                "return the old weights plus the change",
            )
        raise Mismatch(
            f"case {n}: expected {np.round(want.ravel()[:3], 4).tolist()}..., got "
            f"{np.round(got.ravel()[:3], 4).tolist()}...",
            "w_new = w + mu * (y_demo_at_centres - y_at_centres)",
        )
    return f"eq. 9 matches the reference on {len(_cases())} cases"


def _canonical_rate(t, total_s, alpha_v, t_delay_s, *, sign=-1.0, gain=True, delay=True):
    # e^{a x} / (1 + e^{a x})^2 written as 1 / (4 cosh^2(a x / 2)): no overflow for any x.
    x = alpha_v * (total_s + (t_delay_s if delay else 0.0) - np.asarray(t, dtype=float))
    return sign * (alpha_v if gain else 1.0) / (4.0 * np.cosh(0.5 * x) ** 2)


def _euler(t_s, rate) -> np.ndarray:
    t = np.asarray(t_s, dtype=float)
    v = np.empty_like(t)
    v[0] = 1.0
    for k in range(t.size - 1):
        v[k + 1] = v[k] + (t[k + 1] - t[k]) * rate[k]
    return v


def reference_canonical_euler(t_s, total_s, alpha_v, t_delay_s) -> np.ndarray:
    """Eq. 6 integrated with explicit Euler steps from ``v = 1`` at ``t_s[0]``.

    ``v_{k+1} = v_k + (t_{k+1} - t_k) dv/dt(t_k)`` with
    ``dv/dt = -alpha_v e^{alpha_v (T + t_delay - t)} / (1 + e^{alpha_v (T + t_delay - t)})^2``.
    """
    return _euler(t_s, _canonical_rate(t_s, total_s, alpha_v, t_delay_s))


_CANONICAL_CASES = (
    # (time grid, T, alpha_v, t_delay)
    (np.linspace(0.0, 3.0, 301), 2.0, 20.0, 0.3),
    (np.linspace(0.0, 1.5, 76), 1.0, 10.0, 0.2),
    (np.r_[np.linspace(0.0, 4.0, 150), np.linspace(4.02, 6.0, 60)], 4.5, 5.0, 0.5),
)


@checker("the canonical system (eq. 6)")
def check_canonical_euler(canonical_euler) -> str:
    """Check ``canonical_euler(t_s, total_s, alpha_v, t_delay_s)``: eq. 6 by explicit Euler.

    The result is ``v`` at every time of ``t_s`` (the same shape), starting at 1.
    """
    for n, (t, total, alpha, delay) in enumerate(_CANONICAL_CASES):
        got = canonical_euler(t.copy(), total, alpha, delay)
        if got is None:
            raise Mismatch("your function returned None", "return the array of v, one per time")
        got = np.asarray(got, dtype=float)
        want = reference_canonical_euler(t, total, alpha, delay)
        if got.shape != want.shape:
            raise Mismatch(
                f"case {n}: returned shape {got.shape}, expected {want.shape}",
                "one v per time of t_s, the first one the starting value 1",
            )
        if not np.isclose(got[0], 1.0):
            raise Mismatch(
                f"case {n}: v starts at {got[0]:.4f}", "the clock starts at v = 1 (t_s[0])"
            )
        if np.allclose(got, want, atol=1e-9):
            continue

        def wrong(t=t, total=total, alpha=alpha, delay=delay, **kwargs):
            return _euler(t, _canonical_rate(t, total, alpha, delay, **kwargs))

        if np.allclose(got, wrong(sign=1.0), atol=1e-9):
            raise Mismatch(
                f"case {n}: v grows to {got[-1]:.2f} instead of decaying to 0",
                "eq. 6 has a minus sign: the clock runs down from 1 to 0",
            )
        if np.allclose(got, wrong(gain=False), atol=1e-9):
            raise Mismatch(
                f"case {n}: v ends at {got[-1]:.3f} instead of {want[-1]:.3f}",
                "alpha_v appears twice in eq. 6: in the exponent and as the factor in front",
            )
        if np.allclose(got, wrong(delay=False), atol=1e-9):
            raise Mismatch(
                f"case {n}: v falls to 1/2 at T instead of T + t_delay",
                "the exponent is alpha_v (T + t_delay - t): the delay keeps v near 1 until T",
            )
        no_dt = np.concatenate(
            [[1.0], 1.0 + np.cumsum(_canonical_rate(t, total, alpha, delay))[:-1]]
        )
        if np.allclose(got, no_dt, atol=1e-9):
            raise Mismatch(
                f"case {n}: the step is not scaled by the time step",
                "Euler: v_next = v + (t_next - t) * dv/dt",
            )
        k = int(np.argmax(np.abs(got - want)))
        raise Mismatch(
            f"case {n}: at t = {t[k]:.2f} s v = {got[k]:.4f}, expected {want[k]:.4f}",
            "v[k+1] = v[k] + (t[k+1] - t[k]) * dv/dt(t[k]), with eq. 6 for dv/dt at t[k]",
        )
    return f"eq. 6 integrates like the reference on {len(_CANONICAL_CASES)} time grids"
