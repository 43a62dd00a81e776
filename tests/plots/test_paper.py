"""The paper's curves against their analytic properties."""

import numpy as np
import pytest

from grainflow.plots import paper


def test_q_functions_limits():
    assert paper.q_shear(0.0) == 1.0 and paper.q_shear(1.0) == 0.0
    assert paper.q_x(0.5) == pytest.approx(0.5**1.9)
    assert paper.q_y(0.5) == pytest.approx((1 - 0.5**1.2) ** 1.9)


def test_branches_solve_F_equals_zero():
    delta = np.linspace(0.27, 0.6, 20)
    stable, unstable = paper.rho_branches(delta)
    for rho in (stable, unstable):
        F = rho**2 - 2 * paper.RHO_STAR * rho + paper.RHO_STAR**2 * np.exp(
            -paper.A_EXP * (delta**2 - paper.DELTA_STAR**2))
        np.testing.assert_allclose(F, 0, atol=1e-12)
    assert np.all(np.isnan(paper.rho_branches([0.2])[0]))
    assert paper.rho_branches([paper.DELTA_STAR])[0][0] == pytest.approx(paper.RHO_STAR)


def test_correlation_functions():
    assert paper.g_cs(0.5) == pytest.approx(0.5 * (1 - 7 / 32) / 0.25)
    assert np.isnan(paper.g_fv(0.82, 0.9)) and np.isnan(paper.g_fv(0.9, 0.9))
    # Luding: CS far below nu_0, FV far above, no overflow warnings for tiny m_0
    with np.errstate(all="raise"):
        assert paper.g_luding(0.3, 0.9) == pytest.approx(paper.g_cs(0.3))
        assert paper.g_luding(0.8, 0.9) == pytest.approx(paper.g_fv(0.8, 0.9), rel=1e-3)


def test_measured_g_inverts_the_equation_of_state():
    nu, T, e, G = 0.6, 0.2, 0.9, 3.0
    p = 4 * nu * T / np.pi * (1 + (1 + e) * G)
    assert paper.measured_g(p, nu, T, e) == pytest.approx(G)


def test_kinetic_viscosity_formula():
    nu, T, G = 0.5, 0.04, 2.0
    expected = nu * 0.2 / (2 * np.sqrt(np.pi) * G) * (1 + 2 * G + (1 + 8 / np.pi) * G**2)
    assert paper.kinetic_viscosity(nu, T, G) == pytest.approx(expected)
