"""Neighbour search: cell lists with a Verlet skin, half list in CSR form.

``rebuild`` sorts the particles by cell (cache locality), builds the list of
pairs closer than R_i + R_j + skin (minimum image in x) and carries the
contact history over from the previous list.  Free-free pairs appear once
(forward half stencil of cells, or j > i for a period under 3 cells);
plate-grain rows list their free neighbours; pairs of two
plate grains never appear.  The list stays valid while no particle has moved
more than skin/2 since the build.
"""

import math

import numpy as np

from numba import prange

from grainflow._numba import jit, pjit
from grainflow.dem.layout import NROW, RAD, X0, XREF, Y0, YREF
from grainflow.dem.periodic import minimum_image


@jit
def _old_history(pid, start, nbr, cdt, ct0, cfn, cst):
    """Active contacts of the old list bucketed by the smaller original id
    (CSR: hstart over ids, partner id, delta_t, start time, F_n, state).

    delta_t needs no reorientation: v_t, hence delta_t and F_t, are unchanged
    when i and j swap (n and t both change sign)."""
    n = start.shape[0] - 1
    hstart = np.zeros(n + 1, np.int64)
    for i in range(n):
        a = pid[i]
        for k in range(start[i], start[i + 1]):
            if cst[k] != 0:
                b = pid[nbr[k]]
                hstart[min(a, b) + 1] += 1
    for c in range(n):
        hstart[c + 1] += hstart[c]
    nact = hstart[n]
    fill = hstart[:n].copy()
    hb = np.empty(nact, np.int64)
    vd = np.empty(nact)
    vt0 = np.empty(nact)
    vfn = np.empty(nact)
    vst = np.empty(nact, np.uint8)
    for i in range(n):
        a = pid[i]
        for k in range(start[i], start[i + 1]):
            if cst[k] != 0:
                b = pid[nbr[k]]
                lo = min(a, b)
                m = fill[lo]
                fill[lo] += 1
                hb[m] = max(a, b)
                vd[m] = cdt[k]
                vt0[m] = ct0[k]
                vfn[m] = cfn[k]
                vst[m] = cst[k]
    return hstart, hb, vd, vt0, vfn, vst


@pjit
def rebuild(pa, body, pid, start, nbr, cdt, ct0, cfn, cst, Lx, skin, rmax_free, threads=1):
    """Cell-sort the particles and build a new half neighbour list.

    pa: (NROW, N) particle rows; body (int8, N); pid (int64, N) original index;
    start/nbr/cdt/ct0/cfn/cst: the old list and its contact history; Lx: period;
    skin: Verlet skin (d); rmax_free: largest free-grain radius; threads: blocks
    of rows searched in parallel (the list is the same for any count).
    Returns (pa, body, pid, start, nbr, cdt, ct0, cfn, cst) in the new order.

    The row permutation, the pair search and the history carry-over run on
    the blocks in parallel; each block searches into a buffer of its own
    (grown and searched again when it fills), and the buffers are joined in
    row order.
    """
    N = pa.shape[1]
    T = threads
    hist = _old_history(pid, start, nbr, cdt, ct0, cfn, cst)
    grid, perm, cell, cstart, cellsy = _cell_sort(pa, Lx, 2.0 * rmax_free + skin)
    pa2, body2, pid2, cell2 = _permuted(pa, body, pid, cell, perm)
    for r in prange(NROW):
        _permute_rows(pa, perm, pa2, r, r + 1)
    rows = np.empty(T + 1, np.int64)
    for b in range(T + 1):
        rows[b] = (N * b) // T
    st = np.empty(N + 1, np.int64)
    cap = max(64, start[start.shape[0] - 1] + N)
    counts = np.empty(T + 1, np.int64)
    counts[0] = 0
    while True:
        buf = np.empty((T, cap), np.int32)
        for b in prange(T):
            counts[b + 1] = _search_rows(rows[b], rows[b + 1], pa2, body2, cell2, cstart, cellsy, grid,
                                         Lx, skin, rmax_free, st, buf[b])
        if _all_found(counts):
            break
        cap *= 2
    for b in range(T):
        counts[b + 1] += counts[b]
    n = counts[T]
    nb = np.empty(n, np.int32)
    for b in prange(T):
        _join_block(rows[b], rows[b + 1], counts[b], counts[b + 1], buf[b], st, nb)
    st[N] = n
    ndt, nt0, nfn, nst = _new_history(n)
    for b in prange(T):
        _carry_history(rows[b], rows[b + 1], pid2, st, nb, hist, ndt, nt0, nfn, nst)
    return pa2, body2, pid2, st, nb, ndt, nt0, nfn, nst


