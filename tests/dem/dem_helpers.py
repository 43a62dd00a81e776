"""Shared builders for the engine tests."""

import math

import numpy as np

from grainflow.dem import PlateControl, make_state, plate_chain


def two_disks(R1=0.5, R2=0.5, v0=1.0, gap=0.01, Lx=20.0, omega=(0.0, 0.0), vy=(0.0, 0.0)):
    """Two disks on the x axis approaching each other with relative speed 2 v0
    (centre of mass at rest when the masses are equal)."""
    x1 = Lx / 2 - R1 - gap / 2
    x2 = Lx / 2 + R2 + gap / 2
    return make_state([x1, x2], [5.0, 5.0], [R1, R2], Lx, vx=np.array([v0, -v0]),
                      vy=np.array(vy, dtype=float), omega=np.array(omega, dtype=float))


def disk_overlap(sim):
    """Overlap R_1 + R_2 - |r_1 - r_2| of the two grains of ``sim`` [d]."""
    st, R = sim.state, sim.state.radius
    return R[0] + R[1] - np.hypot(st.x[1] - st.x[0], st.y[1] - st.y[0])


def track_collision(sim, max_steps=100000, overlap=disk_overlap):
    """Step until ``overlap(sim)`` has turned positive and back; returns
    (contact duration from interpolated overlap crossings, state after)."""
    prev = overlap(sim)
    t_start = t_end = None
    for _ in range(max_steps):
        t_prev = sim.time
        sim.run(1)
        delta = overlap(sim)
        if t_start is None and prev <= 0 < delta:
            t_start = t_prev + (sim.time - t_prev) * (-prev) / (delta - prev)
        elif t_start is not None and prev > 0 >= delta:
            t_end = t_prev + (sim.time - t_prev) * prev / (prev - delta)
            break
        prev = delta
    assert t_end is not None, "collision did not end"
    sim.run(5)
    return t_end - t_start, sim.state


def random_bed(Lx=12.0, rows=6, seed=3, jitter=0.05, spacing=1.02):
    """Free grains on a perturbed lattice (row spacing ``spacing``) between a
    bottom and a top plate; spacing < 1 makes a compressed, contact-rich bed."""
    rng = np.random.default_rng(seed)
    bx, by, br, bb = plate_chain(Lx, 0.0, 1)
    ncol = int(Lx / spacing)
    fx = np.tile((np.arange(ncol) + 0.5) * (Lx / ncol), rows) + rng.uniform(-jitter, jitter, ncol * rows)
    fy = np.repeat(1.55 + spacing * np.arange(rows), ncol) + rng.uniform(-jitter, jitter, ncol * rows)
    fr = rng.uniform(0.45, 0.5, fx.size)
    tx, ty, tr, tb = plate_chain(Lx, fy.max() + 1.55, 2)
    state = make_state(np.concatenate([bx, fx, tx]), np.concatenate([by, fy, ty]),
                       np.concatenate([br, fr, tr]), Lx,
                       body=np.concatenate([bb, np.zeros(fx.size, np.int8), tb]),
                       vx=np.concatenate([np.zeros(bx.size), rng.normal(0, 1, fx.size), np.zeros(tx.size)]),
                       vy=np.concatenate([np.zeros(bx.size), rng.normal(0, 1, fx.size), np.zeros(tx.size)]))
    top = PlateControl("velocity", 2.0, "load", 10 * Lx) if spacing >= 1 else PlateControl("velocity", 2.0)
    plates = {1: PlateControl("fixed"), 2: top}
    return state, plates


def random_pairs(n=300, Lx=12.0, seed=3):
    """A dense random layer of n grains (periodic in x) and its brute-force half
    pair list within R_i + R_j + 0.3, as the kernels take them; some pairs touch,
    some do not, and some not touching carry a stale history that must be cleared."""
    from grainflow.dem.layout import INVM, NROW, RAD, X0, X1, Y0, Y1, T1
    rng = np.random.default_rng(seed)
    pa = np.zeros((NROW, n))
    pa[X0] = rng.uniform(0, Lx, n)
    pa[Y0] = rng.uniform(0, n / Lx * 0.75, n)
    pa[RAD] = rng.uniform(0.45, 0.55, n)
    pa[INVM] = 1.0 / (4.0 / math.pi * (2 * pa[RAD]) ** 2)
    pa[X1], pa[Y1], pa[T1] = rng.normal(0, 1, (3, n))
    start, nbr = [0], []
    for i in range(n):
        for j in range(i + 1, n):
            dx = (pa[X0, i] - pa[X0, j] + Lx / 2) % Lx - Lx / 2
            if math.hypot(dx, pa[Y0, i] - pa[Y0, j]) < pa[RAD, i] + pa[RAD, j] + 0.3:
                nbr.append(j)
        start.append(len(nbr))
    m = len(nbr)
    cst = rng.integers(0, 3, m).astype(np.uint8)
    cdt = np.where(cst != 0, rng.normal(0, 1e-4, m), 0.0)
    ct0 = np.where(cst != 0, rng.uniform(0, 1, m), 0.0)
    cfn = np.where(cst != 0, rng.uniform(0, 10, m), 0.0)
    return pa, np.array(start, np.int64), np.array(nbr, np.int32), (cdt, ct0, cfn, cst), Lx
