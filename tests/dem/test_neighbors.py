"""Neighbour search: completeness against brute force, history carried over
rebuilds, skin independence of the trajectory."""

import numpy as np
import pytest

from grainflow.dem import EngineSettings, Material, PlateControl, Simulation, make_state, plate_chain
from dem_helpers import random_bed
from grainflow.dem.neighbors import chunk_bounds


def listed_pairs(sim):
    rows = np.repeat(np.arange(sim.n), np.diff(sim._start))
    a, b = sim._pid[rows], sim._pid[sim._nbr]
    return {(min(p, q), max(p, q)) for p, q in zip(a.tolist(), b.tolist())}, len(a)


def brute_pairs(state, skin):
    out = set()
    for i in range(state.n):
        for j in range(i + 1, state.n):
            if state.body[i] != 0 and state.body[j] != 0:
                continue
            dx = state.x[i] - state.x[j]
            dx -= state.Lx * round(dx / state.Lx)
            dy = state.y[i] - state.y[j]
            if dx * dx + dy * dy < (state.radius[i] + state.radius[j] + skin) ** 2:
                out.add((i, j))
    return out


@pytest.mark.parametrize("skin", [0.05, 0.3, 1.0])
def test_list_matches_brute_force(skin):
    state, plates = random_bed()
    sim = Simulation(state, Material(), EngineSettings(skin=skin), plates)
    pairs, count = listed_pairs(sim)
    assert count == len(pairs), "a pair is listed twice"
    assert pairs == brute_pairs(state, skin)
    sim.run(500)
    sim._rebuild()
    pairs, count = listed_pairs(sim)
    assert count == len(pairs) and pairs == brute_pairs(sim.state, skin)


def test_small_period_uses_every_column():
    state, plates = random_bed(Lx=6.0, rows=3)
    sim = Simulation(state, Material(), EngineSettings(skin=0.3), plates)
    assert listed_pairs(sim)[0] == brute_pairs(state, 0.3)


@pytest.mark.parametrize("Lx, skin", [(5.0, 1.0), (7.5, 1.0), (40.0, 0.2)])
def test_free_grains_any_cell_count(Lx, skin):
    """Two cells across the period (full stencil, j > i), three and many (half stencil)."""
    rng = np.random.default_rng(9)
    ncol = int(Lx)
    x = np.tile((np.arange(ncol) + 0.5) * Lx / ncol, 6) + rng.uniform(-0.05, 0.05, 6 * ncol)
    y = np.repeat(np.arange(6.0), ncol) + rng.uniform(-0.05, 0.05, 6 * ncol)
    state = make_state(x, y, rng.uniform(0.3, 0.4, x.size), Lx)
    sim = Simulation(state, Material(), EngineSettings(skin=skin))
    pairs, count = listed_pairs(sim)
    assert count == len(pairs)
    assert pairs == brute_pairs(state, skin)


def test_rebuild_keeps_contact_history():
    state, plates = random_bed(spacing=0.93, jitter=0.02)
    sim = Simulation(state, Material(mu=0.5), EngineSettings(skin=0.3), plates)
    sim.run(600)  # mid-way between two rebuilds, so the forced one re-sorts
    before = sim.sample()
    assert before.ci.size > 15 and before.stuck.any()
    order_before = sim._pid.copy()
    sim._rebuild()
    after = sim.sample()
    for name in ("ci", "cj", "fn", "ft", "stuck", "age"):
        np.testing.assert_array_equal(getattr(before, name), getattr(after, name), err_msg=name)
    assert not np.array_equal(order_before, sim._pid), "the rebuild should have re-sorted the grains"



def test_skin_does_not_change_results():
    """Different skins rebuild at different times and sum forces in different
    orders; the trajectories agree to round-off over a short run."""
    finals = []
    for skin in (0.1, 0.4):
        state, plates = random_bed(seed=5, spacing=0.93, jitter=0.02)
        sim = Simulation(state, Material(mu=0.5), EngineSettings(skin=skin), plates)
        sim.run(1500)
        finals.append(sim.sample())
    a, b = finals
    assert a.ci.size > 8
    for name in ("x", "y", "vx", "vy", "omega"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-8, err_msg=name)
    np.testing.assert_array_equal(a.ci, b.ci)
    np.testing.assert_allclose(a.ft, b.ft, atol=1e-6)


def test_chunk_bounds_balance_pairs():
    start = np.concatenate(([0], np.cumsum(np.full(100, 3))))
    b = chunk_bounds(start, 2)
    assert b[0] == 0 and b[-1] == 100 and b[1] == 50
    assert chunk_bounds(start, 1).tolist() == [0, 100]
