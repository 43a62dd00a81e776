"""Two-disk collision and energy-drift probes against analytic results."""

import math

import numpy as np
import pytest

from grainflow.dem import Material
from grainflow.study import collision

RATIOS = (20, 40, 80)


def order(ratios, errors):
    """Observed convergence order: slope of log(error) against log(t_c/dt)."""
    return -np.polyfit(np.log(ratios), np.log(errors), 1)[0]


def test_analytic_values_match_spec():
    # SPEC.md section 2: k_n = 2e5, gamma_n = 16.7, m_e = 1/2 -> t_c = 4.97e-3, e = 0.92
    t_c, e = collision.analytic_collision(Material(gamma_n=16.7, clamp_fn=False))
    assert t_c == pytest.approx(4.97e-3, abs=5e-6)
    assert e == pytest.approx(0.92, abs=5e-4)


def test_clamped_collision_is_shorter_and_more_elastic():
    m = Material(gamma_n=16.7, clamp_fn=True)
    t_free, e_free = collision.analytic_collision(m, clamp=False)
    t_clamp, e_clamp = collision.analytic_collision(m)
    # the force vanishes before the overlap does, while the disks still separate
    assert t_clamp < t_free and e_clamp > e_free
    # elastic limit: the clamp never acts
    assert collision.analytic_collision(Material(gamma_n=0.0), clamp=True) == \
        pytest.approx(collision.analytic_collision(Material(gamma_n=0.0), clamp=False))


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
def test_damped_restitution_error_is_first_order(integrator):
    # the damping force jumps to 2 gamma_n m_e v0 at the first touch, which a fixed
    # step resolves only to within one step: the e error is O(dt) for both schemes
    m = Material.from_restitution(0.92, 0.5, clamp_fn=False)
    t_c, e = collision.analytic_collision(m)
    errors = [collision.collision_errors(m, m.collision_time() / r, integrator)["e_abs"]
              for r in RATIOS]
    assert errors[0] > errors[1] > errors[2]
    assert 0.7 < order(RATIOS, errors) < 1.6
    assert errors[-1] / e < 2e-3


def test_elastic_collision_orders():
    # force continuous at the touch (gamma_n = 0): Verlet's t_c error is O(dt^2),
    # Gear's higher order; e stays 1 to O(dt^3) (phase-averaged)
    m = Material(gamma_n=0.0, mu=0.5, clamp_fn=False)
    verlet = [collision.collision_errors(m, m.collision_time() / r, "verlet") for r in RATIOS]
    gear = [collision.collision_errors(m, m.collision_time() / r, "gear") for r in RATIOS]
    assert 1.7 < order(RATIOS, [v["t_c_abs"] for v in verlet]) < 2.4
    assert order(RATIOS, [g["t_c_abs"] for g in gear]) > 2.4
    assert all(v["e_abs"] < 1e-3 for v in verlet)
    assert gear[-1]["t_c_abs"] < verlet[-1]["t_c_abs"]


def test_phase_is_checked():
    with pytest.raises(ValueError, match="phase"):
        collision.head_on_collision(Material(), 1e-4, "verlet", phase=1.0)


def test_elastic_gas_conserves_energy_better_with_smaller_dt():
    m = Material(gamma_n=0.0, mu=0.0)
    coarse = collision.energy_drift(m.collision_time() / 10, "verlet", 12, 8.0, 5.0, 0.4, 1.0, 3)
    fine = collision.energy_drift(m.collision_time() / 80, "verlet", 12, 8.0, 5.0, 0.4, 1.0, 3)
    assert fine["max_dev"] < coarse["max_dev"]
    assert fine["max_dev"] < 1e-3
    assert math.isfinite(coarse["drift"]) and coarse["cost"].particle_steps > 0


@pytest.mark.parametrize("e", [0.999, 0.5, 0.1])
@pytest.mark.parametrize("clamp", [False, True])
def test_extreme_restitutions_match_the_analytic_law(e, clamp):
    # near-elastic and strongly damped contacts, with and without the F_n clamp:
    # the engine converges to the analytic e and t_c of that law (first order)
    m = Material.from_restitution(e, 0.5, clamp_fn=clamp)
    t_c, e_ref = collision.analytic_collision(m)
    coarse = collision.collision_errors(m, m.collision_time() / 50, "verlet")
    fine = collision.collision_errors(m, m.collision_time() / 200, "verlet")
    assert fine["e"] == pytest.approx(e_ref, rel=0.03)
    assert fine["t_c"] == pytest.approx(t_c, rel=0.01)
    if e <= 0.5:
        assert fine["e_abs"] < coarse["e_abs"] / 2
    if clamp:  # the clamped law is a different collision: checked against its own solution
        assert e_ref > e
