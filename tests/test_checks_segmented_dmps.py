"""The checkers of notebook 05: the references pass, typical wrong answers fail with a hint."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp import quaternion as quat
from segdmp.checks import segmented_dmps
from segdmp.dmp import CartesianDMP
from segdmp.experiments import insertion_path_error_m
from segdmp.segment import retreat_along_path

# -- the approach point ----------------------------------------------------------------------


def walk_back(positions_m, end_index, distance_m):
    """A student's loop: walk back from the end until the path length reaches the distance."""
    travelled, i = 0.0, end_index
    while i > 0 and travelled < distance_m:
        travelled += float(np.linalg.norm(positions_m[i] - positions_m[i - 1]))
        i -= 1
    return i


def straight_line(positions_m, end_index, distance_m):
    chord = np.linalg.norm(positions_m[end_index] - positions_m[: end_index + 1], axis=1)
    candidates = np.flatnonzero(chord >= distance_m)
    return int(candidates[-1]) if candidates.size else 0


def test_reference_approach_point_passes():
    result = segmented_dmps.check_approach_point(segmented_dmps.reference_approach_point)
    assert result.passed, str(result)
    assert result.status == "passed"


def test_a_students_loop_passes():
    result = segmented_dmps.check_approach_point(walk_back)
    assert result.passed, str(result)


def test_straight_line_distance_fails_and_says_so():
    result = segmented_dmps.check_approach_point(straight_line)
    assert result.status == "failed"
    assert "straight-line" in result.message
    assert "along the path" in result.hint


def test_one_sample_too_close_fails():
    def first_with_less(positions_m, end_index, distance_m):
        i = retreat_along_path(positions_m, end_index, distance_m)
        return min(i + 1, end_index) if distance_m > 0 else i

    result = segmented_dmps.check_approach_point(first_with_less)
    assert result.status == "failed"
    assert "one sample too close" in result.message
    assert "AT LEAST" in result.hint


def test_strict_inequality_fails_on_the_exact_tie():
    def strictly_more(positions_m, end_index, distance_m):
        steps = np.linalg.norm(np.diff(positions_m, axis=0), axis=1)
        travelled = np.concatenate([[0.0], np.cumsum(steps)])
        remaining = travelled[end_index] - travelled[: end_index + 1]
        candidates = np.flatnonzero(remaining > distance_m)
        return int(candidates[-1]) if candidates.size else 0

    result = segmented_dmps.check_approach_point(strictly_more)
    assert result.status == "failed"
    assert "exact tie" in result.message
    assert ">=" in result.hint


def test_negative_index_for_a_short_path_fails():
    def minus_one_when_short(positions_m, end_index, distance_m):
        steps = np.linalg.norm(np.diff(positions_m[: end_index + 1], axis=0), axis=1)
        if steps.sum() < distance_m:
            return -1
        return retreat_along_path(positions_m, end_index, distance_m)

    result = segmented_dmps.check_approach_point(minus_one_when_short)
    assert result.status == "failed"
    assert "outside [0, end_index]" in result.message
    assert "return 0" in result.hint


def test_returning_a_position_instead_of_an_index_fails():
    def position(positions_m, end_index, distance_m):
        return positions_m[retreat_along_path(positions_m, end_index, distance_m)]

    result = segmented_dmps.check_approach_point(position)
    assert result.status == "failed"
    assert "not an integer index" in result.message


def test_changing_the_input_fails():
    def destructive(positions_m, end_index, distance_m):
        answer = retreat_along_path(positions_m, end_index, distance_m)
        positions_m -= positions_m[0]
        return answer

    result = segmented_dmps.check_approach_point(destructive)
    assert result.status == "failed"
    assert "changed positions_m" in result.message


def test_stubs_are_not_done():
    def stub(*args):
        raise NotImplementedError()

    for check in (
        segmented_dmps.check_approach_point,
        segmented_dmps.check_translated_insertion,
        segmented_dmps.check_rotated_insertion,
    ):
        assert check(stub).status == "not_done"


N_APPROACH_CASES = len(segmented_dmps._approach_cases())


@settings(deadline=None, max_examples=25)
@given(
    wrong_when=st.integers(min_value=0, max_value=N_APPROACH_CASES - 1),
    shift=st.sampled_from([-2, -1, 1, 3]),
)
def test_any_single_wrong_case_is_caught(wrong_when, shift):
    """A candidate right everywhere but on one case fails."""
    calls = []

    def nearly_right(positions_m, end_index, distance_m):
        calls.append(None)
        answer = retreat_along_path(positions_m, end_index, distance_m)
        return answer + shift if len(calls) - 1 == wrong_when else answer

    result = segmented_dmps.check_approach_point(nearly_right)
    assert result.status == "failed", str(result)


# -- translating the insertion ---------------------------------------------------------------


