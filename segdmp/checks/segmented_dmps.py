"""Checkers for notebook 05, segmented DMPs: the approach point and moving the insertion.

The approach point (paper Sec. IV-B.3) is found by retreating a path length from the detected
insertion's end; the reference is :func:`segdmp.segment.retreat_along_path`. Generalizing to a
new insertion pose moves the insertion phase rigidly: translated by the target's offset and
turned about the hole's vertical axis by the target's yaw, the same motion that
:meth:`segdmp.experiments.TaskPrimitive.generalized` gives the insertion segment and against
which :func:`segdmp.experiments.insertion_path_error_m` measures an executed path.
"""

from __future__ import annotations

import operator

import numpy as np

from segdmp import quaternion as quat
from segdmp.checks._core import Mismatch, checker
from segdmp.segment import retreat_along_path

__all__ = [
    "check_approach_point",
    "check_translated_insertion",
    "check_rotated_insertion",
    "reference_approach_point",
    "reference_translated_insertion",
    "reference_rotated_insertion",
]

reference_approach_point = retreat_along_path
"""The approach-point exercise's reference answer: :func:`segdmp.segment.retreat_along_path`."""

_TOLERANCE_M = 1e-9


def reference_translated_insertion(positions_m, offset_m) -> np.ndarray:
    """The insertion path moved rigidly by ``offset_m``: :math:`p'_k = p_k + \\Delta`.

    Every sample moves by the same offset, so the path keeps its shape and its direction into
    the hole (the paper's segmented generalization, Sec. IV-B.3).
    """
    return np.asarray(positions_m, dtype=float) + np.asarray(offset_m, dtype=float).reshape(3)


def reference_rotated_insertion(positions_m, yaw_rad: float, axis_point_m) -> np.ndarray:
    """The insertion path turned by ``yaw_rad`` about the vertical line through ``axis_point_m``.

    :math:`p'_k = c + R_z(\\psi)\\,(p_k - c)` with :math:`c` the axis point (its height does not
    matter) and :math:`R_z` the rotation about the base frame's z axis, counter-clockwise seen
    from above for :math:`\\psi > 0`.
    """
    p = np.asarray(positions_m, dtype=float)
    centre = np.asarray(axis_point_m, dtype=float).reshape(3)
    rotation = quat.to_matrix(quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), float(yaw_rad)))
    return centre + (p - centre) @ rotation.T


# -- the approach point ---------------------------------------------------------------------


def _step_path(steps_m: np.ndarray) -> np.ndarray:
    """A path along x whose sample spacings are ``steps_m`` (binary-exact steps give exact ties)."""
    x = np.concatenate([[0.0], np.cumsum(steps_m)])
    return np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])


def _approach_cases() -> list[tuple[str, np.ndarray, int, float]]:
    """(description, positions, end_index, distance) cases with a known answer."""
    rng = np.random.default_rng(5)
    cases = []
    # Random wiggly paths; the distance lies halfway between two samples' remaining path
    # lengths, so no candidate is decided by round-off.
    for n in range(4):
        steps = rng.normal(scale=0.004, size=(120, 3)) + np.array([0.0, 0.002, -0.001])
        positions = np.cumsum(np.vstack([[0.3, -0.2, 0.1], steps]), axis=0)
        end = int(rng.integers(80, 120))
        travelled = np.concatenate(
            [[0.0], np.cumsum(np.linalg.norm(np.diff(positions, axis=0), axis=1))]
        )
        remaining = travelled[end] - travelled[: end + 1]
        k = int(rng.integers(end - 30, end - 2))
        distance = 0.5 * (remaining[k] + remaining[k + 1])
        cases.append((f"random path {n}", positions, end, float(distance)))
    # A half circle of radius 30 mm: the path is much longer than the chord.
    angle = np.linspace(0.0, np.pi, 91)
    circle = np.column_stack([0.03 * np.cos(angle), 0.03 * np.sin(angle), 0.1 + 0.0 * angle])
    cases.append(("half circle (r = 30 mm)", circle, 90, 0.05))
    # Exact ties: 1/64 m steps, so "at least distance_m" includes the sample exactly 5 steps back.
    cases.append(("straight line, exact tie", _step_path(np.full(20, 1 / 64)), 15, 5 / 64))
    # A pause (repeated samples) right where the distance is reached: the last of them counts.
    paused = _step_path(np.array([1 / 64] * 8 + [0.0] * 3 + [1 / 64] * 6))
    cases.append(("a pause at the approach point", paused, 15, 4 / 64))
    cases.append(("zero distance", _step_path(np.full(10, 1 / 64)), 7, 0.0))
    cases.append(("path shorter than the distance", _step_path(np.full(10, 1 / 64)), 9, 1.0))
    cases.append(("end_index = 0", _step_path(np.full(5, 1 / 64)), 0, 0.05))
    return cases


