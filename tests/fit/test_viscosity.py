"""mu_f, the full-stress intercept, the kinetic collapse and full/fluid viscosity on synthetic data."""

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
    assert v["full_over_fluid_dense"].value > 100 * v["full_over_fluid_dilute"].value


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
