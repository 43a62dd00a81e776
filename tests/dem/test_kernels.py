"""Integrators and the step loop against analytic results: energy and momentum
conservation, a resting pile, a disk sliding and rolling on a plane, plates."""

import math

import numpy as np
import pytest

from grainflow.dem import EngineSettings, Material, PlateControl, Simulation, make_state, plate_chain


def closed_box(N=12, Lx=8.0, H=6.0, seed=1, speed=3.0):
    """N free grains between two fixed plates, random velocities."""
    rng = np.random.default_rng(seed)
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    tx, ty, tr, tb = plate_chain(Lx, H, 2)
    ncol = 4
    rows = N // ncol
    fx = np.tile((np.arange(ncol) + 0.5) * Lx / ncol, rows)
    fy = np.repeat(np.linspace(1.8, H - 1.8, rows), ncol)
    fr = rng.uniform(0.4, 0.5, N)
    zeros_b, zeros_t = np.zeros(bx.size), np.zeros(tx.size)
    return make_state(np.concatenate([bx, fx, tx]), np.concatenate([by, fy, ty]),
                      np.concatenate([br, fr, tr]), Lx,
                      body=np.concatenate([bb, np.zeros(N, np.int8), tb]),
                      vx=np.concatenate([zeros_b, rng.normal(0, speed, N), zeros_t]),
                      vy=np.concatenate([zeros_b, rng.normal(0, speed, N), zeros_t]))


def total_energy(sim, state0, g):
    """Kinetic + elastic (F_n^2 / 2 k_n, valid for gamma_n = 0) + gravitational energy of the free grains."""
    s = sim.sample()
    free = state0.body == 0
    m, inertia = state0.mass[free], state0.inertia[free]
    kinetic = 0.5 * np.sum(m * (s.vx[free] ** 2 + s.vy[free] ** 2)) + 0.5 * np.sum(inertia * s.omega[free] ** 2)
    return kinetic + np.sum(s.fn ** 2) / (2 * sim.material.k_n) + g * np.sum(m * s.y[free])


@pytest.mark.parametrize("gravity", [0.0, 1.0])
def test_verlet_conserves_energy(gravity):
    """gamma_n = 0, mu = 0: relative energy drift < 1e-6 over 1e5 steps.  The
    Hookean force has a kink at contact onset, so Verlet's error per collision
    is O(dt^2): dt = t_c/1000 keeps the whole run below 1e-6."""
    mat = Material(gamma_n=0.0, mu=0.0)
    state = closed_box()
    dt = mat.collision_time(0.5) / 1000
    sim = Simulation(state, mat, EngineSettings(dt=dt, gravity=gravity),
                     {1: PlateControl("fixed"), 2: PlateControl("fixed")})
    e0 = total_energy(sim, state, gravity)
    worst = 0.0
    collisions = 0
    for _ in range(20):
        sim.run(5000)
        worst = max(worst, abs(total_energy(sim, state, gravity) - e0) / abs(e0))
        collisions += sim.sample().ci.size
    assert sim.step == 100_000
    assert collisions > 0, "the test must see contacts"
    assert worst < 1e-6


def periodic_cluster(n=30, Lx=60.0, seed=4, spread=0.01):
    """A compressed cluster of free grains in the middle of a wide periodic box."""
    rng = np.random.default_rng(seed)
    side = int(math.ceil(math.sqrt(n)))
    ix, iy = np.meshgrid(np.arange(side), np.arange(side))
    x = Lx / 2 + 1.0 * ix.ravel()[:n] + rng.uniform(-spread, spread, n)
    y = 10.0 + 1.0 * iy.ravel()[:n] + rng.uniform(-spread, spread, n)
    r = rng.uniform(0.48, 0.5, n)
    return make_state(x, y, r, Lx, vx=rng.normal(0, 0.5, n), vy=rng.normal(0, 0.5, n),
                      omega=rng.normal(0, 3, n))


def run_counting_contacts(sim, chunks=30, steps=100):
    """Run chunks x steps steps; return the summed contact counts of the samples."""
    seen = 0
    for _ in range(chunks):
        sim.run(steps)
        seen += sim.sample().ci.size
    return seen


