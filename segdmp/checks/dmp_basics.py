"""Checkers for notebook 02, DMP basics."""

from __future__ import annotations

import numpy as np

from segdmp.checks._core import Mismatch, checker

__all__ = ["check_delta_rule", "reference_delta_rule_step"]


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