def _straight_line_answer(positions: np.ndarray, end: int, distance: float) -> int:
    chord = np.linalg.norm(positions[end] - positions[: end + 1], axis=1)
    candidates = np.flatnonzero(chord >= distance)
    return int(candidates[-1]) if candidates.size else 0


def _as_index(value, where: str) -> int:
    if value is None:
        raise Mismatch(f"{where}: your function returned None", "return the sample index (an int)")
    if isinstance(value, (bool, np.bool_)):
        raise Mismatch(f"{where}: returned a bool", "return the sample index (an int)")
    try:
        return operator.index(value)
    except TypeError:
        raise Mismatch(
            f"{where}: returned {type(value).__name__} {value!r}, not an integer index",
            "return one int (e.g. int(i)), not a float, an array or a position",
        ) from None


@checker("the approach point")
def check_approach_point(approach_point) -> str:
    """Check ``approach_point(positions_m, end_index, distance_m)``.

    The answer is the last sample index ``i <= end_index`` whose path length to ``end_index``,
    :math:`\\sum_{k=i}^{end-1} \\lVert p_{k+1} - p_k \\rVert`, is at least ``distance_m``; 0 when
    the whole path before ``end_index`` is shorter. Compared with
    :func:`segdmp.segment.retreat_along_path` on random and curved paths, an exact tie, a pause,
    and edge cases; the positions must be left unchanged.
    """
    cases = _approach_cases()
    for name, positions, end, distance in cases:
        where = f"{name} (end_index={end}, distance_m={distance:.6g})"
        given = positions.copy()
        got = _as_index(approach_point(given, end, distance), where)
        if not np.array_equal(given, positions):
            raise Mismatch(
                f"{where}: your function changed positions_m",
                "compute the path lengths into a new array; do not modify the input",
            )
        want = reference_approach_point(positions, end, distance)
        if got == want:
            continue
        if not 0 <= got <= end:
            raise Mismatch(
                f"{where}: returned {got}, outside [0, end_index] = [0, {end}]",
                "the approach point lies on the path before the insertion end; when the path "
                "is too short, return 0 (the first sample)",
            )
        if got == _straight_line_answer(positions, end, distance):
            raise Mismatch(
                f"{where}: expected sample {want}, got {got}, the answer for the straight-line "
                "distance to the end point",
                "the paper retreats along the path: add up the point-to-point distances "
                "|p[k+1] - p[k]| from the sample back to end_index, not |p[end] - p[i]|",
            )
        if got == want + 1:
            raise Mismatch(
                f"{where}: expected sample {want}, got {got}, one sample too close to the end",
                "return the last sample with AT LEAST distance_m of path to the end, not the "
                "first one with less",
            )
        if got == want - 1 and name.endswith("tie"):
            raise Mismatch(
                f"{where}: expected sample {want}, got {got}: the sample exactly distance_m "
                "back is not counted",
                "'at least' means >=: a sample exactly distance_m of path away is the answer",
            )
        raise Mismatch(
            f"{where}: expected sample {want}, got {got}",
            "walk back from end_index adding |p[k] - p[k-1]| until the sum reaches distance_m; "
            "the sample where it does is the answer",
        )
    return f"matches segdmp.segment.retreat_along_path on {len(cases)} cases"


