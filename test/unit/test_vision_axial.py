"""Axial statistics: angles are axes mod pi; +89 and -89 degrees are 2 degrees apart."""
import math

import numpy as np
import pytest

from fastorient.vision.axial import (axial_difference, axial_median, axial_spread, plain_median,
                                     wrap_axial)

D = math.radians


def test_wrap_axial_range_and_ends():
    assert wrap_axial(math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_axial(-math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_axial(D(100)) == pytest.approx(D(-80))
    assert wrap_axial(D(-100)) == pytest.approx(D(80))
    assert wrap_axial(D(370)) == pytest.approx(D(10))
    a = wrap_axial(np.linspace(-10, 10, 1001))
    assert np.all(a > -math.pi / 2) and np.all(a <= math.pi / 2 + 1e-12)
    assert isinstance(wrap_axial(0.3), float)


def test_wrap_axial_stays_in_range_an_ulp_off_the_seams():
    # Rounding in a + pi floor((pi/2 - a) / pi) alone would give just above +pi/2 here.
    edges = [math.nextafter(-math.pi / 2, 0.0), math.nextafter(-5 * math.pi / 2, 0.0)]
    for a in edges + [math.nextafter(math.pi / 2, 1.0), math.nextafter(-math.pi / 2, -1.0)]:
        w = wrap_axial(a)
        assert -math.pi / 2 < w <= math.pi / 2 and abs(math.sin(2 * (w - a))) < 1e-12
    arr = wrap_axial(np.array(edges))
    assert np.all(arr > -math.pi / 2) and np.all(arr <= math.pi / 2)
    assert math.isnan(wrap_axial(float("nan"))) and math.isnan(wrap_axial(math.inf))


def test_axial_difference_across_the_seam():
    assert axial_difference(D(89), D(-89)) == pytest.approx(D(-2))
    assert axial_difference(D(-89), D(89)) == pytest.approx(D(2))


def test_axial_median_across_plus_minus_90():
    angles = [D(a) for a in (88, 89, -89, -88, 87, -87, 89.5)]
    med = axial_median(angles)
    assert abs(axial_difference(med, D(89.5))) < D(2)
    # balanced around the seam, the paper's plain median averages -86 and 86 into 0 degrees:
    # the perpendicular of the truth
    skewed = [D(a) for a in (89, 88, 87, -89, -88, -86, -87, 86)]
    assert abs(axial_difference(axial_median(skewed), D(90))) < D(3)
    assert abs(axial_difference(plain_median(skewed), D(90))) > D(80)
    assert axial_spread(skewed) < D(3)


def test_axial_median_ignores_outliers_and_is_rotation_equivariant():
    rng = np.random.default_rng(1)
    base = D(30) + rng.normal(0, D(1), 15)
    base[:3] = D(-60)  # three perpendicular outliers
    assert abs(axial_difference(axial_median(base), D(30))) < D(1.5)
    for shift in (D(50), D(75), D(-120)):
        assert abs(axial_difference(axial_median(base + shift), D(30) + shift)) < D(1.5)


def test_axial_spread():
    assert axial_spread([0.4] * 5) == 0.0
    small = axial_spread([D(-1), D(0), D(1)])
    assert small == pytest.approx(np.std([D(-1), 0, D(1)]), rel=0.01)
    assert axial_spread([D(89), D(-89)]) == pytest.approx(D(1), rel=0.01)
    assert axial_spread([0, D(45), D(90), D(135)]) == math.inf


@pytest.mark.parametrize("bad", [[], [math.nan], [0.1, math.inf]])
def test_bad_angles(bad):
    with pytest.raises(ValueError):
        axial_median(bad)
    with pytest.raises(ValueError):
        axial_spread(bad)
