"""Placement and packing diagnostics, and the compacted packing being dense and random."""

import math

import numpy as np
import pytest

from grainflow.dem.state import BOTTOM, FREE, TOP
from grainflow.scenes.prepare import bond_order, loose_layer, packing_fraction, random_placement


def min_gap(x, y, r, Lx):
    dx = x[:, None] - x[None, :]
    dx -= Lx * np.round(dx / Lx)
    dist = np.hypot(dx, y[:, None] - y[None, :])
    np.fill_diagonal(dist, np.inf)
    return np.min(dist - (r[:, None] + r[None, :]))


def test_random_placement_has_no_overlaps_and_stays_in_the_band():
    rng = np.random.default_rng(3)
    r = rng.uniform(0.4, 0.6, 150)
    x, y = random_placement(r, 12.0, 2.0, 20.0, rng)
    assert min_gap(x, y, r, 12.0) >= 0
    assert np.all(y - r >= 2.0) and np.all(y + r <= 22.0) and np.all((0 <= x) & (x < 12.0))


def test_random_placement_refuses_an_impossible_density():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="no room .*place_fraction"):
        random_placement(np.full(200, 0.5), 10.0, 0.0, 10.0, rng, max_tries=200)


def test_loose_layer_is_ordered_plates_and_grains_without_overlap():
    rng = np.random.default_rng(5)
    s = loose_layer(60, 10.0, 0.2, 0.3, rng)
    body = s.body
    assert np.sum(body == BOTTOM) == 5 and np.sum(body == TOP) == 5 and np.sum(body == FREE) == 60
    assert min_gap(s.x, s.y, s.radius, s.Lx) >= 0
    d = 2 * s.radius[body == FREE]
    assert d.min() >= 0.9 and d.max() <= 1.1
    np.testing.assert_allclose(s.mass, (2 * s.radius) ** 2)
    # the loose band holds the grains at the requested area fraction
    area = np.sum(math.pi * s.radius[body == FREE] ** 2)
    assert area / (10.0 * (s.y[body == TOP].mean() - 1.0)) < 0.3 + 0.05


def test_packing_fraction_of_a_square_lattice_is_pi_over_4():
    xs, ys = np.meshgrid(np.arange(10) + 0.5, np.arange(12) + 1.67)
    px = np.arange(5) * 2.0 + 1.0
    x = np.r_[px, xs.ravel(), px]
    y = np.r_[np.zeros(5), ys.ravel(), np.full(5, 14.0)]
    r = np.r_[np.ones(5), np.full(xs.size, 0.5), np.ones(5)]
    body = np.r_[np.ones(5), np.zeros(xs.size), np.full(5, 2)].astype(np.int8)
    # plates' inner surfaces at 1 and 13; the band [2.5, 11.5] spans 9 lattice
    # periods and cuts disks off-centre: exact only with exact segment areas
    nu = packing_fraction(y, r, body, 10.0, margin=1.5)
    assert nu == pytest.approx(math.pi / 4, rel=1e-12)
    assert packing_fraction(y, r, body, 10.0, margin=1.3) == pytest.approx(math.pi / 4, rel=0.02)


def test_bond_order_tells_a_crystal_from_a_random_packing():
    rows, cols = 12, 20
    x = np.concatenate([(np.arange(cols) + 0.5 * (k % 2)) for k in range(rows)])
    y = np.repeat(2 + np.arange(rows) * math.sqrt(3) / 2, cols)
    r = np.full(x.size, 0.5)
    body = np.zeros(x.size, np.int8)
    glob, loc = bond_order(x, y, r, body, float(cols))
    assert glob == pytest.approx(1.0) and loc == pytest.approx(1.0)
    rng = np.random.default_rng(1)
    rx, ry = random_placement(np.full(240, 0.5), 20.0, 0.0, 20.0, rng)
    glob, _ = bond_order(rx, ry, np.full(240, 0.5), body[:240], 20.0, cutoff=1.6)
    assert glob < 0.25


def test_thin_preparation_is_a_dense_random_packing(tmp_path):
    """100 grains compacted at P = 40 between rough plates: nu near random close
    packing of frictional polydisperse disks, no hexagonal order."""
    from scenes_tiny import make_scene

    from grainflow.dem import Simulation
    from grainflow.scenes.run import simulate

    scene = make_scene("thin_prep", time=6.0)
    scene["geometry"].update(n_grains=100, Ly=10)
    out = simulate(scene, str(tmp_path / "prep.npz"))
    sim = Simulation.from_checkpoint(out)
    st = sim.state
    nu = packing_fraction(st.y, st.radius, st.body, st.Lx)
    glob, loc = bond_order(st.x, st.y, st.radius, st.body, st.Lx)
    assert 0.76 < nu < 0.86, nu
    assert glob < 0.45 and loc < 0.8, (glob, loc)
    s = sim.sample(contacts=False)
    # the top plate carries the load: sigma_yy = P within the rattle of a small layer
    assert abs(sim.state.vy[st.body == FREE]).max() < 1.0
    assert 0.5 * 40 < s.plate_fy[1] / st.Lx < 1.5 * 40
    free = st.body == FREE
    assert np.all(st.y[free] < st.y[st.body == TOP].mean()) and np.all(st.y[free] > 0)
