"""Simulation: checkpoint/resume bitwise, determinism, threads, stability
refusals, blow-up detection, kicks, samples."""

import os
import warnings

import numba
import numpy as np
import pytest

from dem_helpers import random_bed, two_disks
from grainflow.dem import BlowUpError, EngineSettings, Material, PlateControl, Simulation, make_state
from grainflow.dem.warm import tiny_sheared_bed

FIELDS = ("x", "y", "vx", "vy", "omega", "theta", "plate_x", "plate_y", "plate_vx", "plate_vy",
          "plate_fx", "plate_fy", "plate_fx_mean", "plate_fy_mean", "plate_mean_span", "ci", "cj",
          "fn", "ft", "stuck", "age", "solid")


def assert_samples_identical(a, b):
    assert a.time == b.time and a.step == b.step
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def sheared(integrator="verlet", threads=1, gravity=1.0, skin=0.1):
    state, plates = tiny_sheared_bed(Lx=12.0, rows=4, seed=2)
    # grains_per_thread=1: the threaded loop runs even on this small bed
    return Simulation(state, Material(mu=0.5), EngineSettings(integrator=integrator, threads=threads,
                                                              gravity=gravity, skin=skin,
                                                              grains_per_thread=1), plates)


def dense_bed(Lx=12.0, rows=5, seed=6):
    """Strongly damped grains settled under gravity on a fixed bottom plate,
    sheared by a top plate (fixed height) at V = 1: many lasting contacts."""
    rng = np.random.default_rng(seed)
    from grainflow.dem import plate_chain
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    ncol = int(Lx)
    fx = np.tile((np.arange(ncol) + 0.5) * Lx / ncol, rows) + rng.uniform(-0.004, 0.004, ncol * rows)
    fy = np.repeat(1.51 + 1.0 * np.arange(rows), ncol)
    fr = rng.uniform(0.49, 0.495, fx.size)
    tx, ty, tr, tb = plate_chain(Lx, fy.max() + 1.6, 2)
    state = make_state(np.concatenate([bx, fx, tx]), np.concatenate([by, fy, ty]),
                       np.concatenate([br, fr, tr]), Lx,
                       body=np.concatenate([bb, np.zeros(fx.size, np.int8), tb]))
    plates = {1: PlateControl("fixed"), 2: PlateControl("velocity", 1.0)}
    sim = Simulation(state, Material.from_restitution(0.3, 0.5), EngineSettings(gravity=1.0), plates)
    sim.run(8000)
    return sim


THREADS = [1] + ([2] if numba.config.NUMBA_NUM_THREADS >= 2 else [])


@pytest.mark.parametrize("threads", THREADS)
@pytest.mark.parametrize("integrator", ["verlet", "gear"])
def test_checkpoint_resume_is_bitwise(tmp_path, integrator, threads):
    """run(a) + kick + run(b + c) equals run(a) + kick + run(b) + checkpoint +
    resume + run(c), bit for bit.  (Threaded steps are slow on a loaded
    machine, so the runs are short with a small skin to force rebuilds.)"""
    a, b, c = (200, 100, 100) if threads > 1 else (1500, 700, 800)
    ref = sheared(integrator, threads, skin=0.02)
    ref.run(a)
    ref.kick(0.2, 0.5, seed=3)
    ref.run(b + c)
    resumed = sheared(integrator, threads, skin=0.02)
    resumed.run(a)
    resumed.kick(0.2, 0.5, seed=3)
    resumed.run(b)
    path = tmp_path / "sim.npz"
    resumed.checkpoint(path)
    assert sorted(os.listdir(tmp_path)) == ["sim.npz"]  # no temporary left behind
    back = Simulation.from_checkpoint(path)
    back.run(c)
    assert ref.n_rebuilds > 3
    assert_samples_identical(ref.sample(), back.sample())
    assert back.settings == ref.settings and back.material == ref.material


