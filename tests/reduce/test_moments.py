"""Per-bin moments: the contact stress summed over bins is the total virial."""

import numpy as np
import pytest

from grainflow.reduce.frames import Chunk
from grainflow.reduce.geometry import Bins, max_span
from grainflow.reduce.moments import IDX, chunk_moments, contact_tensors


def random_chunk(rng, k, n, nc, Lx, H):
    x = rng.uniform(0, Lx, (k, n))
    y = rng.uniform(1.0, H - 1.0, (k, n))
    vx, vy = rng.standard_normal((2, k, n))
    ci = rng.integers(0, n, nc * k)
    cj = (ci + rng.integers(1, n, nc * k)) % n
    cframe = np.repeat(np.arange(k), nc)
    return Chunk(0, x, y, vx, vy, cframe, ci, cj, rng.uniform(0, 5, nc * k),
                 rng.uniform(-1, 1, nc * k), rng.random(nc * k) < 0.4)


def test_contact_tensor_signs_and_minimum_image():
    # i at x = 0.2 and j at x = 9.7 with Lx = 10: l = r_i - r_j = (+0.5, 0) by minimum image
    t = contact_tensors((np.array([0.2]), np.array([1.0])), (np.array([9.7]), np.array([1.0])),
                        np.array([3.0]), np.array([0.5]), 10.0)
    # n = (1, 0), t = (0, -1): f = (3, -0.5); columns l_x f_x, l_x f_y, l_y f_x, l_y f_y
    assert np.allclose(t, [[1.5, -0.25, 0.0, 0.0]])
    # a repulsive contact has a positive trace (compression positive)
    t = contact_tensors((np.array([1.0]), np.array([2.0])), (np.array([1.3]), np.array([1.1])),
                        np.array([2.0]), np.array([0.0]), 10.0)
    assert t[0, 0] + t[0, 3] > 0


def test_bins_sum_to_total_virial_area_mass_and_momentum():
    rng = np.random.default_rng(7)
    k, n, nc, Lx, H = 3, 200, 300, 12.0, 15.0
    ch = random_chunk(rng, k, n, nc, Lx, H)
    radius = rng.uniform(0.4, 0.6, n)
    mass = (2 * radius) ** 2
    bins = Bins(0.0, 0.8, int(np.ceil(H / 0.8)), Lx)
    mom = chunk_moments(ch, radius, mass, bins, max_span(bins, radius.max()))
    assert mom.shape == (k, bins.n, 18)
    for f in range(k):
        sel = ch.cframe == f
        tens = contact_tensors((ch.x[f, ch.ci[sel]], ch.y[f, ch.ci[sel]]),
                               (ch.x[f, ch.cj[sel]], ch.y[f, ch.cj[sel]]),
                               ch.fn[sel], ch.ft[sel], Lx)
        solid = ch.solid[sel]
        S = mom[f, :, IDX["Sxx"]:IDX["Sxx"] + 4].sum(axis=0)
        F = mom[f, :, IDX["Fxx"]:IDX["Fxx"] + 4].sum(axis=0)
        assert np.allclose(S, tens[solid].sum(axis=0))
        assert np.allclose(F, tens[~solid].sum(axis=0))
        assert mom[f, :, IDX["V"]].sum() == pytest.approx(np.sum(np.pi * radius ** 2))
        assert mom[f, :, IDX["N"]].sum() == pytest.approx(n)
        assert mom[f, :, IDX["Px"]].sum() == pytest.approx(np.sum(mass * ch.vx[f]))
        assert mom[f, :, IDX["Kxy"]].sum() == pytest.approx(np.sum(mass * ch.vx[f] * ch.vy[f]))
        assert mom[f, :, IDX["C"]].sum() == pytest.approx(2 * sel.sum())
        assert mom[f, :, IDX["Cs"]].sum() == pytest.approx(2 * solid.sum())


def test_batched_moments_equal_one_batch(monkeypatch):
    import grainflow.reduce.moments as moments

    rng = np.random.default_rng(8)
    ch = random_chunk(rng, 7, 50, 40, 10.0, 8.0)
    radius = rng.uniform(0.4, 0.6, 50)
    bins = Bins(0.0, 1.0, 8, 10.0)
    whole = chunk_moments(ch, radius, radius ** 2 * 4, bins, 3)
    monkeypatch.setattr(moments, "BATCH_GRAIN_FRAMES", 120)  # 2 frames per batch
    assert np.allclose(chunk_moments(ch, radius, radius ** 2 * 4, bins, 3), whole)


def test_plate_contact_halves_go_to_each_grains_own_bins():
    from grainflow.reduce.geometry import area_fractions

    # plate grain 0 (R = 1) centred at y = 1, free grain 1 (R = 0.5) at y = 2.4, touching
    x, y, R = np.array([[3.0, 3.3]]), np.array([[1.0, 2.4]]), np.array([1.0, 0.5])
    ch = Chunk(0, x, y, np.zeros((1, 2)), np.zeros((1, 2)), np.array([0]), np.array([1]),
               np.array([0]), np.array([7.0]), np.array([1.5]), np.array([True]))
    bins = Bins(0.0, 1.0, 4, 10.0)
    mom = chunk_moments(ch, R, 4 * R ** 2, bins, 3)[0]
    tens = contact_tensors((x[0, [1]], y[0, [1]]), (x[0, [0]], y[0, [0]]), ch.fn, ch.ft, 10.0)[0]
    idx, w = area_fractions(y[0], R, bins, 3)
    expect = np.zeros((4, 4))
    for g in range(2):
        np.add.at(expect, idx[g], 0.5 * w[g][:, None] * tens[None, :])
    assert np.allclose(mom[:, IDX["Sxx"]:IDX["Sxx"] + 4], expect)
    assert np.allclose(expect[0], 0.25 * tens)  # half of the plate grain lies in bin 0
    ends = np.bincount(idx.ravel(), w.ravel(), minlength=4)  # one contact end per grain
    assert np.allclose(mom[:, IDX["C"]], ends) and ends.sum() == pytest.approx(2.0)
