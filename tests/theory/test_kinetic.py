"""Kinetic theory: correlation functions, their edges, and the transport coefficients."""

import warnings

import numpy as np
import pytest

from grainflow.theory import kinetic as kt


def test_carnahan_starling_values_and_dilute_limit():
    assert kt.g_carnahan_starling(0.5) == pytest.approx(0.5 * (1 - 7 * 0.5 / 16) / 0.25)
    nu = np.array([1e-8, 1e-4])
    np.testing.assert_allclose(kt.g_carnahan_starling(nu) / nu, 1.0, rtol=1e-3)
    assert kt.g_carnahan_starling(0.0) == 0.0
    assert np.isinf(kt.g_carnahan_starling(1.0))
    with pytest.raises(ValueError, match="nu"):
        kt.g_carnahan_starling(1.2)


def test_free_volume_formula_pole_and_beyond():
    e, nu = 0.92, 0.7
    assert kt.g_free_volume(nu, e) == pytest.approx(1 / ((1 + e) * (np.sqrt(0.82 / nu) - 1)))
    assert kt.g_free_volume(0.0, e) == 0.0
    assert np.isinf(kt.g_free_volume(0.82, e))
    with pytest.warns(RuntimeWarning, match="beyond nu_c"):
        g = kt.g_free_volume(np.array([0.5, 0.83]), e)
    assert np.isfinite(g[0]) and np.isnan(g[1])


def test_free_volume_diverges_like_inverse_distance_to_nu_c():
    # G_FV ~ 2 nu_c / ((1+e)(nu_c - nu)) as nu -> nu_c
    e, eps = 0.82, np.array([1e-3, 1e-5, 1e-7])
    g = kt.g_free_volume(0.82 - eps, e)
    np.testing.assert_allclose(g * (1 + e) * eps / (2 * 0.82), 1.0, rtol=2e-3)
    assert np.all(np.diff(g) > 0)


def test_luding_interpolates_and_never_overflows():
    e = 0.92
    nu = np.linspace(0.0, 0.81, 400)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warning from the sigmoid
        g = kt.g_luding(nu, e)
        s = kt.luding_weight(np.array([0.0, 50.0]), m_0=1e-6)
    np.testing.assert_array_equal(s, [0.0, 1.0])
    assert np.all(np.isfinite(g)) and np.all(np.diff(g) > 0)
    low, high = nu < 0.6, nu > 0.8
    np.testing.assert_allclose(g[low], kt.g_carnahan_starling(nu[low]), rtol=1e-3)
    np.testing.assert_allclose(g[high], kt.g_free_volume(nu[high], e), rtol=1e-3)
    assert kt.luding_weight(0.7) == 0.5
    assert np.isinf(kt.g_luding(0.82, e))
    with pytest.warns(RuntimeWarning):
        assert np.isnan(kt.g_luding(0.9, e))


def test_g_ramp_up_to_nu_c_is_monotone_and_finite():
    nu = 0.82 * (1 - np.logspace(-9, 0, 200))[::-1]
    for model in ("CS", "FV", "L"):
        g = kt.correlation(nu, model, 0.9)
        assert np.all(np.isfinite(g)), model
        assert np.all(np.diff(g) >= 0), model
    with pytest.raises(ValueError, match="model"):
        kt.correlation(0.5, "XX", 0.9)


def test_negative_density_and_bad_e_rejected():
    with pytest.raises(ValueError, match="nu = -0.1"):
        kt.g_luding(-0.1, 0.9)
    with pytest.raises(ValueError, match="e = 1.5"):
        kt.g_free_volume(0.5, 1.5)


def test_measured_g_inverts_the_equation_of_state():
    e, nu, T = 0.92, np.array([0.3, 0.6, 0.78]), np.array([2.0, 0.5, 0.01])
    G = kt.g_luding(nu, e)
    p = kt.pressure(nu, T, G, e)
    np.testing.assert_allclose(kt.g_measured(p, nu, T, e), G, rtol=1e-12)
    assert np.isnan(kt.g_measured(1.0, 0.0, 1.0, e)) and np.isnan(kt.g_measured(1.0, 0.5, 0.0, e))


def test_transport_coefficients_formulas():
    nu, T, G, e = 0.5, 4.0, 1.7, 0.8
    sq = np.sqrt(T)
    assert kt.shear_viscosity(nu, T, G) == pytest.approx(
        nu * sq / (2 * np.sqrt(np.pi) * G) * (1 + 2 * G + (1 + 8 / np.pi) * G * G))
    assert kt.bulk_viscosity(nu, T, G) == pytest.approx(8 * nu * G * sq / np.pi ** 1.5)
    assert kt.conductivity(nu, T, G) == pytest.approx(
        2 * nu * sq / (np.sqrt(np.pi) * G) * (1 + 3 * G + (9 / 4 + 4 / np.pi) * G * G))
    assert kt.dissipation(nu, T, G, e) == pytest.approx(16 * nu * G * T ** 1.5 / np.pi ** 1.5 * (1 - e * e))
    # ideal-gas limit of the equation of state: p = n m T with n = 4 nu/pi, m = 1
    assert kt.pressure(nu, T, 0.0, e) == pytest.approx(4 * nu * T / np.pi)
    assert kt.dissipation(nu, T, G, 1.0) == 0.0


def test_transport_coefficients_at_the_edges():
    T = 1.0
    # dilute limit: nu/G -> 1, mu -> sqrt(T)/(2 sqrt(pi)), kappa -> 2 sqrt(T)/sqrt(pi)
    assert kt.shear_viscosity(0.0, T, 0.0) == pytest.approx(1 / (2 * np.sqrt(np.pi)))
    assert kt.conductivity(0.0, T, 0.0) == pytest.approx(2 / np.sqrt(np.pi))
    nu = 1e-6
    assert kt.shear_viscosity(nu, T, kt.g_carnahan_starling(nu)) == pytest.approx(
        1 / (2 * np.sqrt(np.pi)), rel=1e-4)
    # the pole: viscosity diverges at nu_c
    assert np.isinf(kt.shear_viscosity(0.82, T, kt.g_luding(0.82, 0.9)))
    with pytest.raises(ValueError, match="T = -1"):
        kt.shear_viscosity(0.5, -1.0, 1.0)
