"""The force kernel's vector passes (grainflow.dem.simd) against the same
arithmetic in NumPy, bitwise; and the engine's scalar path (no JIT) against its
compiled one over a whole run."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from dem_helpers import random_pairs

NO_JIT = os.environ.get("NUMBA_DISABLE_JIT") == "1"


def _expected_sort(pa, start, nbr, Lx, lo, hi):
    """The touching pairs of rows lo..hi-1 and what the sort keeps of them, in NumPy."""
    from grainflow.dem.layout import RAD, X0, Y0
    owner = np.repeat(np.arange(start.size - 1), np.diff(start))
    k = np.arange(start[lo], start[hi])
    i, j = owner[k], nbr[k].astype(np.int64)
    dx = pa[X0, i] - pa[X0, j]
    dx = np.where(dx > 0.5 * Lx, dx - Lx, np.where(dx < -0.5 * Lx, dx + Lx, dx))
    dy = pa[Y0, i] - pa[Y0, j]
    rsum = pa[RAD, i] + pa[RAD, j]
    touching = ~(dx * dx + dy * dy >= rsum * rsum)
    return k[touching], i[touching], j[touching], dx[touching], dy[touching], rsum[touching]


@pytest.mark.parametrize("rows", [(0, None), (7, 211), (150, None)])
def test_pack_sort_and_gather_give_numpy_s_arithmetic(rows):
    """Packed rows, the touching pairs with their rows, separation and summed
    radii, and the gathered velocities and masses, for the whole list and for
    row ranges that start off a block of eight and end in a partial one."""
    from grainflow.dem import kernels as K
    from grainflow.dem.layout import INVM, RAD, T1, X0, X1, Y0, Y1
    pa, start, nbr, hist, Lx = random_pairs(seed=11)
    lo, hi = rows[0], pa.shape[1] if rows[1] is None else rows[1]
    iscr, fscr, packed = K.pair_scratch(start, pa)
    want_rows = np.stack([pa[X0], pa[Y0], pa[RAD], 0 * pa[X0], pa[X1], pa[Y1],
                          pa[RAD] * pa[T1], pa[INVM]], axis=1)
    np.testing.assert_array_equal(packed, want_rows)
    base = np.uint64(start[lo])
    nc = int(K._sort_pairs(lo, hi, packed, start, nbr, Lx, base, iscr, fscr))
    k, i, j, dx, dy, rsum = _expected_sort(pa, start, nbr, Lx, lo, hi)
    assert 20 < nc == k.size < start[hi] - start[lo]
    cols = slice(int(base), int(base) + nc)
    for got, want in ((iscr[K.S_PAIR, cols], k), (iscr[K.S_I, cols], i), (iscr[K.S_J, cols], j),
                      (fscr[K.C_DX, cols], dx), (fscr[K.C_DY, cols], dy),
                      (fscr[K.C_RSUM, cols], rsum)):
        np.testing.assert_array_equal(got, want)
    cdt, ct0, cfn, cst = (a.copy() for a in hist)
    K._gather_contacts(packed, cdt, ct0, cst, 7.5, iscr[K.S_PAIR], iscr[K.S_I], iscr[K.S_J], fscr,
                       base, base + np.uint64(nc))
    for row, want in ((K.C_SINV, pa[INVM, i] + pa[INVM, j]), (K.C_DVX, pa[X1, i] - pa[X1, j]),
                      (K.C_DVY, pa[Y1, i] - pa[Y1, j]), (K.C_RWI, pa[RAD, i] * pa[T1, i]),
                      (K.C_RWJ, pa[RAD, j] * pa[T1, j]),
                      (K.C_D0, np.where(hist[3][k] != 0, hist[0][k], 0.0))):
        np.testing.assert_array_equal(fscr[row, cols], want)
    new = hist[3][k] == 0
    assert new.any() and (~new).any()
    np.testing.assert_array_equal(ct0[k], np.where(new, 7.5, hist[1][k]))


def test_history_is_stored_for_every_listed_pair():
    """After the law: touching pairs take delta_t, F_n and their state from the
    law's columns; pairs that touched and no longer do are cleared; the rest keep
    what they hold (a pair of state 0 with a value left in it stays so)."""
    from grainflow.dem import kernels as K
    pa, start, nbr, hist, Lx = random_pairs(seed=12)
    cdt, ct0, cfn, cst = (a.copy() for a in hist)
    spare = np.nonzero(cst == 0)[0][::3]
    cdt[spare], cfn[spare] = 1.25, 2.5  # untouched by a clear that is not needed
    lo, hi = 5, pa.shape[1] - 3
    iscr, fscr, packed = K.pair_scratch(start, pa)
    base = np.uint64(start[lo])
    nc = int(K._sort_pairs(lo, hi, packed, start, nbr, Lx, base, iscr, fscr))
    cols = slice(int(base), int(base) + nc)
    rng = np.random.default_rng(1)
    fscr[K.C_D, cols] = rng.normal(0, 1e-4, nc)
    fscr[K.C_FN, cols] = rng.uniform(0, 10, nc)
    fscr[K.C_SLIDE, cols] = rng.integers(0, 2, nc)
    before = (cdt.copy(), cfn.copy(), cst.copy())
    K._store_history(lo, hi, start, iscr, fscr, cdt, cfn, cst, base, base + np.uint64(nc))
    k = iscr[K.S_PAIR, cols].astype(np.int64)
    listed = np.zeros(cst.size, bool)
    listed[start[lo]:start[hi]] = True
    touching = np.zeros(cst.size, bool)
    touching[k] = True
    cleared = listed & ~touching & (before[2] != 0)
    kept = ~touching & ~cleared
    assert cleared.sum() > 10 and (kept & listed & (before[0] != 0)).sum() > 5
    np.testing.assert_array_equal(cdt[k], fscr[K.C_D, cols])
    np.testing.assert_array_equal(cfn[k], fscr[K.C_FN, cols])
    np.testing.assert_array_equal(cst[k], np.where(fscr[K.C_SLIDE, cols] != 0, 2, 1))
    for got, old in zip((cdt, cfn, cst), before):
        np.testing.assert_array_equal(got[cleared], 0)
        np.testing.assert_array_equal(got[kept], old[kept])


_RUN = """
import hashlib, json, sys
import numpy as np
from grainflow.dem import EngineSettings, Material, Simulation
from grainflow.dem.warm import tiny_sheared_bed
out = {}
for integrator in ("verlet",):
    for threads in (1, 2):
        state, plates = tiny_sheared_bed(Lx=12.0, rows=4, seed=3)
        sim = Simulation(state, Material(mu=0.5), EngineSettings(
            integrator=integrator, threads=threads, gravity=1.0, skin=0.01,
            grains_per_thread=1), plates)
        sim.run(int(sys.argv[1]))
        h = hashlib.sha1()
        for a in (sim._pa, sim._cdt, sim._ct0, sim._cfn, sim._cst, sim._pq):
            h.update(np.ascontiguousarray(a).tobytes())
        out[f"{integrator} {threads} {sim.n_rebuilds}"] = h.hexdigest()
print(json.dumps(out))
"""


@pytest.mark.skipif(NO_JIT, reason="compares the compiled engine with the interpreted one")
def test_the_interpreted_engine_runs_bitwise_as_the_compiled_one():
    """The engine without the JIT (the scalar passes, as on a processor without
    AVX-512) and compiled (the vector passes where the processor has them) give
    the same bits after a sheared run with rebuilds, on one and two threads.
    Velocity Verlet: Gear's coefficients dt^(2-k) differ in the last bit for
    k = 4, 5 between Python's pow and Numba's integer power."""
    import numba
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs two Numba threads")
    steps = "400"
    compiled = subprocess.run([sys.executable, "-c", _RUN, steps], capture_output=True, text=True,
                              check=True)
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    interpreted = subprocess.run([sys.executable, "-c", _RUN, steps], capture_output=True,
                                 text=True, check=True, env=env)
    a, b = json.loads(compiled.stdout), json.loads(interpreted.stdout)
    assert len(a) == 2 and all(int(key.split()[2]) >= 3 for key in a)  # rebuilt in the run
    assert a == b
