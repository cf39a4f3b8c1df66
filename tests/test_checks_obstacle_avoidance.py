"""The notebook-09 checker passes eq. 1 and catches the typical wrong answers."""

from __future__ import annotations

import numpy as np

from segdmp.checks import obstacle_avoidance as oa


def _eq1(position, obstacle, gamma, influence_m):
    offset = np.asarray(position) - np.asarray(obstacle)
    d = np.linalg.norm(offset)
    if d >= influence_m:
        return np.zeros(3)
    return gamma / d**2 * (1.0 - d / influence_m) ** 2 * offset / d


def test_reference_passes_inside_and_outside():
    result = oa.check_repulsive_force(_eq1)
    assert result.passed, str(result)
    assert "inside" in result.message and "outside" in result.message


def test_the_reports_listing_without_the_square_fails():
    def unsquared(position, obstacle, gamma, influence_m):
        offset = np.asarray(position) - np.asarray(obstacle)
        d = np.linalg.norm(offset)
        if d >= influence_m:
            return np.zeros(3)
        return gamma / d**2 * (1.0 - d / influence_m) * offset / d

    result = oa.check_repulsive_force(unsquared)
    assert result.status == "failed"
    assert "squares" in result.hint


def test_no_cut_off_outside_the_radius_fails():
    def no_cut_off(position, obstacle, gamma, influence_m):
        offset = np.asarray(position) - np.asarray(obstacle)
        d = np.linalg.norm(offset)
        return gamma / d**2 * (1.0 - d / influence_m) ** 2 * offset / d

    result = oa.check_repulsive_force(no_cut_off)
    assert result.status == "failed"
    assert "outside" in result.message and "exactly 0" in result.hint


def test_attracting_instead_of_repelling_fails():
    result = oa.check_repulsive_force(lambda p, o, g, r: -_eq1(p, o, g, r))
    assert result.status == "failed"
    assert "pushes away" in result.hint


def test_stub_is_not_done():
    def stub(position, obstacle, gamma, influence_m):
        raise NotImplementedError()

    assert oa.check_repulsive_force(stub).status == "not_done"


def _firas(position, obstacle, eta, rho, power=2, sign=1.0):
    offset = position - obstacle
    d = np.linalg.norm(offset)
    if d >= rho:
        return np.zeros(3)
    return sign * eta * (1 / d - 1 / rho) / d**power * offset / d


def test_gradient_written_from_the_potential_passes():
    assert oa.check_potential_gradient(_firas).passed


def test_gradient_wrong_answers_fail_with_hints():
    attracting = oa.check_potential_gradient(lambda p, o, e, r: _firas(p, o, e, r, sign=-1.0))
    assert "MINUS" in attracting.hint
    one_power = oa.check_potential_gradient(lambda p, o, e, r: _firas(p, o, e, r, power=1))
    assert "not -1/d" in one_power.hint
    no_cut = oa.check_potential_gradient(lambda p, o, e, r: _firas(p, o, e, 10.0))
    assert not no_cut.passed