@jit
def _all_found(counts):
    """Whether every block's search fit its buffer (counts[1:] >= 0); a serial
    loop, where Numba would make counts[1:].min() a parallel region."""
    for b in range(1, counts.shape[0]):
        if counts[b] < 0:
            return False
    return True


@jit
def _join_block(lo, hi, off, end, bufb, st, nb):
    """Block of rows lo..hi-1, searched into bufb, into columns off..end-1 of the list."""
    for i in range(lo, hi):
        st[i] += off
    for k in range(end - off):
        nb[off + k] = bufb[k]


@jit
def _cell_sort(pa, Lx, cs):
    """Grains into square-ish cells of side >= cs (d) in rows of ncx cells.

    Returns ((ncx, ncy, wx, cs), perm: grain of each new position (cell
    order), cell: cell of each grain (old order), cstart: CSR start of each
    cell in the new order, cellsy: row of each cell)."""
    N = pa.shape[1]
    ncx = int(Lx // cs)
    if ncx < 1:
        ncx = 1
    wx = Lx / ncx
    x = pa[X0]
    y = pa[Y0]
    ymin = y.min()
    ymax = y.max()
    ncy = int((ymax - ymin) // cs) + 1
    ncell = ncx * ncy
    cell = np.empty(N, np.int64)
    count = np.zeros(ncell + 1, np.int64)
    for i in range(N):
        cx = int(x[i] / wx)
        if cx >= ncx:
            cx = ncx - 1
        elif cx < 0:
            cx = 0
        cy = int((y[i] - ymin) / cs)
        if cy >= ncy:
            cy = ncy - 1
        elif cy < 0:
            cy = 0
        c = cy * ncx + cx
        cell[i] = c
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    cstart = count.copy()
    perm = np.empty(N, np.int64)
    fill = count[:ncell].copy()
    for i in range(N):
        c = cell[i]
        perm[fill[c]] = i
        fill[c] += 1
    cellsy = np.empty(ncell, np.int64)  # row of each cell (no integer division per grain)
    for c in range(ncell):
        cellsy[c] = c // ncx
    return (ncx, ncy, wx, cs), perm, cell, cstart, cellsy


@jit
def _permuted(pa, body, pid, cell, perm):
    """The new particle array (rows to be filled by ``_permute_rows``) and
    body, pid, cell in the new order."""
    N = pa.shape[1]
    pa2 = np.empty_like(pa)
    body2 = np.empty_like(body)
    pid2 = np.empty_like(pid)
    cell2 = np.empty(N, np.int64)
    for k in range(N):
        body2[k] = body[perm[k]]
        pid2[k] = pid[perm[k]]
        cell2[k] = cell[perm[k]]
    return pa2, body2, pid2, cell2


@jit
def _permute_rows(pa, perm, pa2, r0, r1):
    """Rows r0..r1-1 of pa2 = pa in the order perm; the XREF/YREF rows take
    the new positions (the reference of the skin criterion)."""
    N = pa.shape[1]
    for r in range(r0, r1):
        src = pa[X0 if r == XREF else (Y0 if r == YREF else r)]
        dst = pa2[r]
        for k in range(N):
            dst[k] = src[perm[k]]


@jit
def _search_rows(lo, hi, pa2, body2, cell2, cstart, cellsy, grid, Lx, skin, rmax_free, st, nb):
    """Neighbours of rows lo..hi-1 (cell-sorted pa2) closer than R_i + R_j +
    skin into nb from 0 on, st[i] their start within nb; returns their count,
    or -1 where nb is too short."""
    ncx, ncy, wx, cs = grid
    x = pa2[X0]
    y = pa2[Y0]
    rad = pa2[RAD]
    cap = nb.shape[0]
    # cells to scan for one row: cell index and first candidate
    cl_c = np.empty(ncx * ncy + 5, np.int64)
    cl_j0 = np.empty(ncx * ncy + 5, np.int64)
    half = ncx >= 3  # forward half stencil is exact once the x period spans 3 cells
    n = 0
    for i in range(lo, hi):
        st[i] = n
        ci = cell2[i]
        cy = cellsy[ci]
        cx = ci - cy * ncx
        xi = x[i]
        yi = y[i]
        ri = rad[i]
        free_i = body2[i] == 0
        ncl = 0
        if free_i and half:
            # free-free pairs once: later grains of the own cell, then the
            # forward cells (x+1, y), (x-1, y+1), (x, y+1), (x+1, y+1)
            cl_c[0] = ci
            cl_j0[0] = i + 1
            ncl = 1
            for q in range(4):
                yy = cy + (0 if q == 0 else 1)
                if yy >= ncy:
                    continue
                xx = cx + (1 if q == 0 or q == 3 else (-1 if q == 1 else 0))
                if xx < 0:
                    xx += ncx
                elif xx >= ncx:
                    xx -= ncx
                c = yy * ncx + xx
                cl_c[ncl] = c
                cl_j0[ncl] = cstart[c]
                ncl += 1
            lower_only = False
        else:
            if free_i:
                rx = 1
                ry = 1
            else:
                cut = ri + rmax_free + skin
                rx = int(math.ceil(cut / wx))
                ry = int(math.ceil(cut / cs))
            y0 = max(0, cy - ry)
            y1 = min(ncy - 1, cy + ry)
            allx = 2 * rx + 1 >= ncx
            nxs = ncx if allx else 2 * rx + 1
            for yy in range(y0, y1 + 1):
                for ox in range(nxs):
                    if allx:
                        xx = ox
                    else:
                        xx = cx - rx + ox
                        if xx < 0:
                            xx += ncx
                        elif xx >= ncx:
                            xx -= ncx
                    c = yy * ncx + xx
                    cl_c[ncl] = c
                    cl_j0[ncl] = cstart[c]
                    ncl += 1
            lower_only = free_i  # small period: full stencil, keep j > i
        for q in range(ncl):
            for j in range(cl_j0[q], cstart[cl_c[q] + 1]):
                if body2[j] != 0:
                    continue
                if lower_only and j <= i:
                    continue
                dx = minimum_image(xi - x[j], Lx)
                dy = yi - y[j]
                cut = ri + rad[j] + skin
                if dx * dx + dy * dy < cut * cut:
                    if n == cap:
                        return -1
                    nb[n] = j
                    n += 1
    return n


@jit
def _new_history(n):
    """Zeroed history of n pairs: delta_t, start time, F_n, state."""
    return np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n, np.uint8)


@jit
def _carry_history(lo, hi, pid2, st, nb, hist, ndt, nt0, nfn, nst):
    """Copy the history of the old list's active contacts (``_old_history``)
    to the pairs of rows lo..hi-1 of the new list."""
    hstart, hb, vd, vt0, vfn, vst = hist
    if hb.shape[0] == 0:
        return
    for i in range(lo, hi):
        a = pid2[i]
        for k in range(st[i], st[i + 1]):
            b = pid2[nb[k]]
            lo_id = min(a, b)
            hi_id = max(a, b)
            for m in range(hstart[lo_id], hstart[lo_id + 1]):
                if hb[m] == hi_id:
                    ndt[k] = vd[m]
                    nt0[k] = vt0[m]
                    nfn[k] = vfn[m]
                    nst[k] = vst[m]
                    break


def max_cutoff(radius, body, skin):
    """Largest interaction range R_i + R_j + skin over pairs that can interact
    (free-free and free-plate), and the largest free-grain radius."""
    free = body == 0
    rmax_free = float(radius[free].max()) if free.any() else float(radius.max())
    rmax_plate = float(radius[~free].max()) if (~free).any() else 0.0
    return max(2 * rmax_free, rmax_free + rmax_plate) + skin, rmax_free


def chunk_bounds(cost, nchunks):
    """Row ranges that split the pair list into ``nchunks`` pieces of nearly equal
    cost; cost: cumulative cost over rows (N + 1, such as the CSR ``start``
    for pair counts, or ``pair_cost``).  int64 array of nchunks + 1."""
    n = cost.shape[0] - 1
    targets = np.arange(1, nchunks) * (cost[-1] / nchunks)
    inner = np.searchsorted(cost[:-1], targets, side="left")
    return np.concatenate(([0], np.minimum(inner, n), [n])).astype(np.int64)


#: cost of a pair that touches in the force kernel, in units of a pair that
#: does not (its gather, law and scatter against the sort alone; measured in
#: docs/benchmark.md, "Sixth round")
TOUCHING_PAIR_COST = 3.5


@jit
def pair_cost(pa, start, nbr, Lx):
    """Cumulative force-kernel cost over rows (float64, N + 1): a listed pair
    counts 1, or TOUCHING_PAIR_COST where its grains touched at the build
    (XREF, YREF: stored with the state, so a resumed run splits the same)."""
    n = start.shape[0] - 1
    x = pa[XREF]
    y = pa[YREF]
    rad = pa[RAD]
    out = np.zeros(n + 1)
    for i in range(n):
        c = 0.0
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            dx = minimum_image(x[i] - x[j], Lx)
            dy = y[i] - y[j]
            rsum = rad[i] + rad[j]
            c += TOUCHING_PAIR_COST if dx * dx + dy * dy < rsum * rsum else 1.0
        out[i + 1] = out[i] + c
    return out


def slab_bounds(pa, start, nbr, Lx, threads):
    """Row ranges of the 2 * threads slabs of the threaded force loop (int64,
    2 * threads + 1), of nearly equal cost (``pair_cost``), and the rows their
    pairs touch (``_touched_rows``: lowest, highest + 1), for ``thread_rows``.

    ``kernels.advance_threads`` has thread c compute slab 2c, then slab 2c+1;
    that no two threads add to the same grain at once needs the grains the
    pairs of slab s touch to lie below those of slab s + 2, which a
    cell-sorted half list gives when a slab is thicker than a pair's reach in
    rows.  Where it does not hold (a bed too small for its threads), every
    pair goes in the first slab: the forces then run on one thread, the rest
    still in parallel.
    """
    slabs = chunk_bounds(pair_cost(pa, start, nbr, Lx), 2 * threads)
    lo, hi = _touched_rows(start, nbr, slabs)
    if not _slabs_disjoint(lo, hi):
        slabs[1:] = start.shape[0] - 1
        lo, hi = _touched_rows(start, nbr, slabs)
    return slabs, lo, hi


@jit
def _touched_rows(start, nbr, slabs):
    """Smallest and largest + 1 row (int64, each len(slabs) - 1) the pairs of
    each slab touch: its rows and their partners."""
    ns = slabs.shape[0] - 1
    lo = np.empty(ns, np.int64)
    hi = np.empty(ns, np.int64)
    for s in range(ns):
        lo[s] = slabs[s]
        hi[s] = slabs[s + 1]
        for i in range(slabs[s], slabs[s + 1]):
            for k in range(start[i], start[i + 1]):
                lo[s] = min(lo[s], nbr[k])
                hi[s] = max(hi[s], nbr[k] + 1)
    return lo, hi


@jit
def _slabs_disjoint(lo, hi):
    """Whether the rows touched by the pairs of each slab s (its rows and their
    partners; lo, hi from ``_touched_rows``) all lie below those touched by
    slab s + 2."""
    for s in range(lo.shape[0] - 2):
        if hi[s] > lo[s + 2]:
            return False
    return True


#: cost of moving one plate grain (the plates' two passes) in units of one
#: free grain's Verlet pass (docs/benchmark.md, "Seventh round")
PLATE_GRAIN_COST = 3.7


@jit
def thread_rows(body, pidx, pptr, slabs, lo, hi):
    """The grains and plates each of the T threads of the threaded step loop
    moves: row ranges (int64, T + 1) and the thread of each plate (int64, 2;
    -1: moved by thread 0 after the step's phases, between two barriers).

    ``kernels.advance_threads`` has thread c move its grains right after its
    second slab (2c + 1) while the other threads still compute theirs, so
    its rows must hold no grain another thread's second slab touches: the cut
    between threads c - 1 and c lies at or above every row the odd slabs below
    touch and at or below every row those above touch (``slab_bounds`` makes
    such a cut exist).  Within those limits the cuts give the threads equal
    cost, a plate grain counting PLATE_GRAIN_COST free grains.  A plate whose
    grains all lie in one thread's rows is moved by that thread.  slabs, lo,
    hi: as ``slab_bounds`` returns them.
    """
    N = body.shape[0]
    T = (slabs.shape[0] - 1) // 2
    cost = np.empty(N)
    for i in range(N):
        cost[i] = 1.0 if body[i] == 0 else PLATE_GRAIN_COST
    total = cost.sum()
    rows = np.empty(T + 1, np.int64)
    rows[0] = 0
    rows[T] = N
    acc = 0.0
    i = 0
    for c in range(1, T):
        while i < N and acc + cost[i] <= total * c / T:
            acc += cost[i]
            i += 1
        least = 0  # above every row an odd slab of threads below touches
        most = N  # below every row an odd slab of threads from c on touches
        for d in range(T):
            s = 2 * d + 1
            if slabs[s] == slabs[s + 1]:
                continue
            if d < c:
                least = max(least, hi[s])
            else:
                most = min(most, lo[s])
        rows[c] = min(max(i, least), most)  # grows with c: i, least and most do
    powner = np.full(2, -1, np.int64)
    for p in range(2):
        if pptr[p + 1] == pptr[p]:
            powner[p] = 0  # no grains: nothing to move
            continue
        first = pidx[pptr[p]:pptr[p + 1]].min()
        last = pidx[pptr[p]:pptr[p + 1]].max()
        for c in range(T):
            if rows[c] <= first and last < rows[c + 1]:
                powner[p] = c
    return rows, powner
