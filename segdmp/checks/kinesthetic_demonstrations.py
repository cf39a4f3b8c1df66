"""Checkers for notebook 01, kinesthetic demonstrations: the contact-onset exercise."""

from __future__ import annotations

import dataclasses

import numpy as np

from segdmp.checks._core import Mismatch, checker
from segdmp.data import SAMPLE_RATE_HZ, Demonstration

__all__ = [
    "check_contact_onset",
    "reference_contact_onset",
    "contact_onset_cases",
    "check_contact_force",
    "reference_contact_force",
]


def reference_contact_onset(demo: Demonstration, threshold_N: float, min_duration_s: float):
    """The library's rule, :func:`segdmp.segment._contact.contact_onset`."""
    from segdmp.segment._contact import contact_onset

    return contact_onset(demo, threshold_N, min_duration_s)


@dataclasses.dataclass(frozen=True)
class OnsetCase:
    """A synthetic demonstration whose contact onset is known by construction."""

    name: str
    demo: Demonstration
    threshold_N: float
    min_duration_s: float
    expected: int | None
    hint: str


def _synthetic(name: str, n: int, grasp: int, pieces, seed: int) -> Demonstration:
    """``n`` samples at 125 Hz, gripper closed from ``grasp``, quiet sensor noise (0.1 N) plus
    force plateaus ``(start, stop, [Fx, Fy, Fz])``."""
    rng = np.random.default_rng(seed)
    force = rng.normal(0.0, 0.1, (n, 3))
    for start, stop, value in pieces:
        force[start:stop] = value
    gripper = np.zeros(n, dtype=np.int8)
    gripper[grasp:] = 1
    return Demonstration(
        t_s=np.arange(n) / SAMPLE_RATE_HZ,
        position_m=np.zeros((n, 3)),
        quaternion_wxyz=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
        force_N=force,
        gripper_command=gripper,
        source=f"<check case {name!r}>",
    )


def contact_onset_cases() -> list[OnsetCase]:
    """The cases the checker runs (fixed seeds: the same every time)."""
    cases = []

    def add(name, n, grasp, pieces, expected, hint, threshold=3.0, duration=0.1):
        demo = _synthetic(name, n, grasp, pieces, seed=len(cases))
        cases.append(OnsetCase(name, demo, threshold, duration, expected, hint))

    add(
        "a plain push after the grasp",
        600,
        100,
        [(300, 420, [0.0, 0.0, -6.0])],
        300,
        "find the first sample whose force norm is above threshold_N",
    )
    add(
        "pushing before the grasp",
        600,
        250,
        [(50, 150, [0.0, 0.0, 8.0]), (400, 500, [0.0, 0.0, -5.0])],
        400,
        "only samples at or after the grasp count (the first sample with gripper_command 1)",
    )
    add(
        "a push still on when the gripper closes",
        600,
        200,
        [(150, 300, [0.0, 0.0, 7.0])],
        200,
        "a run that starts before the grasp counts from the grasp sample",
    )
    add(
        "a sideways push",
        600,
        100,
        [(250, 350, [4.0, -3.0, 0.0])],
        250,
        "use the norm of all three force components, not Fz alone",
    )
    add(
        "a 5-sample spike, then contact",
        600,
        100,
        [(200, 205, [0.0, 0.0, 25.0]), (350, 450, [0.0, 0.0, -4.0])],
        350,
        "the force must stay above the threshold for min_duration_s; a spike does not count",
    )
    add(
        "a plateau exactly at the threshold",
        600,
        100,
        [(200, 300, [0.0, 0.0, 3.0]), (400, 500, [0.0, 0.0, 3.5])],
        400,
        "exceeds means strictly greater than threshold_N",
    )
    add(
        "no contact at all",
        400,
        100,
        [],
        None,
        "return None when the force never stays above the threshold",
    )
    add(
        "contact cut off by the end of the recording",
        400,
        100,
        [(390, 400, [0.0, 0.0, 9.0])],
        None,
        "a run that ends with the recording, shorter than min_duration_s, is not a contact",
    )
    add(
        "a longer minimum duration",
        800,
        100,
        [(200, 250, [0.0, 0.0, 6.0]), (300, 400, [0.0, 0.0, 6.0])],
        300,
        "min_duration_s is in seconds: at 125 Hz, 0.5 s is 62.5 samples (use t_s)",
        duration=0.5,
    )
    add(
        "a lower threshold",
        600,
        100,
        [(200, 300, [0.0, 0.0, 0.9]), (400, 500, [0.0, 0.0, 1.2])],
        400,
        "use the threshold_N you are given",
        threshold=1.0,
    )
    return cases


