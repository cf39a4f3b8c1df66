"""The carry-distance checker of notebook 00: passes the reference, names the usual mistakes."""

from __future__ import annotations

import numpy as np

from segdmp.checks import welcome


def test_reference_passes():
    result = welcome.check_carry_distance(welcome.reference_carry_distance)
    assert result.passed, str(result)


def test_three_d_distance_and_millimetres_fail_with_hints():
    def three_d(pick, place):
        return np.linalg.norm(place - pick), place[2] - pick[2]

    def millimetres(pick, place):
        return 1000 * np.linalg.norm(place[:2] - pick[:2]), place[2] - pick[2]

    assert "straight-line" in welcome.check_carry_distance(three_d).message
    assert "millimetres" in welcome.check_carry_distance(millimetres).message


def test_wrong_sign_of_rise_and_stub():
    def flipped(pick, place):
        return np.linalg.norm(place[:2] - pick[:2]), pick[2] - place[2]

    assert "wrong sign" in welcome.check_carry_distance(flipped).message

    def stub(pick, place):
        raise NotImplementedError()

    assert welcome.check_carry_distance(stub).status == "not_done"