def test_checkpoint_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.npz"):
        Simulation.from_checkpoint(tmp_path / "missing.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="bad.npz"):
        Simulation.from_checkpoint(bad)


@pytest.mark.parametrize("threads", THREADS)
def test_deterministic_for_thread_count(threads):
    a, b = sheared(threads=threads, skin=0.02), sheared(threads=threads, skin=0.02)
    a.run(250)
    b.run(250)
    assert a.n_rebuilds > 2
    assert_samples_identical(a.sample(), b.sample())


def slabbed(threads=1):
    """A compressed bed deep enough for real slabs on two threads (the
    ``sheared`` bed is so thin that every pair goes in the first slab)."""
    state, plates = random_bed(Lx=40.0, rows=24, spacing=0.99, jitter=0.02)
    return Simulation(state, Material(mu=0.5), EngineSettings(gravity=1.0, threads=threads, skin=0.1,
                                                              grains_per_thread=1), plates)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
@pytest.mark.parametrize("bed", [sheared, slabbed])
def test_two_threads_agree_with_one_to_round_off(bed):
    one, two = bed(threads=1), bed(threads=2)
    one.run(300)
    two.run(300)
    s1, s2 = one.sample(), two.sample()
    for name in ("x", "y", "vx", "vy", "omega", "plate_fx", "plate_fy"):
        np.testing.assert_allclose(getattr(s1, name), getattr(s2, name), rtol=1e-9, atol=1e-9, err_msg=name)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
def test_plates_moved_between_the_barriers_give_the_same_run(monkeypatch):
    """A plate whose grains straddle two threads' rows is moved by thread 0
    between the step's second barrier and a third instead of by the thread of
    its rows: the same operations, so bitwise the same run (rebuilds
    included)."""
    from grainflow.dem import simulation

    ref = slabbed(threads=2)
    ref.run(400)
    real = simulation.thread_rows
    monkeypatch.setattr(simulation, "thread_rows", lambda *a: (real(*a)[0], np.full(2, -1, np.int64)))
    between = slabbed(threads=2)
    between.run(400)
    assert between._powner.tolist() == [-1, -1] and ref._powner.tolist() == [0, 1]
    assert ref.n_rebuilds > 1 and ref._slabs[1] < ref.n
    assert_samples_identical(ref.sample(), between.sample())


def test_threads_that_did_not_run_at_once_are_a_clear_error(monkeypatch):
    """Where the threading layer ran the step loop's threads one after another
    (``spin.arrive`` gave up), nothing was done and the run says so, naming the
    layer and what to use instead; the state is as before the call."""
    from grainflow.dem import kernels, layout

    sim = slabbed(threads=2)
    if sim.threads_used < 2:
        pytest.skip("needs 2 threads")
    sim.run(5)
    before = [a.copy() for a in (sim._pa, sim._cdt, sim._cfn, sim._cst, sim._pq, sim._pimp)]
    monkeypatch.setattr(kernels, "advance_threads", lambda *a: (layout.NOT_CONCURRENT, 0, 0))
    with pytest.raises(RuntimeError, match=r"did not run at once \(Numba threading layer .*\); "
                                           r"nothing was done: use the 'omp' or 'workqueue'"):
        sim.run(3)
    assert sim.step == 5
    after = (sim._pa, sim._cdt, sim._cfn, sim._cst, sim._pq, sim._pimp)
    assert all(np.array_equal(a, b) for a, b in zip(before, after))


def test_threads_are_used_only_where_they_pay():
    state, plates = tiny_sheared_bed(Lx=12.0, rows=4, seed=2)
    n = state.n
    for per, expected in ((1, 2), (n // 2, 2), (n // 2 + 1, 1), (2000, 1)):
        sim = Simulation(state, Material(mu=0.5), EngineSettings(threads=2, grains_per_thread=per), plates)
        assert sim.threads_used == expected, per
    assert sheared(threads=2).threads_used == 2
    with pytest.raises(ValueError, match=r"grains_per_thread = 0 out of range: allowed integer >= 1"):
        EngineSettings(grains_per_thread=0)


def test_dt_refused_above_tenth_of_collision_time():
    mat = Material()
    t_c = mat.collision_time(0.5)
    with pytest.raises(ValueError, match=r"dt = .* too large.*t_c = .*allowed dt <="):
        Simulation(two_disks(), mat, EngineSettings(dt=t_c / 9))
    with pytest.warns(UserWarning, match="t_c/20"):
        Simulation(two_disks(), mat, EngineSettings(dt=t_c / 15))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Simulation(two_disks(), mat, EngineSettings(dt=t_c / 25))


def test_overdamped_pair_refused():
    """gamma_n fine for the mean pair but overdamped for a heavy pair."""
    mat = Material(k_n=2e5, gamma_n=400.0)
    state = make_state([5.0, 8.0], [5.0, 5.0], [1.5, 1.5], 20.0)
    with pytest.raises(ValueError, match="overdamped"):
        Simulation(state, mat, EngineSettings(dt=1e-5))


@pytest.mark.parametrize("field, value", [("dt", 0.0), ("integrator", "euler"), ("skin", -1.0),
                                          ("threads", 0), ("gravity", -1.0), ("max_overlap", 1.5)])
def test_settings_validation(field, value):
    with pytest.raises(ValueError, match=field):
        EngineSettings(**{field: value})


def test_plate_control_validation():
    with pytest.raises(ValueError, match="x_mode"):
        PlateControl("spin")
    with pytest.raises(ValueError, match="y_mode"):
        PlateControl("fixed", y_mode="float")
    with pytest.raises(ValueError, match="mass"):
        PlateControl("free", mass=-1.0)
    state, plates = tiny_sheared_bed()
    with pytest.raises(ValueError, match="without a PlateControl"):
        Simulation(state, Material(), EngineSettings(), {1: plates[1]})
    free = make_state([1.0], [1.0], [0.5], 10.0)
    with pytest.raises(ValueError, match="no grains"):
        Simulation(free, Material(), EngineSettings(), {1: PlateControl("fixed")})


def test_period_too_small_refused():
    with pytest.raises(ValueError, match="Lx = 2.0 too small"):
        Simulation(make_state([0.5], [0.0], [0.5], 2.0), Material(), EngineSettings())


def test_blow_up_on_excessive_overlap_names_the_step():
    mat = Material(gamma_n=0.0, mu=0.0)
    sim = Simulation(two_disks(v0=60.0), mat, EngineSettings(dt=1e-4))
    with pytest.raises(BlowUpError, match=r"step \d+ .*overlap by more than max_overlap = 0.1.*"
                                          r"lower the drive or raise k_n"):
        sim.run(1000)


def test_blow_up_on_nan():
    sim = Simulation(two_disks(), Material(), EngineSettings())
    sim.run(3)
    sim._pa[1, 0] = np.nan  # corrupt a velocity as a runaway force would
    with pytest.raises(BlowUpError, match="step 4 .*non-finite"):
        sim.run(10)


def test_kick_gives_chosen_free_grains_the_amplitude():
    state, plates = tiny_sheared_bed(seed=4)
    sim = Simulation(state, Material(), EngineSettings(), plates)
    before = sim.sample(contacts=False)
    chosen = sim.kick(0.25, 0.7, seed=11)
    after = sim.sample(contacts=False)
    free = np.nonzero(state.body == 0)[0]
    assert chosen.size == round(0.25 * free.size) and np.all(state.body[chosen] == 0)
    dv = np.hypot(after.vx - before.vx, after.vy - before.vy)
    np.testing.assert_allclose(dv[chosen], 0.7, rtol=1e-12)
    others = np.setdiff1d(np.arange(state.n), chosen)
    assert np.all(dv[others] == 0)
    again = Simulation(state, Material(), EngineSettings(), plates).kick(0.25, 0.7, seed=11)
    np.testing.assert_array_equal(chosen, again)
    with pytest.raises(ValueError, match="fraction"):
        sim.kick(1.5, 0.1, seed=1)


def test_sample_contacts_and_state_in_original_order():
    sim = dense_bed()
    sim.run(2000)
    s = sim.sample()
    st = sim.state
    np.testing.assert_array_equal(s.x, st.x)
    assert st.time == s.time and st.step == 10000
    assert np.all(s.ci < s.cj)
    assert s.ci.size > 50
    assert not np.any((st.body[s.ci] != 0) & (st.body[s.cj] != 0)), "plate-plate pairs must not interact"
    # overlaps recomputed from the sampled positions are positive for every contact
    dx = s.x[s.ci] - s.x[s.cj]
    dx -= st.Lx * np.round(dx / st.Lx)
    gap = np.hypot(dx, s.y[s.ci] - s.y[s.cj]) - st.radius[s.ci] - st.radius[s.cj]
    assert np.all(gap < 0)
    mu = sim.material.mu
    assert np.all(np.abs(s.ft[s.stuck]) <= mu * s.fn[s.stuck] + 1e-12)
    np.testing.assert_allclose(np.abs(s.ft[~s.stuck]), mu * s.fn[~s.stuck], rtol=1e-12)
    assert np.array_equal(s.solid, s.stuck & (s.age > 1.1 * sim.collision_time()))
    assert s.solid.any() and (~s.solid).any()
    bare = sim.sample(contacts=False)
    assert bare.ci is None


def test_plate_force_is_minus_sum_of_contact_forces_on_free_grains():
    """Newton's third law through the sample: the force on each plate equals
    minus the summed contact forces its grains exert on free grains."""
    sim = dense_bed()
    sim.run(1500)
    s = sim.sample()
    st = sim.state
    dx = s.x[s.ci] - s.x[s.cj]
    dx -= st.Lx * np.round(dx / st.Lx)
    dy = s.y[s.ci] - s.y[s.cj]
    r = np.hypot(dx, dy)
    nx, ny = dx / r, dy / r
    fx = s.fn * nx + s.ft * ny   # on ci from cj
    fy = s.fn * ny - s.ft * nx
    for body in (1, 2):
        on_i = st.body[s.ci] == body
        on_j = st.body[s.cj] == body
        total = np.array([fx[on_i].sum() - fx[on_j].sum(), fy[on_i].sum() - fy[on_j].sum()])
        np.testing.assert_allclose(total, [s.plate_fx[body - 1], s.plate_fy[body - 1]], rtol=1e-9,
                                   atol=1e-9)
