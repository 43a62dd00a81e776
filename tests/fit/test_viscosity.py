"""mu_f, the full-stress intercept, the kinetic collapse and full/fluid viscosity on synthetic data."""

import numpy as np
import pytest

from grainflow.fit import viscosity
from grainflow.fit.driver import check_params

from .synthetic import TRUE, make_deep, make_thin


def test_mu_f_thin_and_deep():
    thin = [make_thin(P, seed=k) for k, P in enumerate((20.0, 30.0, 40.0))]
    deep = [make_deep("P10V5", 3)]
    v = viscosity.core(thin, deep, check_params({}, viscosity.PARAMS)).values
    for key in ("mu_f_P20", "mu_f_P30", "mu_f_P40", "mu_f_thin", "mu_f_deep"):
        assert abs(v[key].value - TRUE["mu_f"]) < 3 * v[key].stderr, (key, v[key])
        assert v[key].stderr < 0.05 * TRUE["mu_f"]
    # synthetic -sigma_yx = delta P with gamma_dot -> 0 at delta_2: a finite yield stress
    assert v["full_stress_intercept_P40"].value == pytest.approx(TRUE["delta_2"] * 40, rel=0.15)
    assert v["full_over_fluid_near_solid"].value > 100 * v["full_over_fluid_dilute"].value


def test_full_over_fluid_near_solid_is_1_over_q_on_the_solid_side():
    """Synthetic sigma^f = q(rho) sigma with q = (1 - rho)^alpha: the ratio of the selected
    bins is 1/q of bins with rho >= 0.75, so the median lies in 1/q's range there, with an
    error from the spread of the bins; bins of the sheared zone (rho < 0.75) do not enter."""
    runs = ("P10V5", "P10V50", "P50V5")
    deep = [make_deep(run, seed=k) for k, run in enumerate(runs)]
    out = viscosity.core([], deep, check_params({}, viscosity.PARAMS))
    near = out.values["full_over_fluid_near_solid"]
    rho = np.concatenate([out.residuals[f"near_solid_flowing_{run}"]["rho"] for run in runs])
    assert rho.min() >= 0.75 and out.n_points["full_over_fluid_near_solid"] == rho.size >= 9
    lo, hi = (1 - 0.75) ** -TRUE["alpha"], (1 - rho.max()) ** -TRUE["alpha"]
    assert lo <= near.value <= hi
    assert 0 < near.stderr < near.value


def test_full_over_fluid_near_solid_skipped_without_solid_side_bins():
    """A bed fluidised throughout (rho < 0.75 everywhere) has no value, and says why."""
    ds = make_deep("P10V5", seed=1)
    ds["rho"] = ds["rho"] * 0.5
    out = viscosity.core([], [ds], check_params({}, viscosity.PARAMS))
    assert "full_over_fluid_near_solid" not in out.values
    assert "rho >= 0.75" in out.extra["skipped"]["full_over_fluid_near_solid"]


def test_kinetic_collapse_slope_recovered():
    thin = [make_thin(P, seed=k, kinetic_slope=1.3) for k, P in enumerate((20.0, 40.0))]
    v = viscosity.core(thin, [], check_params({}, viscosity.PARAMS)).values
    c = v["kinetic_collapse_slope"]
    assert abs(c.value - 1.3) < 3 * c.stderr and c.stderr < 0.05
    assert v["kinetic_collapse_spread"].value < 0.05


def test_bad_fraction_rejected():
    with pytest.raises(ValueError, match="small_fraction"):
        viscosity.core([make_thin()], [], {"e_thin": 0.92, "small_fraction": 0.0})


def test_kinetic_slope_with_the_measured_g_is_the_slope_when_g_is_luding():
    """Synthetic steps obey the equation of state with G_L, so the slope with the G they
    measure is the slope with G_L."""
    thin = [make_thin(P, seed=k, kinetic_slope=1.3) for k, P in enumerate((20.0, 40.0))]
    v = viscosity.core(thin, [], check_params({}, viscosity.PARAMS)).values
    own, lud = v["kinetic_collapse_slope_own_g"], v["kinetic_collapse_slope"]
    assert abs(own.value - lud.value) < 0.05 * lud.value and own.stderr < 0.05


def test_kinetic_slope_with_the_measured_g_follows_a_g_that_is_not_luding():
    """Steps whose G is free volume and whose fluid stress is 1.3 mu_kin(that G) gamma_dot:
    the measured-G slope gives 1.3 back, the G_L one does not."""
    thin = [make_thin(P, seed=k, kinetic_slope=1.3, g_model="FV") for k, P in enumerate((20.0, 40.0))]
    v = viscosity.core(thin, [], check_params({}, viscosity.PARAMS)).values
    own, lud = v["kinetic_collapse_slope_own_g"], v["kinetic_collapse_slope"]
    assert abs(own.value - 1.3) < 3 * own.stderr + 0.02
    assert abs(lud.value - 1.3) > 0.1