def momenta(s, state):
    m, inertia = state.mass, state.inertia
    p = np.array([np.sum(m * s.vx), np.sum(m * s.vy)])
    L = np.sum(m * (s.x * s.vy - s.y * s.vx)) + np.sum(inertia * s.omega)
    return p, L


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
def test_linear_momentum_round_off(integrator):
    state = periodic_cluster()
    sim = Simulation(state, Material(mu=0.5), EngineSettings(integrator=integrator))
    p0, _ = momenta(sim.sample(), state)
    assert run_counting_contacts(sim) > 10
    p1, _ = momenta(sim.sample(), state)
    assert np.all(np.abs(p1 - p0) < 1e-12 * np.sum(state.mass))


def test_angular_momentum_round_off_without_friction():
    """Central forces (mu = 0): Verlet conserves L exactly up to round-off.
    (With friction the SPEC torque arms R_i, R_j differ from the branch
    vector by the overlap, so L changes at rate delta_n F_t per contact.)"""
    state = periodic_cluster()
    sim = Simulation(state, Material(mu=0.0), EngineSettings())
    _, L0 = momenta(sim.sample(), state)
    assert run_counting_contacts(sim) > 10
    s = sim.sample()
    assert np.all(np.abs(s.x - 30) < 25)  # no grain crossed the period
    _, L1 = momenta(s, state)
    assert abs(L1 - L0) < 1e-11 * np.sum(state.mass * (np.abs(s.x) + np.abs(s.y)))
    assert np.all(s.omega == state.omega)


def test_resting_pile_force_balance():
    """A damped frictional pile on a fixed rough plate comes to rest; the
    grains push on the plate with their whole weight (within 0.1 %).  The
    tangential springs have no dashpot, so tiny elastic vibrations remain:
    the force is averaged over a short window."""
    Lx = 10.0
    rng = np.random.default_rng(7)
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    n = 40
    fx = np.tile((np.arange(10) + 0.5), 4) + rng.uniform(-0.02, 0.02, n)
    fy = np.repeat(1.6 + 1.05 * np.arange(4), 10)
    fr = rng.uniform(0.45, 0.5, n)
    state = make_state(np.concatenate([bx, fx]), np.concatenate([by, fy]), np.concatenate([br, fr]), Lx,
                       body=np.concatenate([bb, np.zeros(n, np.int8)]))
    mat = Material.from_restitution(0.5, 0.5)
    sim = Simulation(state, mat, EngineSettings(gravity=1.0), {1: PlateControl("fixed")})
    weight = np.sum(state.mass[state.body == 0])
    for _ in range(30):          # the pile avalanches a few times before it rests
        sim.run(10000)
        s = sim.sample()
        if np.max(np.hypot(s.vx, s.vy)) < 1e-4:
            break
    assert np.max(np.hypot(s.vx, s.vy)) < 1e-4, "the pile did not come to rest"
    sim.run(3700)
    r = sim.plate_reading()
    assert r.fy_mean[0] == pytest.approx(-weight, rel=1e-3)
    assert r.fx_mean[0] == pytest.approx(0.0, abs=1e-3 * weight)
    assert np.isnan(s.plate_fy[1])
    assert s.solid.sum() > 0.5 * s.ci.size


def disk_on_plane(vx, omega, mu, integrator="verlet", R_plane=200.0):
    """A unit disk resting on a huge fixed grain (locally a plane), at x = Lx/2 - 0.28."""
    Lx = 2 * (R_plane + 0.5 + 0.3) + 2.0
    mat = Material.from_restitution(0.3, mu)
    rest = R_plane + 0.5 - 1.0 / mat.k_n
    phi = -0.28 / rest
    x = [Lx / 2, Lx / 2 + rest * math.sin(phi)]
    y = [-R_plane, -R_plane + rest * math.cos(phi)]
    state = make_state(x, y, [R_plane, 0.5], Lx, body=np.array([1, 0]), vx=np.array([0.0, vx]),
                       omega=np.array([0.0, omega]))
    return Simulation(state, mat, EngineSettings(gravity=1.0, integrator=integrator),
                      {1: PlateControl("fixed")})


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
def test_sliding_disk_decelerates_at_mu_g_then_rolls(integrator):
    """Sliding without spin: dv/dt = -mu g, d(omega)/dt = -2 mu g / R until
    v + omega R = 0 at t = v0 / (3 mu g); then it rolls at 2 v0 / 3."""
    mu, v0, R = 0.5, 1.0, 0.5
    sim = disk_on_plane(v0, 0.0, mu, integrator)
    t_stop = v0 / (3 * mu)
    times, vs = [], []
    while sim.time < 0.8 * t_stop:
        sim.run(200)
        s = sim.sample(contacts=False)
        times.append(s.time)
        vs.append(s.vx[1])
    slope = np.polyfit(times[2:], vs[2:], 1)[0]
    assert slope == pytest.approx(-mu, rel=1e-2)
    sim.run(int(0.4 * t_stop / sim.settings.dt))
    def window():
        """Means of v, omega R and slip over 100 samples (the undamped tangential
        spring rings at sqrt(3 k_t/m_e) with an amplitude up to the Coulomb
        limit it stuck at, so single samples scatter by ~0.3 %)."""
        rows = []
        for _ in range(100):
            sim.run(7)
            s = sim.sample(contacts=False)
            rows.append((s.vx[1], s.omega[1] * R, s.vx[1] + s.omega[1] * R))
        rows = np.array(rows)
        return rows.mean(axis=0), np.abs(rows[:, 2]).max()

    (v_roll, wr_roll, slip), slip_max = window()
    assert v_roll == pytest.approx(2 * v0 / 3, rel=1e-2)
    assert abs(slip) < 2e-4 * v0                   # no slip
    assert slip_max < 1e-2 * v0
    sim.run(2000)
    (v_later, wr_later, _), _ = window()
    assert v_later == pytest.approx(v_roll, rel=1e-3)       # no spurious spin-up or braking
    assert wr_later == pytest.approx(wr_roll, rel=1e-3)


