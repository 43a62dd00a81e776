"""Integrators and the step loop against analytic results: energy and momentum
conservation, a resting pile, a disk sliding and rolling on a plane, plates."""

import math
import os

import numpy as np
import pytest
from dem_helpers import random_pairs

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


def _direct_pair_forces(pa, start, nbr, hist, Lx, k_n, k_t, gamma_n, mu, h, t_eval, maxov):
    """The contact law summed pair by pair in plain Python (the reference);
    also counts the overlaps above maxov (R_i + R_j)."""
    from grainflow.dem.contact import coulomb_tangential, hooke_normal
    from grainflow.dem.layout import INVM, RAD, X0, X1, Y0, Y1, T1
    cdt, ct0, cfn, cst = (a.copy() for a in hist)
    n = pa.shape[1]
    f = np.zeros((3, n))
    nbad = 0
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            dx = (pa[X0, i] - pa[X0, j] + Lx / 2) % Lx - Lx / 2
            dy = pa[Y0, i] - pa[Y0, j]
            r, rsum = math.hypot(dx, dy), pa[RAD, i] + pa[RAD, j]
            if r >= rsum:
                cst[k], cdt[k], cfn[k] = 0, 0.0, 0.0
                continue
            nbad += rsum - r > maxov * rsum
            nx, ny = dx / r, dy / r
            dvx, dvy = pa[X1, i] - pa[X1, j], pa[Y1, i] - pa[Y1, j]
            vt = dvx * ny - dvy * nx + pa[RAD, i] * pa[T1, i] + pa[RAD, j] * pa[T1, j]
            m_e = 1.0 / (pa[INVM, i] + pa[INVM, j])
            fn = hooke_normal(rsum - r, dvx * nx + dvy * ny, m_e, k_n, gamma_n, True)
            if cst[k] == 0:
                ct0[k], cdt[k] = t_eval, 0.0
            cdt[k], ft, sliding = coulomb_tangential(cdt[k], vt, h, k_t, mu, fn)
            cfn[k], cst[k] = fn, 2 if sliding else 1
            fxk, fyk = fn * nx + ft * ny, fn * ny - ft * nx
            f[:, i] += (fxk, fyk, pa[RAD, i] * ft)
            f[:, j] += (-fxk, -fyk, pa[RAD, j] * ft)
    return f, (cdt, ct0, cfn, cst), nbad


def test_pair_forces_match_the_contact_law_summed_pair_by_pair():
    """The two-pass force kernel (touching pairs sorted out first) against a
    plain loop over the pairs: forces, torques and every pair's history."""
    from grainflow.dem import kernels as K
    pa, start, nbr, hist, Lx = random_pairs()
    law = (2e5, 2e5 / 3, 16.7, 0.3)
    want, want_hist, want_bad = _direct_pair_forces(pa, start, nbr, hist, Lx, *law, 1e-4, 2.5, 0.1)
    got_hist = tuple(a.copy() for a in hist)
    f = np.zeros((3, pa.shape[1]))
    nbad = K.pair_forces(0, pa.shape[1], pa, start, nbr, *got_hist, f[0], f[1], f[2], Lx, *law,
                         True, 1e-4, 2.5, 0.1, K.pair_scratch(start, pa))
    touching = want_hist[3] != 0
    assert 50 < touching.sum() < 0.8 * nbr.shape[0]
    assert nbad == want_bad and 0 < nbad < touching.sum()
    assert (hist[3][~touching] != 0).sum() > 10  # stale histories were there to clear
    np.testing.assert_allclose(f, want, rtol=1e-10, atol=1e-9)
    np.testing.assert_array_equal(got_hist[3], want_hist[3])
    for got, ref in zip(got_hist[:3], want_hist[:3]):
        np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-15)


def test_pair_forces_split_over_row_ranges_sum_to_the_whole():
    """Two row ranges into two buffers (the threaded loop's split) give the
    forces of one range over all rows, sharing one scratch."""
    from grainflow.dem import kernels as K
    from grainflow.dem.neighbors import chunk_bounds
    pa, start, nbr, hist, Lx = random_pairs(seed=5)
    law = (2e5, 2e5 / 3, 16.7, 0.3, True, 1e-4, 2.5, 0.5)
    n = pa.shape[1]
    whole, hw = np.zeros((3, n)), tuple(a.copy() for a in hist)
    K.pair_forces(0, n, pa, start, nbr, *hw, whole[0], whole[1], whole[2], Lx, *law,
                  K.pair_scratch(start, pa))
    parts, hp = np.zeros((2, 3, n)), tuple(a.copy() for a in hist)
    scratch = K.pair_scratch(start, pa)
    b = chunk_bounds(start, 2)
    for c in range(2):
        K.pair_forces(b[c], b[c + 1], pa, start, nbr, *hp, parts[c, 0], parts[c, 1], parts[c, 2],
                      Lx, *law, scratch)
    np.testing.assert_allclose(parts.sum(axis=0), whole, rtol=1e-12, atol=1e-9)
    for a, w in zip(hp, hw):
        np.testing.assert_array_equal(a, w)


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="inspects the compiled loop")
def test_the_threaded_step_loop_is_one_parallel_loop():
    """Numba makes an array expression in a parallel function (a .max(), a
    .sum(), np.zeros) a parallel region of its own, a fork and join for a few
    numbers, and fuses consecutive parallel loops into one region.
    ``advance_threads`` must compile to its one loop over the threads (the
    threads meet at spin barriers inside it), nothing fused into it.  A
    fresh compilation, since a cached one keeps no diagnostics."""
    import numba

    from grainflow._numba import pjit
    from grainflow.dem import kernels as K
    from grainflow.dem.warm import tiny_sheared_bed

    state, plates = tiny_sheared_bed(Lx=12.0, rows=4, seed=2)
    sim = Simulation(state, Material(mu=0.5), EngineSettings(threads=2, grains_per_thread=1), plates)
    if sim.threads_used < 2 or numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 Numba threads")
    sim.run(2)
    sig = K.advance_threads.signatures[0]
    fresh = pjit(cache=False)(K.advance_threads.py_func)
    fresh.compile(sig)
    diagnostics = fresh.get_metadata(sig)["parfor_diagnostics"]
    loops = diagnostics.get_parfors()
    assert len(loops) == 1, [str(p.loop_nests) for p in loops]
    assert not diagnostics.fusion_info and not diagnostics.nested_fusion_info


