"""The paper's curves against their analytic properties; the numbers have one owner."""

import ast
from pathlib import Path

import numpy as np
import pytest

from grainflow import paper as published
from grainflow.plots import paper

SRC = Path(__file__).resolve().parents[2] / "src" / "grainflow"


def test_q_functions_limits():
    assert paper.q_shear(0.0) == 1.0 and paper.q_shear(1.0) == 0.0
    assert paper.q_x(0.5) == pytest.approx(0.5**1.9)
    assert paper.q_y(0.5) == pytest.approx((1 - 0.5**1.2) ** 1.9)


def test_branches_solve_F_equals_zero():
    delta = np.linspace(0.27, 0.6, 20)
    stable, unstable = paper.rho_branches(delta)
    for rho in (stable, unstable):
        F = rho**2 - 2 * published.RHO_STAR * rho + published.RHO_STAR**2 * np.exp(
            -published.A * (delta**2 - published.DELTA_STAR**2))
        np.testing.assert_allclose(F, 0, atol=1e-12)
    assert np.all(np.isnan(paper.rho_branches([0.2])[0]))
    assert paper.rho_branches([published.DELTA_STAR])[0][0] == pytest.approx(published.RHO_STAR)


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


def test_the_curve_module_holds_no_numbers_of_its_own():
    """Module-level names of plots/paper.py are functions and imports only: the numbers are in
    grainflow.paper (and the theory's defaults are those numbers, not copies)."""
    tree = ast.parse((SRC / "plots" / "paper.py").read_text())
    assert not [n for n in tree.body if isinstance(n, (ast.Assign, ast.AnnAssign))]
    from grainflow.theory import kinetic, order_parameter

    assert order_parameter.RHO_STAR is published.RHO_STAR and order_parameter.MU_F is published.MU_F
    assert kinetic.NU_C is published.NU_C


def test_calibration_defaults_to_the_paper_and_takes_overrides():
    assert published.calibration() == published.CALIBRATION
    assert published.calibration({"mu_f": 10}) == {**published.CALIBRATION, "mu_f": 10.0}
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['D_paper'\]"):
        published.calibration({"D_paper": {}})


def test_table1_is_read_from_the_table_file(tmp_path):
    table = tmp_path / "t.tsv"
    table.write_text("run\tN\tLx\tLy\tP_e\tV\tF_ratio\tminus_sigma_yx\nA1\t10\t50\t10\t10\t5\t\t4.5\n")
    assert published.table1_sigma_yx(table) == {"A1": 4.5}
    assert published.table1_sigma_yx()["P10V5"] > 0  # this checkout's config/table1.tsv