@checker("contact onset")
def check_contact_onset(contact_onset_index) -> str:
    """Check ``contact_onset_index(demo, threshold_N, min_duration_s) -> int or None``."""
    cases = contact_onset_cases()
    for case in cases:
        got = contact_onset_index(case.demo, case.threshold_N, case.min_duration_s)
        if isinstance(got, bool) or (got is not None and not isinstance(got, (int, np.integer))):
            raise Mismatch(
                f"case {case.name!r}: returned {got!r} of type {type(got).__name__}",
                "return a sample index (an int, e.g. int(k)) or None, not a time or a mask",
            )
        got = None if got is None else int(got)
        if got == case.expected:
            continue
        want = "None" if case.expected is None else f"sample {case.expected}"
        found = "None" if got is None else f"sample {got}"
        raise Mismatch(f"case {case.name!r}: expected {want}, got {found}", case.hint)
    return f"matches the known onset on {len(cases)} demonstrations, edge cases included"


def reference_contact_force(quaternion_wxyz, reading_N, human_force_N) -> np.ndarray:
    """The contact force in the base frame: ``R reading - F_human``.

    The sensor reads ``F_FT = R^T (F_human + F_contact)`` in the tool frame (``R`` the tool's
    orientation, :func:`segdmp.quaternion.rotate`), so ``F_contact = R F_FT - F_human``.
    """
    from segdmp import quaternion

    return quaternion.rotate(quaternion_wxyz, reading_N) - np.asarray(human_force_N, dtype=float)


def _contact_force_cases():
    from segdmp import quaternion

    rng = np.random.default_rng(11)
    cases = [
        # tool pointing down (turned 180 deg about x): the frames differ by the sign of y and z
        (
            np.tile(quaternion.from_axis_angle([1.0, 0.0, 0.0], np.pi), (2, 1)),
            np.array([[0.0, 0.0, 5.0], [1.0, 2.0, -3.0]]),
            np.array([[0.0, 0.0, -5.0], [0.5, 0.0, 0.0]]),
        )
    ]
    n = 6
    cases.append(
        (
            quaternion.normalize(rng.normal(size=(n, 4))),
            rng.normal(0.0, 5.0, (n, 3)),
            rng.normal(0.0, 5.0, (n, 3)),
        )
    )
    return cases


@checker("the contact force from the reading")
def check_contact_force(contact_force) -> str:
    """Check ``contact_force(quaternion_wxyz, reading_N, human_force_N)``: ``R F_FT - F_human``.

    Arrays of shape (N, 4), (N, 3), (N, 3); the result is (N, 3), newtons, base frame.
    """
    from segdmp import quaternion

    for n, (q, reading, human) in enumerate(_contact_force_cases()):
        got = contact_force(q.copy(), reading.copy(), human.copy())
        if got is None:
            raise Mismatch("your function returned None", "return the (N, 3) contact force")
        got = np.asarray(got, dtype=float)
        want = reference_contact_force(q, reading, human)
        if got.shape != want.shape:
            raise Mismatch(
                f"case {n}: returned shape {got.shape}, expected {want.shape}",
                "one force (3 numbers) per sample",
            )
        if np.allclose(got, want, atol=1e-9):
            continue
        if np.allclose(got, reading - human, atol=1e-9):
            raise Mismatch(
                f"case {n}: the reading was used in the tool frame",
                "the reading is in the tool frame, the hand's force in the base frame: rotate "
                "the reading into the base frame first, quaternion.rotate(q, reading)",
            )
        if np.allclose(got, quaternion.rotate(quaternion.conjugate(q), reading) - human, atol=1e-9):
            raise Mismatch(
                f"case {n}: the reading was rotated the wrong way",
                "F_FT = R^T F in the base frame, so F = R F_FT: rotate by q, not by its conjugate",
            )
        if np.allclose(got, reference_contact_force(q, reading, -human), atol=1e-9):
            raise Mismatch(
                f"case {n}: the hand's force was added",
                "the reading is the sum of hand and contact: subtract the hand's force",
            )
        raise Mismatch(
            f"case {n}: expected {np.round(want[0], 3).tolist()} for the first sample, got "
            f"{np.round(got[0], 3).tolist()}",
            "contact = quaternion.rotate(q, reading) - human_force",
        )
    return "R F_FT - F_human matches the reference, the tool pointing down and at random turns"