def _verlet_rows(n=64, seed=3):
    """Particle rows of n grains, every fifth a plate grain, with forces on
    all of them (plate grains too, as after a force pass)."""
    from grainflow.dem.layout import NROW, RAD, INVM, INVI, X0, Y0, X1, Y1, T1, FX, FY, TQ, XREF, YREF
    rng = np.random.default_rng(seed)
    pa = np.zeros((NROW, n))
    pa[X0], pa[Y0] = rng.uniform(0, 10, n), rng.uniform(0, 10, n)
    pa[XREF], pa[YREF] = pa[X0] + rng.normal(0, 0.01, n), pa[Y0]
    pa[X1], pa[Y1], pa[T1] = rng.normal(0, 1, (3, n))
    pa[FX], pa[FY], pa[TQ] = rng.normal(0, 100, (3, n))
    pa[RAD], pa[INVM], pa[INVI] = 0.5, 1.3, 10.0
    body = np.zeros(n, np.int8)
    body[::5] = 1
    return pa, body, np.flatnonzero(body).astype(np.int64)


def test_verlet_pass_moves_the_free_grains_only_and_flags_them():
    """The Verlet pass (every grain moved, then the plate grains' rows put
    back) against the half-step formulas for the free grains; the plate grains'
    rows come out untouched, and only free grains count as moved past the
    half skin or gone non-finite."""
    from grainflow.dem import kernels as K
    from grainflow.dem.layout import T0, X0, Y0, X1, Y1, T1, FX, FY, TQ, INVM, INVI
    dt, g, Lx, hskin2 = 1e-3, 1.0, 10.0, 0.15 ** 2
    pa, body, pidx = _verlet_rows()
    keep = K.plate_keep(pidx)
    free = body == 0
    want = pa.copy()
    h = 0.5 * dt
    for _ in range(2):  # the kick of one step and the drift of the next
        want[X1, free] += h * want[FX, free] * want[INVM, free]
        want[Y1, free] += h * (want[FY, free] * want[INVM, free] - g)
        want[T1, free] += h * want[TQ, free] * want[INVI, free]
    want[X0, free] = (want[X0, free] + dt * want[X1, free]) % Lx
    want[Y0, free] += dt * want[Y1, free]
    want[T0, free] += dt * want[T1, free]
    want[FX:TQ + 1, free] = 0.0
    got = pa.copy()
    moved, bad = K.kick_drift_verlet(0, pa.shape[1], got, body, pidx, keep, dt, g, Lx, hskin2)
    assert not moved and not bad
    np.testing.assert_allclose(got[:, free], want[:, free], rtol=1e-13, atol=1e-13)
    np.testing.assert_array_equal(got[:, ~free], pa[:, ~free])
    # a plate grain far from its build position, or non-finite, is the plates' business
    far = pa.copy()
    far[X0, pidx[2]] += 1.0
    far[FX, pidx[3]] = np.nan
    assert K.kick_drift_verlet(0, pa.shape[1], far, body, pidx, keep, dt, g, Lx, hskin2) == (False, False)
    i = np.flatnonzero(free)[7]
    for row, value, flags in ((X0, 1.0, (True, False)), (FY, np.inf, (True, True))):
        one = pa.copy()
        one[row, i] += value
        assert K.drift_verlet(0, pa.shape[1], one, body, pidx, keep, dt, g, Lx, hskin2) == flags
    # a row range moves its own grains and puts back only its own plate grains
    part = pa.copy()
    K.kick_verlet(10, 40, part, pidx, keep, dt, g)
    inside = np.zeros(pa.shape[1], bool)
    inside[10:40] = True
    np.testing.assert_array_equal(part[:, ~(inside & free)], pa[:, ~(inside & free)])
    assert (part[X1, inside & free] != pa[X1, inside & free]).all()
