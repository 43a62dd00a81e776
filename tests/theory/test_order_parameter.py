"""Order-parameter model: [FF], its branches, stability and the q functions."""

import numpy as np
import pytest

from grainflow.theory import order_parameter as op


def test_branches_are_zeros_of_F():
    delta = np.linspace(0.261, 1.0, 50)
    for branch in (op.fluid_branch(delta), op.unstable_branch(delta), np.ones_like(delta)):
        np.testing.assert_allclose(op.free_energy_slope(branch, delta), 0.0, atol=1e-12)


def test_fluid_branch_values():
    # the paper's P = 40 yield point: delta = 12.6/40 gives rho ~ 0.15 (Sec. V.A)
    assert op.fluid_branch(12.6 / 40) == pytest.approx(0.157, abs=2e-3)
    assert op.fluid_branch(0.26) == pytest.approx(0.6)
    assert op.unstable_branch(0.26) == pytest.approx(0.6)
    assert op.fluid_branch(10.0) == pytest.approx(0.0, abs=1e-12)
    assert np.isnan(op.fluid_branch(0.2))
    assert op.fluid_branch(0.2, clip=True) == pytest.approx(0.6)


def test_stability_of_branches():
    # dF/drho < 0 is stable under [GL1]: d rho/dt = F
    delta = np.array([0.3, 0.5, 1.0])
    assert np.all(op.free_energy_slope_drho(op.fluid_branch(delta), delta) < 0)
    assert np.all(op.free_energy_slope_drho(op.unstable_branch(delta[:1]), delta[:1]) > 0)
    assert op.free_energy_slope_drho(1.0, 0.1) < 0          # solid stable below delta_*
    dc = op.solid_unstable_delta()
    assert op.free_energy_slope_drho(1.0, dc) == pytest.approx(0.0, abs=1e-12)
    assert op.free_energy_slope_drho(1.0, dc * 1.01) > 0
    assert np.isinf(op.solid_unstable_delta(rho_star=0.4))


def test_derivative_matches_finite_difference():
    rho, delta, h = np.linspace(0, 1, 11), 0.35, 1e-6
    fd = (op.free_energy_slope(rho + h, delta) - op.free_energy_slope(rho - h, delta)) / (2 * h)
    np.testing.assert_allclose(op.free_energy_slope_drho(rho, delta), fd, atol=1e-8)


def test_q_functions_limits_and_values():
    assert op.q_shear(0.0) == 1.0 and op.q_x(0.0) == 1.0 and op.q_y(0.0) == 1.0
    assert op.q_shear(1.0) == 0.0 and op.q_x(1.0) == 0.0 and op.q_y(1.0) == 0.0
    eps = 1e-4
    assert op.q_shear(1 - eps) == pytest.approx(eps ** 2.5)
    assert op.q_y(1 - eps) == pytest.approx((1.2 * eps) ** 1.9, rel=1e-3)
    assert op.q_shear(0.5) == pytest.approx(0.5 ** 2.5)
    assert op.fluid_stress(-10.0, 0.5, "yx") == pytest.approx(-10 * 0.5 ** 2.5)
    assert op.fluid_stress(10.0, 0.5, "yy") == pytest.approx(10 * (1 - 0.5 ** 1.2) ** 1.9)
    with pytest.raises(ValueError, match="rho = 1.1"):
        op.q_shear(1.1)
    with pytest.raises(ValueError, match="component"):
        op.fluid_stress(1.0, 0.5, "zz")


def test_bad_constants_rejected():
    with pytest.raises(ValueError, match="rho_star"):
        op.free_energy_slope(0.5, 0.3, rho_star=1.5)
    with pytest.raises(ValueError, match="delta = -0.1"):
        op.stress_factor(-0.1)
