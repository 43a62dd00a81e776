"""Initial configurations: loose random placement between two rough plates,
and diagnostics of the compacted packing (packing fraction, bond order).

Geometry (all scenes): the bottom plate's diameter-2 grains sit at y = 0, so
its inner surface touches y = 1; free grains are placed without overlap by
random sequential addition in a loose band above it; the top plate sits just
above the highest grain.  Compaction is the job of the preparation protocols
(:mod:`grainflow.scenes.protocols`), which squeeze this loose packing under the
plate load (and gravity for the deep layer) into a dense random packing.
"""

import math

import numpy as np
from scipy.spatial import cKDTree

from grainflow.dem.state import BOTTOM, FREE, TOP, make_state, plate_chain

PLATE_DIAMETER = 2.0
#: gap left between the highest grain and the top plate when it is placed
PLATE_GAP = 0.05


def diameters(n, polydispersity, rng):
    """Grain diameters uniform in [1 - D/2, 1 + D/2] (D = ``polydispersity``), shape (n,)."""
    return rng.uniform(1.0 - polydispersity / 2.0, 1.0 + polydispersity / 2.0, n)


def random_placement(radius, Lx, y_floor, height, rng, obstacles=None, max_tries=20000):
    """Place disks of the given radii without overlap in a periodic-x band.

    Random sequential addition (largest disks first): each disk is tried at
    uniformly random centres with ``x`` in [0, Lx) and ``y`` in
    [y_floor + R, y_floor + height - R] until it overlaps neither a placed disk
    nor an obstacle.

    Args:
        radius: (n,) radii.  Lx: periodic length.  y_floor, height: the band.
        rng: numpy Generator.  obstacles: optional (x, y, radius) arrays (plates).
    Returns:
        (x, y) arrays of shape (n,), in the order of ``radius``.
    Raises ValueError when a disk finds no room after ``max_tries`` attempts.
    """
    radius = np.asarray(radius, float)
    n = len(radius)
    rmax = float(max(radius.max(initial=0.0), 0.0 if obstacles is None else np.max(obstacles[2], initial=0.0)))
    cell = 2.0 * rmax
    ncx = max(1, int(Lx // cell))
    cw = Lx / ncx
    grid = {}
    px, py, pr = [], [], []

    def add(x, y, r):
        key = (int(x // cw) % ncx, int(math.floor((y - y_floor) / cell)))
        grid.setdefault(key, []).append(len(px))
        px.append(x)
        py.append(y)
        pr.append(r)

    def free(x, y, r):
        cx, cy = int(x // cw) % ncx, int(math.floor((y - y_floor) / cell))
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for k in grid.get(((cx + dx) % ncx, cy + dy), ()):
                    ddx = x - px[k]
                    ddx -= Lx * round(ddx / Lx)
                    ddy = y - py[k]
                    if ddx * ddx + ddy * ddy < (r + pr[k]) ** 2:
                        return False
        return True

    if obstacles is not None:
        for x, y, r in zip(*obstacles):
            add(float(x) % Lx, float(y), float(r))
    n_obst = len(px)
    out = np.empty((n, 2))
    for i in np.argsort(-radius, kind="stable"):
        r = float(radius[i])
        if height < 2 * r:
            raise ValueError(f"placement band height = {height} cannot hold a grain of radius {r}")
        for _ in range(max_tries):
            x = float(rng.uniform(0.0, Lx))
            y = float(rng.uniform(y_floor + r, y_floor + height - r))
            if free(x, y, r):
                add(x, y, r)
                out[i] = (x, y)
                break
        else:
            raise ValueError(f"random placement found no room for grain {len(px) - n_obst + 1} of {n} "
                             f"in Lx * height = {Lx} * {height:.1f}: lower protocol.place_fraction")
    return out[:, 0], out[:, 1]


def loose_layer(n_grains, Lx, polydispersity, place_fraction, rng, min_height=0.0):
    """A loose random layer of free grains between two rough plates.

    The free grains fill the fraction ``place_fraction`` of a band of height
    H = max(min_height, A / (Lx place_fraction)) above the bottom plate (A:
    total grain area); the top plate is put just above the highest grain.
    Returns a :class:`grainflow.dem.State` ordered bottom plate, free grains,
    top plate, at rest.
    """
    d = diameters(n_grains, polydispersity, rng)
    r = d / 2.0
    area = float(np.sum(math.pi * r ** 2))
    height = max(min_height, area / (Lx * place_fraction))
    bx, by, br, bb = plate_chain(Lx, 0.0, BOTTOM, PLATE_DIAMETER)
    # the band starts at the plate centres: the plate grains themselves, as
    # obstacles, keep the free grains out of the plate and let them nest in its dips
    x, y = random_placement(r, Lx, 0.0, height + 0.5 * PLATE_DIAMETER, rng, obstacles=(bx, by, br))
    top_y = float(np.max(y + r)) + PLATE_GAP + 0.5 * PLATE_DIAMETER
    tx, ty, tr, tb = plate_chain(Lx, top_y, TOP, PLATE_DIAMETER)
    return make_state(np.r_[bx, x, tx], np.r_[by, y, ty], np.r_[br, r, tr], Lx,
                      body=np.r_[bb, np.full(n_grains, FREE, np.int8), tb])


def with_top_plate_lowered(state, gap=PLATE_GAP):
    """A copy of ``state`` (at rest) whose top plate sits ``gap`` above the highest free grain.

    Used after gravity settling in the deep preparation, so the loaded plate
    starts on the bed instead of falling onto it from high above.
    """
    free = state.body == FREE
    top = state.body == TOP
    highest = float(np.max(state.y[free] + state.radius[free]))
    plate_r = float(np.max(state.radius[top]))
    shift = highest + gap + plate_r - float(np.mean(state.y[top]))
    y = state.y.copy()
    y[top] += shift
    return make_state(state.x, y, state.radius, state.Lx, body=state.body, vx=state.vx.copy(),
                      vy=state.vy.copy(), omega=state.omega.copy(), mass=state.mass,
                      inertia=state.inertia, time=state.time, step=state.step)


def _disk_area_below(yc, r, h):
    """Area of disks (centres yc, radii r) below the line y = h (circular segments)."""
    d = np.clip(h - yc, -r, r)
    return r ** 2 * (math.pi - np.arccos(d / r)) + d * np.sqrt(np.maximum(r ** 2 - d ** 2, 0.0))


def packing_fraction(y, radius, body, Lx, margin=2.0):
    """Area fraction of the free grains in the band [y_lo + m, y_hi - m],
    where y_lo / y_hi are the inner surfaces of the bottom / top plates and
    m = min(margin, (y_hi - y_lo) / 4) keeps the band away from the plate
    roughness; exact circular-segment areas."""
    bottom, top = body == BOTTOM, body == TOP
    free = body == FREE
    y_lo = float(np.mean(y[bottom] + radius[bottom])) if bottom.any() else float(np.min(y[free] - radius[free]))
    y_hi = float(np.mean(y[top] - radius[top])) if top.any() else float(np.max(y[free] + radius[free]))
    if y_hi <= y_lo:
        raise ValueError(f"layer height {y_hi - y_lo:.2f} <= 0: the plates overlap")
    margin = min(margin, 0.25 * (y_hi - y_lo))  # thin test layers: keep half the layer
    a, b = y_lo + margin, y_hi - margin
    yf, rf = y[free], radius[free]
    inside = _disk_area_below(yf, rf, b) - _disk_area_below(yf, rf, a)
    return float(inside.sum() / (Lx * (b - a)))


def bond_order(x, y, radius, body, Lx, cutoff=1.15):
    """Hexatic bond-orientational order of the free grains.

    psi6_i = mean over neighbours j of exp(6 i theta_ij), neighbours being
    grains (plate grains excluded) with |r_ij| < cutoff (R_i + R_j).
    Returns (global, local): |mean_i psi6_i| (1 for a triangular crystal,
    ~ N^-1/2 for a random packing) and mean_i |psi6_i|.
    """
    free = np.flatnonzero(body == FREE)
    xf, yf, rf = x[free] % Lx, y[free], radius[free]
    y0 = yf.min() - 1.0
    box = [Lx, (yf.max() - y0) + 4.0 * rf.max() * cutoff + 2.0]
    tree = cKDTree(np.c_[xf, yf - y0], boxsize=box)
    pairs = tree.query_pairs(2.0 * rf.max() * cutoff, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    dx = xf[j] - xf[i]
    dx -= Lx * np.round(dx / Lx)
    dy = yf[j] - yf[i]
    keep = dx ** 2 + dy ** 2 < (cutoff * (rf[i] + rf[j])) ** 2
    i, j, dx, dy = i[keep], j[keep], dx[keep], dy[keep]
    z = np.exp(6j * np.arctan2(dy, dx))
    n = len(xf)
    s = np.zeros(n, complex)
    np.add.at(s, i, z)
    np.add.at(s, j, z)  # exp(6i(theta + pi)) = exp(6i theta)
    count = np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
    has = count > 0
    psi = s[has] / count[has]
    return float(abs(psi.mean())), float(np.abs(psi).mean())