def test_reference_translation_passes():
    result = segmented_dmps.check_translated_insertion(
        segmented_dmps.reference_translated_insertion
    )
    assert result.passed, str(result)


def test_translation_the_wrong_way_fails():
    result = segmented_dmps.check_translated_insertion(lambda p, o: p - o)
    assert "wrong way" in result.message


def test_translation_in_millimetres_fails():
    result = segmented_dmps.check_translated_insertion(lambda p, o: p + 1000 * o)
    assert "units" in result.message


def test_moving_only_the_goal_fails_like_a_regular_dmp():
    def blended(p, o):
        s = np.linspace(0.0, 1.0, len(p))[:, None]
        return p + s * o

    result = segmented_dmps.check_translated_insertion(blended)
    assert result.status == "failed"
    assert "did not move the same" in result.message
    assert "regular DMP" in result.hint


def test_translating_in_place_fails():
    def in_place(p, o):
        p += o
        return p

    result = segmented_dmps.check_translated_insertion(in_place)
    assert "changed positions_m" in result.message


def test_wrong_shape_fails():
    result = segmented_dmps.check_translated_insertion(lambda p, o: (p + o)[:, :2])
    assert "shape" in result.message


def test_reference_translation_is_the_dmps_translation():
    """Translating a whole CartesianDMP moves its rollout exactly like the reference."""
    path = segmented_dmps._insertion_path(3)
    t = np.arange(len(path)) / 125.0
    q = np.tile(quat.IDENTITY, (len(path), 1))
    dmp = CartesianDMP.fit(t, path, q, n_kernels=20)
    offset = np.array([0.01, -0.005, 0.0])
    moved = dmp.translated(offset).rollout(t_s=t).positions
    expected = segmented_dmps.reference_translated_insertion(dmp.rollout(t_s=t).positions, offset)
    np.testing.assert_allclose(moved, expected, atol=1e-9)


# -- turning the insertion -------------------------------------------------------------------


def test_reference_rotation_passes():
    result = segmented_dmps.check_rotated_insertion(segmented_dmps.reference_rotated_insertion)
    assert result.passed, str(result)


def test_rotation_about_the_origin_fails():
    def about_origin(p, yaw, axis_point):
        return segmented_dmps.reference_rotated_insertion(p, yaw, np.zeros(3))

    result = segmented_dmps.check_rotated_insertion(about_origin)
    assert "origin" in result.message
    assert "subtract axis_point_m" in result.hint


def test_rotation_the_wrong_way_fails():
    def clockwise(p, yaw, axis_point):
        return segmented_dmps.reference_rotated_insertion(p, -yaw, axis_point)

    result = segmented_dmps.check_rotated_insertion(clockwise)
    assert "wrong way" in result.message


def test_rotation_about_the_first_sample_fails():
    def about_start(p, yaw, axis_point):
        return segmented_dmps.reference_rotated_insertion(p, yaw, p[0])

    result = segmented_dmps.check_rotated_insertion(about_start)
    assert "first sample" in result.message


def test_rotation_in_degrees_twice_fails():
    def double_conversion(p, yaw, axis_point):
        return segmented_dmps.reference_rotated_insertion(p, np.radians(yaw), axis_point)

    result = segmented_dmps.check_rotated_insertion(double_conversion)
    assert "radians twice" in result.message


def test_rotation_about_a_horizontal_axis_fails():
    def about_x(p, yaw, axis_point):
        rotation = quat.to_matrix(quat.from_axis_angle(np.array([1.0, 0.0, 0.0]), yaw))
        return axis_point + (p - axis_point) @ rotation.T

    result = segmented_dmps.check_rotated_insertion(about_x)
    assert "heights changed" in result.message


@pytest.mark.parametrize("yaw", [0.4, -1.2])
def test_reference_rotation_agrees_with_the_library(yaw):
    """The reference is the library's: the DMP's rotated rollout and the path-error metric."""
    path = segmented_dmps._insertion_path(4)
    offset = np.array([0.0, 0.01, 0.0])
    moved = segmented_dmps.reference_rotated_insertion(path + offset, yaw, path[-1] + offset)
    assert insertion_path_error_m(moved, path, offset, yaw) < 1e-12
    assert insertion_path_error_m(path + offset, path, offset, yaw) > 1e-4  # it does turn

    t = np.arange(len(path)) / 125.0
    q = np.tile(quat.IDENTITY, (len(path), 1))
    dmp = CartesianDMP.fit(t, path, q, n_kernels=20)
    turn = quat.from_axis_angle(np.array([0.0, 0.0, 1.0]), yaw)
    turned = dmp.rotated(turn, centre_m=path[-1]).rollout(t_s=t).positions
    expected = segmented_dmps.reference_rotated_insertion(
        dmp.rollout(t_s=t).positions, yaw, path[-1]
    )
    np.testing.assert_allclose(turned, expected, atol=1e-9)
