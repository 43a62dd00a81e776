"""Contact law: unit checks of the pieces and binary collisions against the
analytic solution of the linear spring-dashpot (SPEC.md section 2)."""

import math

import numpy as np
import pytest

from dem_helpers import track_collision, two_disks
from grainflow.dem import EngineSettings, Material, PlateControl, Simulation, make_state
from grainflow.dem.contact import coulomb_tangential, hooke_normal


def test_hooke_normal_spring_and_dashpot():
    assert hooke_normal(0.01, -0.5, 0.5, 2e5, 16.7, True) == pytest.approx(2e5 * 0.01 + 16.7 * 0.5)
    # separating fast: the dashpot would pull; the clamp removes it
    assert hooke_normal(1e-6, 10.0, 0.5, 2e5, 16.7, True) == 0.0
    assert hooke_normal(1e-6, 10.0, 0.5, 2e5, 16.7, False) == pytest.approx(0.2 - 167.0)


def test_coulomb_tangential_stick_and_slide():
    k_t, mu, fn = 1000.0, 0.5, 10.0
    d, ft, sliding = coulomb_tangential(0.001, 1.0, 1e-3, k_t, mu, fn)
    assert not sliding and d == pytest.approx(0.002) and ft == pytest.approx(-2.0)
    d, ft, sliding = coulomb_tangential(0.004, 2.0, 1e-3, k_t, mu, fn)
    assert sliding and ft == pytest.approx(-mu * fn) and d == pytest.approx(mu * fn / k_t)
    d, ft, sliding = coulomb_tangential(-0.004, -2.0, 1e-3, k_t, mu, fn)
    assert sliding and ft == pytest.approx(mu * fn) and d == pytest.approx(-mu * fn / k_t)
    # no normal force, no friction
    d, ft, sliding = coulomb_tangential(0.0, 1.0, 1e-3, k_t, mu, -1.0)
    assert sliding and ft == 0.0 and d == 0.0


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
@pytest.mark.parametrize("radii", [(0.5, 0.5), (0.5, 0.7)])
def test_head_on_collision_restitution_and_duration(integrator, radii):
    mat = Material(k_n=2e5, gamma_n=16.7, mu=0.0, clamp_fn=False)
    m1, m2 = (2 * radii[0]) ** 2, (2 * radii[1]) ** 2
    me = m1 * m2 / (m1 + m2)
    t_c = math.pi / math.sqrt(mat.k_n / me - mat.gamma_n ** 2)
    assert t_c == pytest.approx(mat.collision_time(me))
    sim = Simulation(two_disks(*radii), mat, EngineSettings(dt=t_c / 50, integrator=integrator))
    v_before = 2.0
    duration, after = track_collision(sim)
    e = (after.vx[1] - after.vx[0]) / v_before
    assert duration == pytest.approx(t_c, rel=5e-3)
    assert e == pytest.approx(math.exp(-mat.gamma_n * t_c), rel=5e-3)
    assert e == pytest.approx(mat.restitution(me), rel=5e-3)
    # momentum exactly conserved by the pair force
    p = m1 * after.vx[0] + m2 * after.vx[1]
    assert abs(p - (m1 - m2) * 1.0) < 1e-12 * (m1 + m2)


def test_clamp_raises_restitution_slightly(material):
    """With the clamp the force never attracts, so e is a little above exp(-gamma t_c)."""
    t_c = material.collision_time(0.5)
    es = []
    for clamp in (False, True):
        mat = Material(k_n=2e5, gamma_n=16.7, mu=0.0, clamp_fn=clamp)
        sim = Simulation(two_disks(), mat, EngineSettings(dt=t_c / 100))
        _, after = track_collision(sim)
        es.append((after.vx[1] - after.vx[0]) / 2.0)
    assert es[0] < es[1] < es[0] * 1.01


def test_oblique_collision_sliding_obeys_coulomb():
    """Spinning disks meeting head-on with v_t > 3 mu (1 + e) v_n slide all
    through the contact: tangential impulse = mu x normal impulse."""
    mu = 0.2
    mat = Material(k_n=2e5, gamma_n=16.7, mu=mu)
    t_c = mat.collision_time(0.5)
    w = 4.0  # v_t = R w1 + R w2 = 4 > 3 mu (1+e) 2 = 2.3
    sim = Simulation(two_disks(omega=(w, w)), mat, EngineSettings(dt=t_c / 50))
    _, after = track_collision(sim)
    m, R = 1.0, 0.5
    J_n = m * (1.0 - after.vx[0])            # normal impulse on disk 0 (along -x)
    J_t = (after.omega[0] - w) * (0.5 * m * R * R) / R   # from the torque R J_t
    assert J_t < 0
    assert abs(J_t) == pytest.approx(mu * J_n, rel=1e-2)


