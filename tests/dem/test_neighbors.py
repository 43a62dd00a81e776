"""Neighbour search: completeness against brute force, history carried over
rebuilds, skin independence of the trajectory."""

import numpy as np
import pytest

from grainflow.dem import EngineSettings, Material, PlateControl, Simulation, make_state, plate_chain
from dem_helpers import random_bed
from grainflow.dem.layout import RAD, XREF, YREF
from grainflow.dem.neighbors import (
    PLATE_GRAIN_COST, TOUCHING_PAIR_COST, chunk_bounds, pair_cost, rebuild, slab_bounds, thread_rows,
)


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
    cost = np.concatenate(([0.0], np.cumsum(np.r_[np.full(50, 3.0), np.ones(50)])))
    assert chunk_bounds(cost, 2)[1] == 34  # half the cost: 100 of 200


def test_pair_cost_counts_pairs_touching_at_the_build():
    state, plates = random_bed(spacing=0.97)
    sim = Simulation(state, Material(), EngineSettings(skin=0.3), plates)
    pa, start, nbr, Lx = sim._pa, sim._start, sim._nbr, sim._Lx
    rows = np.repeat(np.arange(sim.n), np.diff(start))
    dx = pa[XREF, rows] - pa[XREF, nbr]
    dx -= Lx * np.round(dx / Lx)
    touching = np.hypot(dx, pa[YREF, rows] - pa[YREF, nbr]) < pa[RAD, rows] + pa[RAD, nbr]
    assert 0 < touching.sum() < touching.size
    want = np.bincount(rows, np.where(touching, TOUCHING_PAIR_COST, 1.0), minlength=sim.n)
    np.testing.assert_allclose(pair_cost(pa, start, nbr, Lx), np.r_[0.0, np.cumsum(want)])


def touched_rows(start, nbr, lo, hi):
    """Smallest and largest+1 row the pairs of rows lo..hi-1 touch (themselves and partners)."""
    parts = [np.arange(lo, hi), nbr[start[lo]:start[hi]]]
    rows = np.concatenate(parts)
    return (rows.min(), rows.max() + 1) if rows.size else (lo, lo)


@pytest.mark.parametrize("threads", [2, 3])
def test_slabs_of_one_phase_never_touch_the_same_grain(threads):
    """The threaded loop computes slabs 0, 2, 4, ... at once, then 1, 3, 5, ...:
    the grains each touches must lie apart (else two threads add to one grain)."""
    state, plates = random_bed(Lx=40.0, rows=24, spacing=0.99, jitter=0.02)
    sim = Simulation(state, Material(), EngineSettings(skin=0.3), plates)
    slabs, lo, hi = slab_bounds(sim._pa, sim._start, sim._nbr, sim._Lx, threads)
    assert slabs.shape == (2 * threads + 1,) and slabs[0] == 0 and slabs[-1] == sim.n
    assert np.all(np.diff(slabs) > 0), "a bed this size splits into real slabs"
    spans = [touched_rows(sim._start, sim._nbr, slabs[s], slabs[s + 1]) for s in range(2 * threads)]
    assert list(zip(lo.tolist(), hi.tolist())) == [tuple(map(int, sp)) for sp in spans]
    for s in range(2 * threads - 2):
        assert spans[s][1] <= spans[s + 2][0], s
    cost = pair_cost(sim._pa, sim._start, sim._nbr, sim._Lx)[slabs]
    np.testing.assert_allclose(np.diff(cost), cost[-1] / (2 * threads), rtol=0.15)


def test_slabs_fall_back_to_one_where_a_bed_is_too_thin():
    """A bed of a few rows cannot keep slabs apart: every pair goes in the first."""
    state, plates = random_bed(Lx=12.0, rows=3)
    sim = Simulation(state, Material(), EngineSettings(skin=0.3), plates)
    slabs, lo, hi = slab_bounds(sim._pa, sim._start, sim._nbr, sim._Lx, 2)
    assert slabs.tolist() == [0] + [sim.n] * 4
    assert (lo[0], hi[0]) == touched_rows(sim._start, sim._nbr, 0, sim.n), "touched rows of the slabs kept"
    assert np.all(lo[1:] == sim.n) and np.all(hi[1:] == sim.n), "the empty slabs touch nothing"


def grain_cost(sim, rows):
    """Cost of moving each thread's rows: a free grain 1, a plate grain PLATE_GRAIN_COST."""
    cost = np.where(sim._body == 0, 1.0, PLATE_GRAIN_COST)
    return np.array([cost[rows[c]:rows[c + 1]].sum() for c in range(len(rows) - 1)])


