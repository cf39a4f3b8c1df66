"""Checkers for notebook 03, orientation and joining."""

from __future__ import annotations

import numpy as np

from segdmp import quaternion as quat
from segdmp.checks._core import Mismatch, checker
from segdmp.dmp import orientation_error as reference_orientation_error

__all__ = [
    "check_orientation_error",
    "reference_orientation_error",
    "check_joined_kernels",
    "reference_joined_kernels",
]


def _cases():
    rng = np.random.default_rng(3)
    cases = [
        (quat.from_axis_angle([0, 0, 1], 0.7), quat.from_axis_angle([0, 0, 1], 0.2)),
        (quat.from_axis_angle([1, 0, 0], 0.3), quat.IDENTITY.copy()),
        (quat.from_axis_angle([0, 1, 0], 2.5), quat.from_axis_angle([0, 1, 0], -2.5)),
    ]
    for _ in range(4):
        r, q = quat.normalize(rng.normal(size=(2, 4)))
        cases.append((r, q))
    return cases


@checker("orientation error (eq. 4)")
def check_orientation_error(orientation_error) -> str:
    """Check ``orientation_error(r, q)``: the rotation vector ``log(r * q^-1)`` in radians.

    ``r`` and ``q`` are unit quaternions ``[w, x, y, z]``; the answer is a 3-vector whose
    direction is the rotation axis and whose length is the angle (in ``[0, pi]``, the short
    way round) that turns ``q`` into ``r``.
    """
    for n, (r, q) in enumerate(_cases()):
        got = orientation_error(r.copy(), q.copy())
        if got is None:
            raise Mismatch("your function returned None", "return the 3-vector")
        got = np.asarray(got, dtype=float)
        if got.shape != (3,):
            raise Mismatch(
                f"case {n}: returned shape {got.shape}, expected (3,)",
                "return the rotation vector (angle * axis), not a quaternion",
            )
        want = reference_orientation_error(r, q)
        if np.allclose(got, want, atol=1e-9):
            continue
        if np.allclose(got, -want, atol=1e-9):
            raise Mismatch(
                f"case {n}: the error points the wrong way",
                "eq. 4 uses r * q^-1 (from the current q to the reference r), not q * r^-1",
            )
        if np.allclose(got, 0.5 * want, atol=1e-9):
            raise Mismatch(
                f"case {n}: the angle is half what it should be",
                "a quaternion holds half the angle: the rotation vector is 2 atan2(|v|, w) v / |v|",
            )
        angle = np.linalg.norm(want)
        if angle > 1e-9:
            long_way = want - 2.0 * np.pi * want / angle
            if np.allclose(got, long_way, atol=1e-9):
                raise Mismatch(
                    f"case {n}: you took the long way round (angle above pi)",
                    "q and -q are the same rotation: flip the product to w >= 0 first",
                )
        raise Mismatch(
            f"case {n}: expected {np.round(want, 4).tolist()}, got {np.round(got, 4).tolist()}",
            "multiply r by the conjugate of q, then take the logarithm (angle * axis)",
        )
    return f"log(r q^-1) matches the reference on {len(_cases())} cases"


def reference_joined_kernels(durations_s, n_kernels, sigma):
    """Centres (eq. 10) and widths (eq. 11) of a joined primitive, in its normalised time.

    Segment ``j`` (duration ``T_j``, ``T' = sum T_k``) has the centres
    ``c_j^i = T_j (i - 1) / (T' (n - 1)) + sum_{k<j} T_k / T'`` and the widths
    ``sigma T_j / T'``, ``i = 1..n``; the result is two ``(m n,)`` arrays, segment by segment.
    """
    from segdmp.dmp._kernels import TimeKernels

    durations = np.asarray(durations_s, dtype=float)
    total = durations.sum()
    kernels = TimeKernels(n_kernels=int(n_kernels), width=sigma * (n_kernels - 1))
    centres_s, sigmas_s = kernels.centres_and_sigmas(durations)
    return centres_s / total, sigmas_s / total


