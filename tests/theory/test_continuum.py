"""Continuum solver of [GL1]: the time stepper against analytic solutions, convergence, extremes."""


import numpy as np
import pytest

from grainflow.theory import continuum as ct
from grainflow.theory import spectral as sp
from grainflow.theory.order_parameter import fluid_branch, free_energy_slope

H = 40.0


def smooth_delta(N, top=0.45, bottom=0.05):
    """A smooth stress ratio falling from `top` at y = H to `bottom` at y = 0 (zero slope at both ends)."""
    y = sp.cosine_grid(H, N)
    return bottom + (top - bottom) * 0.5 * (1 - np.cos(np.pi * y / H))


@pytest.mark.parametrize("dt", [1e-3, 0.7, 50.0])
def test_pure_diffusion_of_a_cosine_mode_is_exact(dt):
    N, D, m = 32, 2.0, 3
    y = sp.cosine_grid(H, N)
    k = m * np.pi / H
    solver = ct.OrderParameterSolver(np.zeros(N), H, D, dt, reaction=False)
    rho, t = solver.advance(0.4 + 0.3 * np.cos(k * y), 50 * dt)
    np.testing.assert_allclose(rho, 0.4 + 0.3 * np.exp(-D * k * k * t) * np.cos(k * y), atol=1e-13)


def test_transient_is_first_order_in_dt():
    N, D, t_end = 32, 1.0, 4.0
    delta = smooth_delta(N)
    rho0 = 0.5 + 0.4 * np.cos(np.pi * sp.cosine_grid(H, N) / H)
    ref, _ = ct.OrderParameterSolver(delta, H, D, t_end / 4096).advance(rho0, t_end)
    errs = [np.max(np.abs(ct.OrderParameterSolver(delta, H, D, t_end / n).advance(rho0, t_end)[0] - ref))
            for n in (32, 64, 128)]
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 1.7) & (ratios < 2.3)), errs


def test_stationary_state_satisfies_the_ode_and_is_dt_independent():
    N, D = 64, 4.0
    delta = smooth_delta(N)
    rho_a, info = ct.solve_stationary(delta, H, D, dt=0.1, tol=1e-10)
    rho_b, _ = ct.solve_stationary(delta, H, D, dt=20.0, tol=1e-10)
    assert info["residual"] < 1e-10
    assert np.max(np.abs(rho_a - rho_b)) < 1e-8
    # independent check of the residual with a finite-difference Laplacian on a fine interpolation
    a = sp.coefficients(rho_a)
    y = np.linspace(5, H - 5, 200)
    h = 1e-3
    lap = (sp.evaluate(a, y + h, H) - 2 * sp.evaluate(a, y, H) + sp.evaluate(a, y - h, H)) / h ** 2
    d = sp.evaluate(sp.coefficients(delta), y, H)
    assert np.max(np.abs(D * lap + free_energy_slope(sp.evaluate(a, y, H), d))) < 1e-4
    # solid at depth, fluid near the top
    assert rho_a[0] == pytest.approx(1.0, abs=1e-3) and rho_a[-1] < 0.2


def test_spectral_convergence_in_the_number_of_modes():
    D = 10.0
    ys = np.linspace(0, 1, 400)
    sols = {N: sp.evaluate(sp.coefficients(ct.solve_stationary(smooth_delta(N), H, D, dt=1.0, tol=1e-12)[0]), ys, 1.0)
            for N in (16, 24, 32, 128)}
    errs = [np.max(np.abs(sols[N] - sols[128])) for N in (16, 24, 32)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-6 and errs[0] / errs[2] > 100, errs


def test_far_below_delta_star_everything_jams():
    N = 32
    delta = np.full(N, 0.05)
    rho, info = ct.solve_stationary(delta, H, 1.0, rho0=np.full(N, 0.3), tol=1e-10)
    np.testing.assert_allclose(rho, 1.0, atol=1e-9)


def test_far_above_delta_star_everything_fluidizes():
    N = 32
    delta = np.full(N, 0.8)
    rho, _ = ct.solve_stationary(delta, H, 1.0, rho0=np.full(N, 0.95), tol=1e-10)
    np.testing.assert_allclose(rho, fluid_branch(0.8), atol=1e-9)


def test_vanishing_diffusion_gives_a_sharp_bounded_front():
    N = 128
    delta = smooth_delta(N)
    rho, info = ct.solve_stationary(delta, H, 1e-8, dt=1.0, tol=1e-9)
    assert np.all(np.isfinite(rho))
    assert -1e-3 < rho.min() and rho.max() < 1 + 1e-3
    jumps = np.abs(np.diff(rho))
    assert jumps.max() > 0.3          # the front spans at most one cell
    assert np.sort(jumps)[-2] < 0.05


def test_very_stiff_steps_stay_stable_and_agree():
    N, D = 256, 50.0
    delta = smooth_delta(N)
    rho_big, info = ct.solve_stationary(delta, H, D, dt=1e4, tol=1e-9, max_time=1e9)
    rho_small, _ = ct.solve_stationary(delta, H, D, dt=0.5, tol=1e-9)
    assert np.max(np.abs(rho_big - rho_small)) < 1e-6


def test_not_stationary_raises():
    with pytest.raises(ct.ConvergenceError, match="not stationary"):
        ct.solve_stationary(smooth_delta(32), H, 1.0, dt=0.1, max_time=1.0)


def test_velocity_profile_limits():
    N = 16
    y = np.linspace(0, H, 9)
    np.testing.assert_allclose(ct.velocity_profile(np.zeros(N), y, H, -6.0, mu_f=12.0), 0.5 * y, atol=1e-12)
    np.testing.assert_allclose(ct.velocity_profile(np.ones(N), y, H, 6.0), 0.0, atol=1e-15)


def test_mass_above_constant_density():
    y = np.arange(20) + 0.5
    yy = np.linspace(0, 20, 41)
    np.testing.assert_allclose(ct.mass_above(y, np.full(20, 0.8), yy, 20.0), 4 / np.pi * 0.8 * (20 - yy), atol=1e-12)
