"""Fit machinery: coverage of the stated uncertainties, effective variance, block bootstrap."""

import numpy as np
import pytest
import xarray as xr

from grainflow.fit.common import (bootstrap, fit_through_origin, median_se, pressure_key, pressure_of,
                                  resample, weighted_fit)


def test_weighted_fit_stderr_has_the_right_coverage():
    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 20)
    sy = 0.1 * (1 + x)
    hits, z = 0, []
    for _ in range(300):
        y = 1.0 + 2.0 * x + rng.normal(size=x.size) * sy
        fit = weighted_fit(lambda x, a, b: a + b * x, x, y, sy, [0.0, 1.0])
        z.append((fit.params[1] - 2.0) / fit.stderr[1])
    z = np.abs(np.asarray(z))
    assert 0.60 < np.mean(z < 1) < 0.78           # ~68 % inside one stderr
    assert np.mean(z < 3) > 0.98


def test_effective_variance_accounts_for_x_errors():
    rng = np.random.default_rng(4)
    x_true = np.linspace(1, 5, 25)
    sx, sy = 0.2, 0.05
    z_with, z_without = [], []
    for _ in range(200):
        x = x_true + rng.normal(size=x_true.size) * sx
        y = 3.0 * x_true + rng.normal(size=x_true.size) * sy
        a = fit_through_origin(x, y, np.full(x.size, sy), np.full(x.size, sx))
        b = fit_through_origin(x, y, np.full(x.size, sy))
        z_with.append(abs(a.params[0] - 3.0) / a.stderr[0])
        z_without.append(abs(b.params[0] - 3.0) / (b.stderr[0] / max(1.0, b.birge)))
    assert 0.58 < np.mean(np.asarray(z_with) < 1) < 0.80
    assert np.mean(np.asarray(z_without) < 1) < 0.3    # ignoring x errors: overconfident


def test_birge_ratio_inflates_underestimated_errors():
    rng = np.random.default_rng(5)
    x = np.linspace(0, 1, 50)
    y = 2 * x + rng.normal(size=x.size) * 0.3
    fit = weighted_fit(lambda x, m: m * x, x, y, 0.1, [1.0])
    assert fit.birge == pytest.approx(3.0, rel=0.25)
    plain = np.sqrt(1 / np.sum(x * x / (0.1 ** 2 + (1e-3 * np.max(np.abs(y))) ** 2)))
    assert fit.stderr[0] == pytest.approx(plain * fit.birge, rel=0.05)


def test_fit_needs_enough_points():
    with pytest.raises(ValueError, match="usable point"):
        weighted_fit(lambda x, a, b: a + b * x, [1.0, np.nan], [1.0, 2.0], 0.1, [0, 1])


def _thin_like(nb=6, nstep=4, seed=0):
    rng = np.random.default_rng(seed)
    b = rng.normal(size=(nstep, nb)) + np.arange(nstep)[:, None]
    b[0, -2:] = np.nan
    n = np.isfinite(b).sum(axis=1)
    return xr.Dataset({"x": ("step", np.nanmean(b, axis=1)),
                       "x_se": ("step", np.nanstd(b, axis=1, ddof=1) / np.sqrt(n)),
                       "x_blocks": (("step", "block"), b)})


def test_resample_thin_spread_matches_the_standard_error():
    ds = _thin_like(nb=12)
    rng = np.random.default_rng(1)
    before = ds["x"].values.copy()
    draws = np.array([resample(ds, rng)["x"].values for _ in range(2000)])
    np.testing.assert_array_equal(ds["x"].values, before)
    assert np.all(np.isfinite(draws))
    n = np.isfinite(ds["x_blocks"].values).sum(axis=1)
    expected = ds["x_se"].values * np.sqrt((n - 1) / n)   # bootstrap std of a mean
    np.testing.assert_allclose(draws.std(axis=0), expected, rtol=0.1)
    # steps draw independently
    assert abs(np.corrcoef(draws[:, 1], draws[:, 2])[0, 1]) < 0.1


def test_resample_deep_shares_the_draw_over_bins():
    nb, ny = 8, 5
    b = np.repeat(np.arange(nb, dtype=float)[:, None], ny, axis=1)
    ds = xr.Dataset({"x": ("y", b.mean(axis=0)), "x_blocks": (("block", "y"), b),
                     "p_blocks": ("block", np.arange(nb, dtype=float))}, attrs={"p": 3.5})
    out = resample(ds, np.random.default_rng(2))
    v = out["x"].values
    assert np.all(v == v[0])
    assert out.attrs["p"] == pytest.approx(v[0])
    assert ds.attrs["p"] == 3.5 and np.all(ds["x"].values == 3.5)     # the input is untouched


def test_resample_without_blocks_is_parametric():
    ds = xr.Dataset({"x": ("step", np.zeros(1000)), "x_se": ("step", np.full(1000, 2.0))})
    out = resample(ds, np.random.default_rng(0))
    assert out["x"].std() == pytest.approx(2.0, rel=0.1)


def test_bootstrap_of_a_mean():
    ds = _thin_like(nb=20, nstep=1, seed=3)
    boot, good = bootstrap(lambda g: {"m": float(g[0][0]["x"].values[0])}, [[ds]], n_boot=400, seed=1)
    assert good == 400
    assert boot["m"] == pytest.approx(float(ds["x_se"].values[0]) * np.sqrt(19 / 20), rel=0.15)


def test_median_se_is_the_asymptotic_error_of_a_median():
    """The median of n normal values has se sqrt(pi/2) sigma / sqrt(n); resampling gives it,
    the same for the same values, and no error below 3 values."""
    values = np.random.default_rng(5).normal(3.0, 2.0, 400)
    med, err = median_se(values)
    assert med == np.median(values)
    assert err == pytest.approx(np.sqrt(np.pi / 2) * 2.0 / np.sqrt(400), rel=0.2)
    assert median_se(values) == (med, err)
    assert np.isnan(median_se([1.0, 2.0])[1])


def test_pressure_from_the_attribute_only():
    assert pressure_of(xr.Dataset(attrs={"P": 40.0})) == 40.0
    with pytest.raises(ValueError, match="P22.5_ramp.nc: attribute P = nan"):
        pressure_of(xr.Dataset(attrs={"P": np.nan}), "results/x/P22.5_ramp.nc")  # the name is not read
    with pytest.raises(ValueError, match="ramp.nc: attribute P = None"):
        pressure_of(xr.Dataset(), "ramp.nc")
    assert pressure_key(40.0) == "40" and pressure_key(22.5) == "22.5"
