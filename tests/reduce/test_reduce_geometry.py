"""Exact circular-segment area fractions against numerical integration."""

import numpy as np
import pytest
from scipy.integrate import quad

from grainflow.reduce.geometry import Bins, area_below, area_fractions


def numeric_fraction(yc, R, lo, hi):
    """Fraction of the disk's area between heights lo and hi, by quadrature of the chord."""
    a, b = max(lo, yc - R), min(hi, yc + R)
    if b <= a:
        return 0.0
    val, _ = quad(lambda y: 2 * np.sqrt(max(R * R - (y - yc) ** 2, 0.0)), a, b, epsabs=1e-13)
    return val / (np.pi * R * R)


def test_area_below_limits_and_half():
    R = np.array([0.4, 0.5, 1.0])
    assert np.allclose(area_below(-R, R), 0.0)
    assert np.allclose(area_below(R, R), np.pi * R * R)
    assert np.allclose(area_below(0.0, R), 0.5 * np.pi * R * R)
    assert np.allclose(area_below(5.0, R), np.pi * R * R)


@pytest.mark.parametrize("yc,R", [(1.0, 0.5), (1.13, 0.47), (0.61, 0.55), (2.0, 1.0), (1.999, 0.9)])
def test_grain_straddling_bins_splits_its_area_exactly(yc, R):
    bins = Bins(0.0, 1.0, 4, 10.0)
    idx, w = area_fractions(np.array([yc]), np.array([R]), bins)
    got = np.zeros(bins.n)
    np.add.at(got, idx[0], w[0])
    expect = [numeric_fraction(yc, R, lo, lo + 1.0) for lo in bins.edges[:-1]]
    assert np.allclose(got, expect, atol=1e-10)
    assert got.sum() == pytest.approx(1.0, abs=1e-12)


def test_fractions_of_many_grains_sum_to_one_and_clip_outside():
    rng = np.random.default_rng(1)
    bins = Bins(0.0, 0.7, 20, 5.0)
    y = rng.uniform(1.2, 12.8, 500)
    R = rng.uniform(0.4, 1.0, 500)
    idx, w = area_fractions(y, R, bins)
    assert np.allclose(w.sum(axis=-1), 1.0, atol=1e-12)
    idx, w = area_fractions(np.array([0.2]), np.array([0.5]), bins)
    assert w.sum() == pytest.approx(1.0 - numeric_fraction(0.2, 0.5, -1.0, 0.0), abs=1e-10)


def test_bins_reject_bad_height():
    with pytest.raises(ValueError, match="bin_height"):
        Bins(0.0, 0.0, 3, 1.0)
    b = Bins.covering(0.0, 10.2, 1.0, 4.0)
    assert b.n == 11 and b.area == 4.0 and np.allclose(b.centres[:2], [0.5, 1.5])
