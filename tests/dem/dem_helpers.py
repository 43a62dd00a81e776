"""Shared builders for the engine tests."""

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
