"""The neighbour skin changes the cost only: trajectories agree to round-off."""

import numpy as np

from grainflow.dem import Material, make_state, plate_chain
from grainflow.study import skin


def small_layer(seed=5):
    """A loose sheared layer of 24 grains between two plates (Lx = 8), random velocities."""
    rng = np.random.default_rng(seed)
    Lx = 8.0
    k = np.arange(24)
    x = (k % 6 + 0.5) * (Lx / 6) + rng.uniform(-0.1, 0.1, 24)
    y = 1.8 + (k // 6) * 1.15
    r = rng.uniform(0.45, 0.55, 24)
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    tx, ty, tr, tb = plate_chain(Lx, y.max() + 1.6, 2)
    n = 24 + bx.size + tx.size
    vx = np.concatenate([rng.normal(0, 1.0, 24), np.zeros(bx.size + tx.size)])
    vy = np.concatenate([rng.normal(0, 1.0, 24), np.zeros(bx.size + tx.size)])
    return make_state(np.concatenate([x, bx, tx]), np.concatenate([y, by, ty]),
                      np.concatenate([r, br, tr]), Lx, body=np.concatenate([np.zeros(24, np.int8), bb, tb]),
                      vx=vx, vy=vy), n


def test_two_skins_give_the_same_trajectory():
    state, n = small_layer()
    engine = {"dt": 1e-4, "integrator": "verlet"}
    runs = skin.trajectories_for_skins(state, Material(), engine, (0.1, 0.6), 600, P=10.0, delta=0.4)
    (a, cost_a, reb_a), (b, cost_b, reb_b) = runs[0.1], runs[0.6]
    assert reb_a > reb_b  # the thin skin rebuilds more often: the runs really differ in the list
    dpos, dvel = skin.max_difference(a, b, state.Lx)
    assert dpos < 1e-10 and dvel < 1e-8
    # and the grains did move by much more than the difference
    assert np.max(np.abs(a.y - state.y)) > 1e-3
    assert cost_a.particle_steps == n * 600


def test_max_difference_uses_minimum_image():
    state, _ = small_layer()
    from grainflow.dem import EngineSettings, PlateControl, Simulation

    fixed = PlateControl("fixed")
    s = Simulation(state, Material(), EngineSettings(), plates={1: fixed, 2: fixed}).sample(False)
    t = Simulation(state, Material(), EngineSettings(), plates={1: fixed, 2: fixed}).sample(False)
    t.x = t.x.copy()
    t.x[0] = (t.x[0] + state.Lx - 1e-6) % state.Lx  # the same place across the boundary
    assert skin.max_difference(s, t, state.Lx)[0] < 2e-6