def test_oblique_collision_sticking_follows_spring_law():
    """With v_t < 3 mu v_n and gamma_n = 0 the contact sticks throughout; the
    tangential motion is an oscillator of frequency sqrt(3 k_t/m_e) = sqrt(k_n/m_e)
    for k_t = k_n/3, so v_t reverses exactly at the end of the collision."""
    mat = Material(k_n=2e5, gamma_n=0.0, mu=0.5)
    t_c = mat.collision_time(0.5)
    w = 0.5  # v_t = 0.5 < 3 mu v_n = 3
    sim = Simulation(two_disks(omega=(w, w)), mat, EngineSettings(dt=t_c / 200, integrator="gear"))
    sample_before = sim.sample()
    assert sample_before.ci.size == 0
    _, after = track_collision(sim)
    R = 0.5
    v_t_before = 2 * R * w
    n = np.array([after.x[0] - after.x[1], after.y[0] - after.y[1]])
    n /= np.linalg.norm(n)
    t = np.array([n[1], -n[0]])
    dv = np.array([after.vx[0] - after.vx[1], after.vy[0] - after.vy[1]])
    v_t_after = dv @ t + R * after.omega[0] + R * after.omega[1]
    omega_t = math.sqrt(3 * mat.k_t / 0.5)
    assert v_t_after == pytest.approx(v_t_before * math.cos(omega_t * t_c), abs=2e-2 * v_t_before)
    assert v_t_after == pytest.approx(-v_t_before, rel=2e-2)


def grain_onto_plate(plate_control, convention, mat, dt, integrator):
    """A free grain (R = 0.5, m = 1) moving head-on at speed 1 (along -y, no
    gravity) onto a one-grain plate (R = 0.5, its grain of mass 1)."""
    state = make_state([10.0, 10.0], [5.0, 6.005], [0.5, 0.5], 20.0, body=np.array([1, 0]),
                       vy=np.array([0.0, -1.0]))
    return Simulation(state, mat, EngineSettings(dt=dt, integrator=integrator,
                                                 plate_contact_mass=convention),
                      {1: plate_control})


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
@pytest.mark.parametrize("case", ["free body", "fixed body", "free grain convention"])
def test_grain_plate_collision_uses_the_plate_body_mass(integrator, case):
    """Restitution and duration of a grain-plate collision.  The overlap obeys
    mu_r delta'' = -k_n delta - 2 gamma_n m_e delta' with the reduced mass mu_r =
    m M / (m + M) of grain and plate body; with the default convention m_e =
    mu_r (M the body's mass, 3, when the plate is free in y; M infinite, m_e = m,
    when it is fixed), so t_c and e are the pair law's for m_e.  With the "grain"
    convention m_e = 1/2 (the plate grain weighs 1) while mu_r = 3/4: the
    damping rate is gamma_n m_e / mu_r."""
    mat = Material(k_n=2e5, gamma_n=16.7, mu=0.0, clamp_fn=False)
    M = 3.0
    free_y = PlateControl("fixed", y_mode="load", y_value=0.0, mass=M)
    plate, convention, mu_r, me = {
        "free body": (free_y, "body", M / (1 + M), M / (1 + M)),
        "fixed body": (PlateControl("fixed", mass=M), "body", 1.0, 1.0),
        "free grain convention": (free_y, "grain", M / (1 + M), 0.5)}[case]
    rate = mat.gamma_n * me / mu_r
    t_c = math.pi / math.sqrt(mat.k_n / mu_r - rate ** 2)
    e_expected = math.exp(-rate * t_c)
    if me == mu_r:   # the pair law of the Material
        assert t_c == pytest.approx(mat.collision_time(me))
        assert e_expected == pytest.approx(mat.restitution(me))
    sim = grain_onto_plate(plate, convention, mat, t_c / 50, integrator)
    duration, _ = track_collision(sim, 2000)  # the plate grain and the falling grain, both of radius 1/2
    s = sim.sample(contacts=False)
    e = (s.vy[1] - s.plate_vy[0]) / 1.0
    assert duration == pytest.approx(t_c, rel=5e-3)
    assert e == pytest.approx(e_expected, rel=5e-3)
    if case != "fixed body":   # momentum of grain + plate conserved
        assert s.vy[1] + M * s.plate_vy[0] == pytest.approx(-1.0, abs=1e-12)