def test_rolling_disk_keeps_rolling():
    sim = disk_on_plane(1.0, -2.0, 0.5)
    sim.run(3000)
    s = sim.sample()
    assert s.vx[1] == pytest.approx(1.0, rel=2e-3)
    assert s.omega[1] * 0.5 == pytest.approx(-s.vx[1], rel=1e-3)
    assert abs(s.ft[0]) < 1e-2 * abs(s.fn[0])


def plate_only_state(Lx=10.0):
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    tx, ty, tr, tb = plate_chain(Lx, 10.0, 2)
    return make_state(np.concatenate([bx, [5.0], tx]), np.concatenate([by, [5.0], ty]),
                      np.concatenate([br, [0.5], tr]), Lx,
                      body=np.concatenate([bb, [0], tb]))


@pytest.mark.parametrize("integrator", ["verlet", "gear"])
def test_plate_controls_without_contacts(integrator):
    """Without contacts: force mode accelerates at F/M, load pushes toward the
    bed, velocity mode moves at V, fixed stays put; plate grains follow."""
    state = plate_only_state()
    F, load, V, M = 3.0, 8.0, 2.5, 40.0
    plates = {1: PlateControl("velocity", V, "fixed"), 2: PlateControl("force", F, "load", load, mass=M)}
    sim = Simulation(state, Material(), EngineSettings(integrator=integrator), plates)
    sim.run(1000)
    t = sim.time
    s = sim.sample()
    assert s.plate_x[0] == pytest.approx(1.0 + V * t, rel=1e-12)
    assert s.plate_y[0] == 0.0
    assert s.plate_vx[1] == pytest.approx(F / M * t, rel=1e-9)
    assert s.plate_x[1] == pytest.approx(1.0 + 0.5 * F / M * t * t, rel=1e-9)
    assert s.plate_y[1] == pytest.approx(10.0 - 0.5 * load / M * t * t, rel=1e-9)
    top = state.body == 2
    np.testing.assert_allclose(s.y[top], s.plate_y[1])
    phase = np.mod(s.x[top] - s.plate_x[1], 2.0)   # grains sit at the plate origin + multiples of 2
    assert np.all(np.minimum(phase, 2.0 - phase) < 1e-9)
    np.testing.assert_allclose(s.vx[top], s.plate_vx[1])
    sim.set_plate(2, PlateControl("fixed"))
    sim.run(100)
    s2 = sim.sample()
    assert s2.plate_x[1] == s.plate_x[1] and s2.plate_vx[1] == 0.0
    with pytest.raises(ValueError, match="body = 3"):
        sim.set_plate(3, PlateControl("fixed"))


def test_bottom_plate_load_pushes_up():
    state = plate_only_state()
    plates = {1: PlateControl("free", 0.0, "load", 4.0), 2: PlateControl("fixed")}
    sim = Simulation(state, Material(), EngineSettings(), plates)
    sim.run(500)
    M = np.sum(state.mass[state.body == 1])
    assert sim.sample().plate_y[0] == pytest.approx(0.5 * 4.0 / M * sim.time ** 2, rel=1e-9)