# -- moving the insertion -------------------------------------------------------------------


def _insertion_path(seed: int) -> np.ndarray:
    """A demonstrated-looking insertion: a slanted descent, then straight down into the hole."""
    rng = np.random.default_rng(seed)
    hole = np.array([0.45, 0.15, 0.038]) + rng.normal(scale=0.01, size=3)
    above = hole + np.array([0.0, 0.0, 0.045]) + np.append(rng.normal(scale=0.006, size=2), 0.0)
    s = np.linspace(0.0, 1.0, 25)[:, None]
    descent = above + s * (hole + np.array([0.0, 0.0, 0.012]) - above)
    down = hole + np.array([0.0, 0.0, 0.012]) * (1.0 - np.linspace(0.0, 1.0, 15)[1:, None])
    path = np.vstack([descent, down])
    return path + rng.normal(scale=5e-5, size=path.shape)


def _check_output(got, positions: np.ndarray, given: np.ndarray, where: str) -> np.ndarray:
    if got is None:
        raise Mismatch(f"{where}: your function returned None", "return the (M, 3) positions")
    got = np.asarray(got, dtype=float)
    if got.shape != positions.shape:
        raise Mismatch(
            f"{where}: returned shape {got.shape}, expected {positions.shape}",
            "return one moved position per demonstrated sample, an (M, 3) array",
        )
    if not np.array_equal(given, positions):
        raise Mismatch(
            f"{where}: your function changed positions_m",
            "return a new array (positions_m + ...) instead of updating the input in place",
        )
    return got


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.allclose(a, b, rtol=0.0, atol=_TOLERANCE_M))


@checker("translating the insertion")
def check_translated_insertion(translated_insertion) -> str:
    """Check ``translated_insertion(positions_m, offset_m)``: the path moved rigidly.

    ``positions_m`` is the (M, 3) demonstrated insertion in metres, ``offset_m`` the target's
    (3,) offset in metres; the answer is every sample moved by the offset (the inputs left
    unchanged).
    """
    offsets = [
        np.array([0.01, 0.0, 0.0]),
        np.array([0.0, -0.015, 0.0]),
        np.array([0.0, 0.0, 0.0]),
        np.array([0.003, 0.004, -0.001]),
        np.array([-0.012, 0.007, 0.002]),
    ]
    for n, offset in enumerate(offsets):
        positions = _insertion_path(n)
        where = f"case {n} (offset {np.round(1000 * offset, 1).tolist()} mm)"
        given, given_offset = positions.copy(), offset.copy()
        got = _check_output(translated_insertion(given, given_offset), positions, given, where)
        want = reference_translated_insertion(positions, offset)
        if _close(got, want):
            continue
        if _close(got, positions - offset):
            raise Mismatch(
                f"{where}: the path moved the wrong way",
                "the target moved by +offset_m, so every sample moves by +offset_m",
            )
        if _close(got, positions + 1000.0 * offset) or _close(got, positions + offset / 1000.0):
            raise Mismatch(
                f"{where}: the path moved by the offset in the wrong units",
                "positions_m and offset_m are both in metres: add them as they are",
            )
        if _close(got[-1], want[-1]) and not _close(got[0], want[0]):
            raise Mismatch(
                f"{where}: the end reaches the new target but the start of the insertion did "
                f"not move the same (it is {1000 * np.linalg.norm(got[0] - want[0]):.2f} mm off)",
                "that bends the path, as a regular DMP does when only its goal moves; a rigid "
                "translation adds the same offset to every sample",
            )
        worst = int(np.argmax(np.linalg.norm(got - want, axis=1)))
        raise Mismatch(
            f"{where}: sample {worst} is {np.round(got[worst], 5).tolist()}, expected "
            f"{np.round(want[worst], 5).tolist()}",
            "add offset_m to every row of positions_m",
        )
    return f"rigid translation matches on {len(offsets)} offsets"