_JOIN_CASES = (
    ((2.0, 8.0, 2.0), 5, 0.175),
    ((1.0, 1.0), 3, 0.35),
    ((3.0, 0.5, 1.5, 4.0), 50, 0.7 / 49),
)


@checker("joined kernel centres and widths (eqs. 10-11)")
def check_joined_kernels(joined_kernels) -> str:
    """Check ``joined_kernels(durations_s, n_kernels, sigma) -> (centres, widths)``.

    Both ``(m n,)`` arrays in the joined primitive's normalised time ``t / T'``.
    """
    for n, (durations, n_kernels, sigma) in enumerate(_JOIN_CASES):
        got = joined_kernels(np.array(durations), n_kernels, sigma)
        if got is None or len(got) != 2:
            raise Mismatch(f"case {n}: returned {got!r}", "return two arrays: (centres, widths)")
        centres, widths = (np.asarray(a, dtype=float) for a in got)
        want_c, want_w = reference_joined_kernels(durations, n_kernels, sigma)
        if centres.shape != want_c.shape or widths.shape != want_w.shape:
            raise Mismatch(
                f"case {n}: shapes {centres.shape} and {widths.shape}, expected {want_c.shape}",
                "n kernels per segment, all segments one after the other in one flat array",
            )
        total = float(np.sum(durations))
        if not np.allclose(centres, want_c, atol=1e-12):
            if np.allclose(centres, np.linspace(0.0, 1.0, want_c.size), atol=1e-12):
                raise Mismatch(
                    f"case {n}: the centres are spread evenly over the whole primitive",
                    "eq. 10 spaces each segment's n centres over that segment's own share "
                    "T_j / T' of the time, starting at sum_{k<j} T_k / T'",
                )
            local = np.arange(n_kernels) / n_kernels
            starts = np.r_[0.0, np.cumsum(durations)[:-1]]
            open_end = np.concatenate(
                [(s + d * local) / total for s, d in zip(starts, durations, strict=True)]
            )
            if np.allclose(centres, open_end, atol=1e-12):
                raise Mismatch(
                    f"case {n}: each segment's last centre is short of its end",
                    "eq. 10 divides by n - 1: i = 1..n runs from the segment's start to its end",
                )
            no_offset = np.concatenate(
                [d * np.linspace(0.0, 1.0, n_kernels) / total for d in durations]
            )
            if np.allclose(centres, no_offset, atol=1e-12):
                raise Mismatch(
                    f"case {n}: every segment's centres start at 0",
                    "add the offset sum_{k<j} T_k / T' of the segments before",
                )
            k = int(np.argmax(np.abs(centres - want_c)))
            raise Mismatch(
                f"case {n}: centre {k} is {centres[k]:.4f}, expected {want_c[k]:.4f}",
                "c = (T_j (i - 1) / (n - 1) + sum_{k<j} T_k) / T'",
            )
        if not np.allclose(widths, want_w, atol=1e-12):
            if np.allclose(widths, sigma, atol=1e-12):
                raise Mismatch(
                    f"case {n}: the widths are not rescaled",
                    "eq. 11: a segment that takes T_j of T' gets widths sigma T_j / T'",
                )
            if np.allclose(widths, np.repeat(sigma * total / np.array(durations), n_kernels)):
                raise Mismatch(
                    f"case {n}: the widths are scaled the wrong way round",
                    "eq. 11 multiplies by T_j / T' (a short segment has narrow kernels)",
                )
            raise Mismatch(
                f"case {n}: widths {np.round(widths[:3], 5).tolist()}..., expected "
                f"{np.round(want_w[:3], 5).tolist()}...",
                "eq. 11: sigma T_j / T', repeated for the n kernels of segment j",
            )
    return f"eqs. 10-11 match the library's kernels on {len(_JOIN_CASES)} joins"
