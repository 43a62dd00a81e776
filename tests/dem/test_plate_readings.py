"""Plate readings: the time-averaged plate force (exact for constant and linear
forces, the plate's momentum balance), its reset, and the cheap readings."""

import numba
import numpy as np
import pytest

from dem_helpers import random_bed
from grainflow.dem import EngineSettings, Material, PlateControl, Simulation, make_state, plate_chain
from grainflow.dem.warm import tiny_sheared_bed


def grain_on_plate_grain(delta, vy=0.0, mass=None, gravity=0.0, material=None):
    """One free grain (R = 0.5) straight above a grain of a fixed bottom plate
    chain (R = 1, at x = 1), overlapping it by ``delta``."""
    Lx = 10.0
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    x = np.concatenate([bx, [1.0]])
    y = np.concatenate([by, [1.5 - delta]])
    r = np.concatenate([br, [0.5]])
    masses = np.concatenate([(2 * br) ** 2, [1.0 if mass is None else mass]])
    state = make_state(x, y, r, Lx, body=np.concatenate([bb, [0]]), mass=masses,
                       vy=np.concatenate([np.zeros(bx.size), [vy]]))
    material = Material(mu=0.5) if material is None else material
    return Simulation(state, material, EngineSettings(gravity=gravity), {1: PlateControl("fixed")})


def test_constant_force_gives_its_exact_mean():
    """A grain of weight m g = 1 resting at its equilibrium overlap m g / k_n
    pushes the plate with exactly -1 along y at every step, so every mean is -1."""
    mat = Material(mu=0.5)
    sim = grain_on_plate_grain(1.0 / mat.k_n, gravity=1.0, material=mat)
    sim.run(500)
    r = sim.plate_reading()
    assert r.span == pytest.approx(500 * sim.settings.dt, rel=1e-12)
    assert r.fy_mean[0] == pytest.approx(-1.0, rel=1e-9)
    assert r.fx_mean[0] == pytest.approx(0.0, abs=1e-12)
    assert r.fy[0] == pytest.approx(-1.0, rel=1e-9)
    assert np.isnan(r.fy_mean[1]) and np.isnan(r.y[1])


def test_linear_force_gives_its_exact_mean_per_interval():
    """A grain too heavy to be slowed (m = 1e15) approaches the plate at constant
    speed; without damping the force k_n delta(t) is linear in t, and the mean
    over each interval between readings is k_n times the mean overlap."""
    mat = Material(gamma_n=0.0, mu=0.0)
    v, delta0, dt = 0.1, 1e-4, 1e-4
    sim = grain_on_plate_grain(delta0, vy=-v, mass=1e15, material=mat)
    sim.plate_reading()  # starts the interval at t = 0 (it already runs from construction)
    for n in (100, 37, 250):
        d_start = delta0 + v * sim.time
        sim.run(n)
        d_end = delta0 + v * sim.time
        r = sim.plate_reading()
        assert r.span == pytest.approx(n * dt, rel=1e-12)
        assert r.fy_mean[0] == pytest.approx(-mat.k_n * 0.5 * (d_start + d_end), rel=1e-9)
        assert r.fy[0] == pytest.approx(-mat.k_n * d_end, rel=1e-9)
        # the last step's force is the largest: the mean differs from it by k_n v span / 2
        assert r.fy[0] - r.fy_mean[0] == pytest.approx(-0.5 * mat.k_n * v * n * dt, rel=1e-6)


@pytest.mark.parametrize("threads", [1] + ([2] if numba.config.NUMBA_NUM_THREADS >= 2 else []))
def test_mean_force_is_the_plates_momentum_balance(threads):
    """With Verlet the mean is the impulse the plate received over the span:
    M (v_y(t1) - v_y(t0)) / span = <F_y> + external load, to round-off, for a
    loaded top plate among colliding grains."""
    state, plates = tiny_sheared_bed(Lx=12.0, rows=4, seed=2)
    load = plates[2].y_value
    sim = Simulation(state, Material(mu=0.5), EngineSettings(gravity=1.0, threads=threads,
                                                             grains_per_thread=1), plates)
    M = np.sum(state.mass[state.body == 2])
    sim.run(2000)
    v0 = sim.plate_reading().vy[1]
    sim.run(3000)
    r = sim.plate_reading()
    assert abs(r.fy_mean[1]) > 0.01 * load   # the grains did hit the plate
    expected = M * (r.vy[1] - v0) / r.span + load
    assert r.fy_mean[1] == pytest.approx(expected, abs=1e-9 * load)


def test_sample_carries_the_mean_since_the_previous_sample():
    state, plates = tiny_sheared_bed(Lx=12.0, rows=4, seed=2)
    sim = Simulation(state, Material(mu=0.5), EngineSettings(gravity=1.0), plates)
    sim.run(300)
    a = sim.sample(contacts=False)
    assert a.plate_mean_span == pytest.approx(300 * 1e-4)
    sim.run(200)
    keep = sim.sample(contacts=False, reset_mean=False)
    b = sim.sample(contacts=False)
    assert b.plate_mean_span == keep.plate_mean_span == pytest.approx(200 * 1e-4)
    np.testing.assert_array_equal(b.plate_fy_mean, keep.plate_fy_mean)
    c = sim.sample(contacts=False)            # no step since b: the mean is the instant force
    assert c.plate_mean_span == 0.0
    np.testing.assert_array_equal(c.plate_fy_mean, c.plate_fy)


def test_plate_y_is_the_centre_of_mass():
    """A top plate of two unequal grains (masses 4 and 1, heights 10 and 11):
    plate_y is their mass-weighted mean 10.2, not the plain mean 10.5, and it
    moves with the plate."""
    Lx = 10.0
    x = [2.0, 6.0, 5.0]
    y = [10.0, 11.0, 5.0]
    r = [1.0, 0.5, 0.5]
    state = make_state(x, y, r, Lx, body=np.array([2, 2, 0]))
    sim = Simulation(state, Material(), EngineSettings(),
                     {2: PlateControl("fixed", y_mode="load", y_value=1.0)})
    assert sim.plate_reading().y[1] == pytest.approx(10.2, rel=1e-14)
    sim.run(100)
    s = sim.sample(contacts=False)
    top = state.body == 2
    assert s.plate_y[1] == pytest.approx(np.average(s.y[top], weights=state.mass[top]), rel=1e-14)
    assert s.plate_y[1] < 10.2


def test_contact_counts_match_the_sampled_contacts():
    state, plates = random_bed(spacing=0.93, jitter=0.02)
    sim = Simulation(state, Material(mu=0.5), EngineSettings(), plates)
    sim.run(600)
    s = sim.sample()
    expected = np.bincount(np.concatenate([s.ci, s.cj]), minlength=state.n)
    assert s.ci.size > 10
    np.testing.assert_array_equal(sim.contact_counts(), expected)