@pytest.mark.parametrize("threads", [2, 3])
def test_no_other_second_slab_touches_a_threads_grains(threads):
    """The threaded loop moves thread c's grains right after its slab 2c+1,
    while the others compute theirs: no other odd slab may touch them.  Where
    the limits allow, the threads get equal cost; a plate lying in one
    thread's rows is moved by that thread."""
    state, plates = random_bed(Lx=40.0, rows=24, spacing=0.99, jitter=0.02)
    sim = Simulation(state, Material(), EngineSettings(skin=0.3), plates)
    slabs, lo, hi = slab_bounds(sim._pa, sim._start, sim._nbr, sim._Lx, threads)
    rows, powner = thread_rows(sim._body, sim._pidx, sim._pptr, slabs, lo, hi)
    assert rows.tolist()[0] == 0 and rows[-1] == sim.n and np.all(np.diff(rows) > 0)
    touched = [np.union1d(np.arange(slabs[s], slabs[s + 1]), sim._nbr[sim._start[slabs[s]]:sim._start[slabs[s + 1]]])
               for s in range(1, 2 * threads, 2)]
    for d in range(threads):
        owner = np.searchsorted(rows, touched[d], side="right") - 1
        assert np.all(owner == d), f"slab {2 * d + 1} touches grains of another thread"
    cost = np.cumsum(np.where(sim._body == 0, 1.0, PLATE_GRAIN_COST))
    for c in range(1, threads):
        at_limit = rows[c] in (touched[c - 1].max() + 1, touched[c].min())
        assert at_limit or abs(cost[rows[c] - 1] - c * cost[-1] / threads) <= PLATE_GRAIN_COST, c
    for p in range(2):
        grains = sim._pidx[sim._pptr[p]:sim._pptr[p + 1]]
        c = powner[p]
        assert c >= 0 and np.all((rows[c] <= grains) & (grains < rows[c + 1])), p


def test_thread_rows_where_all_pairs_are_in_the_first_slab():
    """With every pair in the first slab (a thin bed) the second region
    computes no forces: any cut is safe, so the cuts only balance the cost;
    a plate whose grains straddle a cut is moved between the regions (-1)."""
    state, plates = random_bed(Lx=12.0, rows=3)
    sim = Simulation(state, Material(), EngineSettings(skin=0.3), plates)
    slabs, lo, hi = slab_bounds(sim._pa, sim._start, sim._nbr, sim._Lx, 2)
    rows, powner = thread_rows(sim._body, sim._pidx, sim._pptr, slabs, lo, hi)
    cost = grain_cost(sim, rows)
    assert rows[0] == 0 and rows[-1] == sim.n and abs(cost[0] - cost[1]) <= PLATE_GRAIN_COST
    straddling = np.array([0, sim.n - 1])
    _, powner = thread_rows(sim._body, straddling, np.array([0, 2, 2]), slabs, lo, hi)
    assert powner.tolist() == [-1, 0], "a plate without grains has nothing to move"


@pytest.mark.parametrize("threads", [2, 3])
@pytest.mark.parametrize("skin", [0.3, 2.0])
def test_rebuild_in_blocks_gives_the_serial_list(threads, skin):
    """The parallel rebuild (rows searched in blocks, joined in order) returns
    the one-thread rebuild's arrays exactly, from an empty list and from a
    list with contact history.  At skin 2 the pairs outnumber all blocks'
    first buffers (N each, from an empty list), so at least one is grown."""
    state, plates = random_bed()
    sim = Simulation(state, Material(), EngineSettings(skin=skin), plates)
    sim.run(300)
    n = sim.n
    empty = (np.zeros(n + 1, np.int64), np.zeros(0, np.int32), np.zeros(0), np.zeros(0), np.zeros(0),
             np.zeros(0, np.uint8))
    for old in (empty, (sim._start, sim._nbr, sim._cdt, sim._ct0, sim._cfn, sim._cst)):
        args = (sim._pa, sim._body, sim._pid, *old, sim._Lx, skin, sim._rmax_free)
        serial, blocks = rebuild(*args), rebuild(*args, threads)
        assert len(serial) == len(blocks) == 9
        for a, b in zip(serial, blocks):
            assert a.dtype == b.dtype and np.array_equal(a, b)
    assert np.count_nonzero(serial[8]) > 0, "the history should have been carried over"
    if skin == 2.0:
        assert serial[3][-1] > threads * n