@checker("turning the insertion about the hole axis")
def check_rotated_insertion(rotated_insertion) -> str:
    """Check ``rotated_insertion(positions_m, yaw_rad, axis_point_m)``.

    The answer is every sample turned by ``yaw_rad`` (radians, counter-clockwise seen from
    above) about the vertical line through ``axis_point_m``:
    :math:`c + R_z(\\psi)(p_k - c)`. The cases include the library's own convention, the
    demonstrated insertion moved by an offset and turned about the vertical through its moved
    end, checked also with :func:`segdmp.experiments.insertion_path_error_m` (zero for an
    exact rigid move).
    """
    from segdmp.experiments import insertion_path_error_m

    cases = []
    for n, yaw in enumerate((0.3, -0.5, np.pi / 2, 0.0, 1.1)):
        positions = _insertion_path(10 + n)
        offset = np.array([0.004 * n - 0.008, 0.003 * n, 0.0])
        # The library's convention: the hole axis is the vertical through the insertion end.
        cases.append((yaw, positions + offset, positions[-1] + offset, positions, offset))
    rng = np.random.default_rng(7)
    for n in range(2):
        positions = _insertion_path(20 + n)
        cases.append((float(rng.uniform(-1.0, 1.0)), positions, rng.normal(size=3), None, None))
    for n, (yaw, positions, axis_point, demonstrated, offset) in enumerate(cases):
        where = f"case {n} (yaw {np.degrees(yaw):.1f} deg)"
        given, given_axis = positions.copy(), axis_point.copy()
        got = _check_output(rotated_insertion(given, yaw, given_axis), positions, given, where)
        want = reference_rotated_insertion(positions, yaw, axis_point)
        if _close(got, want):
            if demonstrated is not None:
                error = insertion_path_error_m(got, demonstrated, offset, yaw)
                if error > 1e-6:  # cannot happen when the reference agrees with the library
                    raise Mismatch(
                        f"{where}: {1000 * error:.3f} mm from the library's moved path",
                        "report this to the course staff: reference and library disagree",
                    )
            continue
        if not _close(got[:, 2], positions[:, 2]):
            raise Mismatch(
                f"{where}: the heights changed",
                "a turn about the vertical keeps every z: rotate only x and y (about the z axis)",
            )
        if _close(got, reference_rotated_insertion(positions, -yaw, axis_point)):
            raise Mismatch(
                f"{where}: the path turned the wrong way",
                "a positive yaw turns counter-clockwise seen from above: x' = c x - s y, "
                "y' = s x + c y (c = cos yaw, s = sin yaw) in coordinates relative to the axis",
            )
        if _close(got, reference_rotated_insertion(positions, yaw, np.zeros(3))):
            raise Mismatch(
                f"{where}: the path turned about the base frame's origin, not the hole axis",
                "subtract axis_point_m, rotate, then add axis_point_m back",
            )
        if _close(got, reference_rotated_insertion(positions, yaw, positions[0])):
            raise Mismatch(
                f"{where}: the path turned about its first sample, not the hole axis",
                "turn about the vertical through axis_point_m (the hole)",
            )
        if yaw and _close(got, reference_rotated_insertion(positions, np.radians(yaw), axis_point)):
            raise Mismatch(
                f"{where}: the turn is far too small: the angle was converted to radians twice",
                "yaw_rad is already in radians: use it as it is",
            )
        worst = int(np.argmax(np.linalg.norm(got - want, axis=1)))
        raise Mismatch(
            f"{where}: sample {worst} is {np.round(got[worst], 5).tolist()}, expected "
            f"{np.round(want[worst], 5).tolist()}",
            "p' = c + R_z(yaw) (p - c) with c = axis_point_m",
        )
    return f"the turn about the hole axis matches on {len(cases)} cases"
