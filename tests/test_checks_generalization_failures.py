"""The notebook-07 checkers pass the reference answers and catch the typical wrong ones."""

from __future__ import annotations

import math

import numpy as np

from segdmp._stats import wilson_interval
from segdmp.checks import generalization_failures as gf


def test_the_wilson_interval_passes():
    result = gf.check_wilson_interval(wilson_interval)
    assert result.passed, str(result)


def test_the_wald_interval_fails_with_its_name():
    def wald(k, n):
        p = k / n
        half = 1.96 * math.sqrt(p * (1 - p) / n)
        return p - half, p + half

    result = gf.check_wilson_interval(wald)
    assert result.status == "failed" and "Wald" in result.hint


def test_percent_a_90_percent_interval_and_swapped_bounds_fail():
    percent = gf.check_wilson_interval(lambda k, n: tuple(100 * v for v in wilson_interval(k, n)))
    assert percent.status == "failed" and "percent" in percent.hint
    ninety = gf.check_wilson_interval(lambda k, n: wilson_interval(k, n, z=1.645))
    assert ninety.status == "failed" and "1.96" in ninety.hint
    swapped = gf.check_wilson_interval(lambda k, n: wilson_interval(k, n)[::-1])
    assert swapped.status == "failed" and "lower bound first" in swapped.hint


def test_a_non_pair_and_an_unfinished_exercise_are_reported():
    assert gf.check_wilson_interval(lambda k, n: k / n).status == "failed"

    def stub(k, n):
        raise NotImplementedError()

    assert gf.check_wilson_interval(stub).status == "not_done"


def _spiral(pitch_m, n_turns, points_per_turn, *, swap=False, radius_per_rad=False, deg=False):
    k = np.arange(int(round(n_turns * points_per_turn)) + 1)
    theta = k * (360.0 if deg else 2 * math.pi) / points_per_turn
    radius = pitch_m * theta / (360.0 if deg else 2 * math.pi)
    if radius_per_rad:
        radius = pitch_m * theta
    x, y = radius * np.cos(theta), radius * np.sin(theta)
    return np.stack([y, x] if swap else [x, y], axis=1)


def test_the_archimedean_spiral_passes():
    result = gf.check_spiral_points(_spiral)
    assert result.passed, str(result)


def test_typical_spiral_mistakes_fail_with_a_hint():
    swapped = gf.check_spiral_points(lambda *a: _spiral(*a, swap=True))
    assert swapped.status == "failed" and "+x" in swapped.hint
    per_rad = gf.check_spiral_points(lambda *a: _spiral(*a, radius_per_rad=True))
    assert per_rad.status == "failed" and "one pitch" in per_rad.hint
    degrees = gf.check_spiral_points(lambda *a: _spiral(*a, deg=True))
    assert degrees.status == "failed" and "radians" in degrees.hint
    short = gf.check_spiral_points(lambda *a: _spiral(*a)[:-1])
    assert short.status == "failed" and "shape" in short.message
