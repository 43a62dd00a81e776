"""Compile every engine kernel once, on a tiny system (the warm_numba_cache rule)."""

import os
import sys
import tempfile
import time

import numba
import numpy as np

from grainflow.dem.material import Material
from grainflow.dem.simulation import EngineSettings, PlateControl, Simulation
from grainflow.dem.state import make_state, plate_chain


def tiny_sheared_bed(Lx=12.0, rows=3, seed=0):
    """A small sheared bed: bottom and top plates and ``rows`` rows of
    polydisperse free grains between them; returns (State, plates)."""
    rng = np.random.default_rng(seed)
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    ncol = int(Lx)
    fx = np.tile(np.arange(ncol) + 0.5, rows)
    fy = np.repeat(1.6 + 1.05 * np.arange(rows), ncol)
    fr = rng.uniform(0.45, 0.5, fx.size)
    tx, ty, tr, tb = plate_chain(Lx, fy.max() + 1.6, 2)
    state = make_state(np.concatenate([bx, fx, tx]), np.concatenate([by, fy, ty]),
                       np.concatenate([br, fr, tr]), Lx,
                       body=np.concatenate([bb, np.zeros(fx.size, np.int8), tb]),
                       vx=np.concatenate([np.zeros(bx.size), rng.normal(0, 0.5, fx.size),
                                          np.zeros(tx.size)]))
    plates = {1: PlateControl("fixed"), 2: PlateControl("velocity", 1.0, "load", 5.0 * Lx)}
    return state, plates


def warm_cache(verbose=True):
    """Compile (or load from the cache) every kernel: both integrators, with
    and without gravity and plates, one thread and (if available) two, plus
    rebuilds, sampling and checkpointing.  Returns the seconds it took."""
    t0 = time.perf_counter()
    threads = [1] + ([2] if numba.config.NUMBA_NUM_THREADS >= 2 else [])
    mat = Material(mu=0.5)
    with tempfile.TemporaryDirectory() as tmp:
        for integrator in ("verlet", "gear"):
            for gravity in (0.0, 1.0):
                for with_plates in (False, True):
                    for nthreads in threads:
                        state, plates = tiny_sheared_bed()
                        if not with_plates:
                            free = state.body == 0
                            state = make_state(state.x[free], state.y[free], state.radius[free],
                                               state.Lx, vx=state.vx[free])
                            plates = {}
                        settings = EngineSettings(dt=1e-4, integrator=integrator, skin=0.01,
                                                  threads=nthreads, gravity=gravity)
                        sim = Simulation(state, mat, settings, plates)
                        sim.run(60)
                        sim.kick(0.1, 0.1, seed=1)
                        sim.sample(contacts=True)
                        path = os.path.join(tmp, "warm.npz")
                        sim.checkpoint(path)
                        Simulation.from_checkpoint(path).run(5)
    seconds = time.perf_counter() - t0
    if verbose:
        print(f"grainflow.dem: kernels ready in {seconds:.1f} s", file=sys.stderr)
    return seconds
