"""Compiled time stepping: predict/drift, contact forces, correct/kick.

``advance`` (one thread) and ``advance_threads`` (several) run ``nsteps``
steps inside one compiled loop and return only when the neighbour list needs
a rebuild, on a blow-up, or when done.  A rebuild return happens after the
positions of a step have been advanced and before its forces: the caller
rebuilds and calls again with ``mid_step=True``.

Velocity Verlet (per step): v += dt/2 a; x += dt v; forces; v += dt/2 a.
Gear (fifth order, unscaled derivatives r_k = d^k x/dt^k): Taylor predictor;
forces at the predicted state; corrector r_k += c_k (k!/2) dt^(2-k) (a - a_p)
with c = (3/16, 251/360, 1, 11/18, 1/6, 1/60).
Plates are rigid bodies that only translate; their grains follow them.
The threaded loop splits the pair list into slabs of rows that two threads
never add forces to at once (``advance_threads``), in a fixed order, so a run
is bitwise deterministic for a given thread count; its threads run the whole
call in one parallel region and meet at spin barriers (``spin``).
"""

import math

import numpy as np
from numba import prange

from grainflow._numba import jit, pjit
from grainflow.dem.contact import normal_force, tangential_force
from grainflow.dem.layout import (
    BLOWUP_NAN, BLOWUP_OVERLAP, FX, FY, GEAR, GEAR_C, INVI, INVM, NOT_CONCURRENT, OFFX, OFFY, OK,
    RAD, REBUILD, T0, T1, TQ, X0, X1, X_FORCE, X_FREE, X_VELOCITY, XREF, Y0, Y1, Y_LOAD, YREF,
)
from grainflow.dem.periodic import minimum_image, wrap
from grainflow.dem.simd import (
    LANES, PACK_WIDTH, PK_INVM, PK_R, PK_RW, PK_VX, PK_VY, PK_X, PK_Y, VECTOR_PASSES, gather_block,
    history_block, pack_block, sort_block,
)
from grainflow.dem.spin import (
    INTERPRETED, START_PATIENCE, arrive, barrier, new_words, python_threads,
)

# parameter vector slots (float64 prm, int64 iprm)
P_DT, P_KN, P_KT, P_GN, P_MU, P_G, P_MAXOV, P_HSKIN2, P_LX = range(9)
I_INTEG, I_CLAMP = range(2)


#: Numba indexes arrays with unsigned integers without the negative-index
#: fix-up (a 2-3x difference in these loops), so hot loops index with U(...).
U = np.uint64


#: integer scratch rows of the force kernel (uint32, (S_ROWS, pairs)): the
#: touching pairs, the row i of every listed pair (filled by
#: ``pair_scratch``), the rows i and j of each touching pair, and the mask of
#: the touching pairs of each block of LANES listed pairs (VECTOR_PASSES)
S_PAIR, S_OWNER, S_I, S_J, S_MASK = range(5)
S_ROWS = 5
#: set bits of each byte value (the touching pairs of a block's mask)
_POPCOUNT8 = np.array([bin(m).count("1") for m in range(256)], np.int64)
#: float scratch rows, one column per touching pair: what the contact law reads
#: (separation, summed radii and inverse masses, relative velocity, R_i w_i,
#: R_j w_j, stored delta_t)
C_DX, C_DY, C_RSUM, C_SINV, C_DVX, C_DVY, C_RWI, C_RWJ, C_D0 = range(9)
#: and what it returns (force on i, F_t, delta_t, F_n, 1.0 where sliding),
#: written over rows it has read: in cache already, and a scratch of 9 rows
C_FX, C_FY, C_FT, C_D, C_FN, C_SLIDE = C_DX, C_DY, C_RSUM, C_SINV, C_DVX, C_DVY
C_ROWS = 9


@jit
def pair_scratch(start, pa):
    """Scratch of ``pair_forces`` for the pair list with row starts ``start``
    (CSR, N + 1) and the grains ``pa``: (uint32 (S_ROWS, pairs), float64
    (C_ROWS, pairs), float64 (N, PACK_WIDTH)).  Its S_OWNER row holds the row
    i of each listed pair, so the kernel's first pass runs over the pairs in
    one flat loop; the last is what the sort and the gather read of every
    grain, packed (``pack_grains``; the step loops pack it again after every
    move)."""
    npairs = start[start.shape[0] - 1]
    n = max(npairs, 1)
    iscr = np.empty((S_ROWS, n), np.uint32)
    owner = iscr[S_OWNER]
    for i in range(start.shape[0] - 1):
        for k in range(start[i], start[i + 1]):
            owner[k] = i
    packed = np.zeros((pa.shape[1], PACK_WIDTH))
    pack_grains(0, pa.shape[1], pa, packed)
    return iscr, np.empty((C_ROWS, n)), packed


@jit
def _pack_grain(pa, i, packed):
    """Grain i's row of ``packed``: x, y, R (the sort's half), v_x, v_y, R omega,
    1/m (the gather's), see ``simd``; column 3 zero."""
    packed[i, PK_X] = pa[X0, i]
    packed[i, PK_Y] = pa[Y0, i]
    packed[i, PK_R] = pa[RAD, i]
    packed[i, PK_R + 1] = 0.0
    packed[i, PK_VX] = pa[X1, i]
    packed[i, PK_VY] = pa[Y1, i]
    packed[i, PK_RW] = pa[RAD, i] * pa[T1, i]
    packed[i, PK_INVM] = pa[INVM, i]


@jit
def pack_grains(lo, hi, pa, packed):
    """Rows lo..hi-1 of the packed block the sort and the gather read
    (``pair_scratch``), from the grains' rows in ``pa``; with VECTOR_PASSES in
    blocks of LANES (``simd.pack_block``)."""
    first = np.int64(lo)
    if VECTOR_PASSES:
        while first + LANES <= np.int64(hi):
            pack_block(pa[X0], pa[Y0], pa[RAD], pa[X1], pa[Y1], pa[T1], pa[INVM], packed, first)
            first += LANES
    for i in range(U(first), U(hi)):
        _pack_grain(pa, i, packed)


@jit
def pack_free_grains(lo, hi, pa, body, packed):
    """``pack_grains`` for the free grains (body 0) of lo..hi-1: what a
    thread of ``advance_threads`` moves (a plate's grains may be another's),
    a block of LANES at once where it holds no plate grain."""
    first = np.int64(lo)
    while first + LANES <= np.int64(hi):
        plate = 0
        for i in range(first, first + LANES):
            plate += body[i] != 0
        if plate == 0:
            pack_grains(first, first + LANES, pa, packed)
        else:
            for i in range(U(first), U(first + LANES)):
                if body[i] == 0:
                    _pack_grain(pa, i, packed)
        first += LANES
    for i in range(U(first), U(hi)):
        if body[i] == 0:
            _pack_grain(pa, i, packed)


@jit
def pack_plate_grains(c, powner, pa, pidx, pptr, packed):
    """``pack_grains`` for the grains of the plates p with powner[p] == c."""
    for p in range(2):
        if powner[p] != c:
            continue
        for k in range(pptr[p], pptr[p + 1]):
            _pack_grain(pa, U(pidx[k]), packed)


@jit
def pair_forces(lo, hi, pa, start, nbr, cdt, ct0, cfn, cst, fx, fy, tq,
                Lx, k_n, k_t, gamma_n, mu, clamp, h, t_eval, maxov, scratch):
    """Contact forces of the pairs in rows lo..hi-1, added into fx, fy, tq.

    Updates the history (delta_t, start time, last F_n, state) of each pair;
    h is the history time increment (dt, or 0 for an evaluation that does not
    advance it).  scratch: ``pair_scratch`` of the pair list (rows lo..hi-1
    use only its columns start[lo]..start[hi]-1), its packed block packed
    from ``pa`` as it is now.  Returns the number of overlaps above maxov * (R_i + R_j).

    In passes, each a simple loop the processor can overlap: pick the
    touching pairs out of the listed ones without a data-dependent branch
    (a loop branching on "touching?" mispredicts on about every other pair),
    keeping the rows, the separation and the summed radii it computed for
    each; gather the rest of what the law needs of each touching pair into
    contiguous rows; apply the contact law to those rows (a loop without
    indirection, which the compiler vectorises); add the forces to the
    grains; store the history of every listed pair (the touching ones', and
    cleared for those that stopped touching).  With VECTOR_PASSES the sort,
    the gather and the history run in blocks of LANES pairs (``simd``).  The
    same floating-point operations in the same order as a single loop over
    the pairs, so the result is bitwise the same.
    """
    iscr, fscr, packed = scratch
    base = U(start[lo])
    nc = _sort_pairs(lo, hi, packed, start, nbr, Lx, base, iscr, fscr)
    end = base + nc
    _gather_contacts(packed, cdt, ct0, cst, t_eval, iscr[S_PAIR], iscr[S_I], iscr[S_J], fscr,
                     base, end)
    nbad = _contact_law(fscr, base, end, k_n, k_t, gamma_n, mu, clamp, h, maxov)
    _scatter_contacts(pa, fx, fy, tq, iscr[S_I], iscr[S_J], fscr, base, end, U(lo))
    _store_history(lo, hi, start, iscr, fscr, cdt, cfn, cst, base, end)
    return nbad


@jit
def _sort_pairs(lo, hi, packed, start, nbr, Lx, base, scratch, fscr):
    """The touching pairs among the listed pairs of rows lo..hi-1, into
    scratch[S_PAIR] from column base on; returns their number.  A touching
    pair's rows go into the same column of scratch's S_I and S_J rows, its
    separation and summed radii into fscr's C_DX, C_DY, C_RSUM rows, for the
    contact law (the gather would otherwise read the positions and radii
    again).  One flat loop over the pairs (rows from scratch[S_OWNER]): a loop
    over rows with an inner loop of 2-3 pairs mispredicts the inner loop's exit
    at every row.  With VECTOR_PASSES, blocks of LANES pairs from start[lo]
    (``simd.sort_block``, bitwise the same), their masks into scratch[S_MASK]
    from column base on, and this loop for the rest.  packed:
    ``pair_scratch``'s block of the grains."""
    ck = scratch[S_PAIR]
    owner = scratch[S_OWNER]
    ci = scratch[S_I]
    cj = scratch[S_J]
    masks = scratch[S_MASK]
    dx_ = fscr[C_DX]
    dy_ = fscr[C_DY]
    rsum_ = fscr[C_RSUM]
    first = np.int64(start[lo])
    end = np.int64(start[hi])
    nc_block = np.int64(base)
    if VECTOR_PASSES:
        b = np.int64(base)
        while first + LANES <= end:
            found = sort_block(packed, owner, nbr, first, ck, ci, cj, dx_, dy_, rsum_, nc_block, Lx)
            masks[b] = found & 255
            nc_block += found >> 8
            b += 1
            first += LANES
    nc = U(nc_block)
    for k in range(U(first), U(end)):
        i = U(owner[k])
        j = U(nbr[k])
        dx = minimum_image(packed[i, PK_X] - packed[j, PK_X], Lx)
        dy = packed[i, PK_Y] - packed[j, PK_Y]
        rsum = packed[i, PK_R] + packed[j, PK_R]
        touching = U(not dx * dx + dy * dy >= rsum * rsum)
        # branch-free: write the slot, advance when the pair touches
        ck[nc] = k
        ci[nc] = i
        cj[nc] = j
        dx_[nc] = dx
        dy_[nc] = dy
        rsum_[nc] = rsum
        nc += touching
    return nc - base


@jit
def _store_history(lo, hi, start, scratch, fscr, cdt, cfn, cst, base, end):
    """After the contact law, the history of the listed pairs of rows lo..hi-1:
    a touching pair (scratch[S_PAIR][base:end], in list order) takes its
    delta_t, F_n and state (2 sliding, 1 stuck) from fscr's columns; a pair
    that touched at the last evaluation and touches no more is cleared.  With
    VECTOR_PASSES the blocks ``_sort_pairs`` made (``simd.history_block``,
    their masks in scratch[S_MASK]), then pair by pair."""
    ck = scratch[S_PAIR]
    d_ = fscr[C_D]
    fn_ = fscr[C_FN]
    slide_ = fscr[C_SLIDE]
    first = np.int64(start[lo])
    c = np.int64(base)
    if VECTOR_PASSES:
        masks = scratch[S_MASK]
        b = np.int64(base)
        while first + LANES <= np.int64(start[hi]):
            mask = np.int64(masks[b])
            history_block(mask, c, d_, fn_, slide_, cdt, cfn, cst, first)
            c += _POPCOUNT8[mask]
            b += 1
            first += LANES
    cu = U(c)
    for k in range(U(first), U(start[hi])):
        if cu < end and ck[cu] == k:
            cdt[k] = d_[cu]
            cfn[k] = fn_[cu]
            cst[k] = 2 if slide_[cu] != 0.0 else 1
            cu += U(1)
        elif cst[k] != 0:
            cst[k] = 0
            cdt[k] = 0.0
            cfn[k] = 0.0


@jit
def _gather_contacts(packed, cdt, ct0, cst, t_eval, ck, ci, cj, fscr, lo, hi):
    """What the contact law reads of the touching pairs ck[lo:hi] (rows ci, cj
    in the same columns) besides their separation, into the C_SINV..C_D0 rows
    of fscr; a pair that starts touching gets its start time t_eval and
    delta_t = 0.  The grains' part from ``packed`` (``pair_scratch``), with
    VECTOR_PASSES in blocks of LANES (``simd.gather_block``, bitwise the same);
    the history's in a loop of its own."""
    sinv_ = fscr[C_SINV]
    dvx_ = fscr[C_DVX]
    dvy_ = fscr[C_DVY]
    rwi_ = fscr[C_RWI]
    rwj_ = fscr[C_RWJ]
    first = np.int64(lo)
    if VECTOR_PASSES:
        while first + LANES <= np.int64(hi):
            gather_block(packed, ci, cj, first, sinv_, dvx_, dvy_, rwi_, rwj_)
            first += LANES
    for c in range(U(first), hi):
        i = U(ci[c])
        j = U(cj[c])
        sinv_[c] = packed[i, PK_INVM] + packed[j, PK_INVM]
        dvx_[c] = packed[i, PK_VX] - packed[j, PK_VX]
        dvy_[c] = packed[i, PK_VY] - packed[j, PK_VY]
        rwi_[c] = packed[i, PK_RW]
        rwj_[c] = packed[j, PK_RW]
    d0_ = fscr[C_D0]
    for c in range(lo, hi):
        k = U(ck[c])
        state = cst[k]
        if state == 0:
            ct0[k] = t_eval
        d0_[c] = cdt[k] if state != 0 else 0.0


@jit
def _contact_law(fscr, lo, hi, k_n, k_t, gamma_n, mu, clamp, h, maxov):
    """The contact law on columns lo..hi-1 of fscr (see C_DX..C_SLIDE);
    returns the number of overlaps above maxov * (R_i + R_j)."""
    dx_ = fscr[C_DX]
    dy_ = fscr[C_DY]
    rsum_ = fscr[C_RSUM]
    sinv_ = fscr[C_SINV]
    dvx_ = fscr[C_DVX]
    dvy_ = fscr[C_DVY]
    rwi_ = fscr[C_RWI]
    rwj_ = fscr[C_RWJ]
    d0_ = fscr[C_D0]
    fx_ = fscr[C_FX]
    fy_ = fscr[C_FY]
    ft_ = fscr[C_FT]
    d_ = fscr[C_D]
    fn_ = fscr[C_FN]
    slide_ = fscr[C_SLIDE]
    nbad = 0
    for c in range(lo, hi):
        dx = dx_[c]
        dy = dy_[c]
        rsum = rsum_[c]
        r = math.sqrt(dx * dx + dy * dy)
        # one division for both 1/r and m_e = 1/(1/m_i + 1/m_j)
        sinv = sinv_[c]
        q = 1.0 / (r * sinv)
        nx = dx * (q * sinv)
        ny = dy * (q * sinv)
        delta = rsum - r
        nbad += 1 if delta > maxov * rsum else 0
        dvx = dvx_[c]
        dvy = dvy_[c]
        vn = dvx * nx + dvy * ny
        vt = dvx * ny - dvy * nx + rwi_[c] + rwj_[c]
        fn = normal_force(delta, vn, q * r, k_n, gamma_n, clamp)
        d, ft, sliding = tangential_force(d0_[c], vt, h, k_t, mu, fn)
        fx_[c] = fn * nx + ft * ny
        fy_[c] = fn * ny - ft * nx
        ft_[c] = ft
        d_[c] = d
        fn_[c] = fn
        slide_[c] = 1.0 if sliding else 0.0
    return nbad


@jit
def _scatter_contacts(pa, fx, fy, tq, ci, cj, fscr, lo, hi, first_row):
    """Add the forces of the touching pairs in columns lo..hi-1 (rows ci, cj in
    the same columns) to the grains (fx, fy, tq), in list order.

    A row's contributions accumulate in registers and are added to its total
    when the next row starts, without a branch (adding 0.0 otherwise, which
    changes no float: no total here can be -0.0)."""
    rad = pa[RAD]
    fx_ = fscr[C_FX]
    fy_ = fscr[C_FY]
    ft_ = fscr[C_FT]
    cur = first_row
    fxi = 0.0
    fyi = 0.0
    tqi = 0.0
    for c in range(lo, hi):
        i = U(ci[c])
        j = U(cj[c])
        new_row = i != cur
        fx[cur] += fxi if new_row else 0.0
        fy[cur] += fyi if new_row else 0.0
        tq[cur] += tqi if new_row else 0.0
        fxi = 0.0 if new_row else fxi
        fyi = 0.0 if new_row else fyi
        tqi = 0.0 if new_row else tqi
        cur = i
        fxk = fx_[c]
        fyk = fy_[c]
        ft = ft_[c]
        fxi += fxk
        fyi += fyk
        tqi += rad[i] * ft
        fx[j] -= fxk
        fy[j] -= fyk
        tq[j] += rad[j] * ft
    if hi > lo:  # first_row may be N (a slab of no rows)
        fx[cur] += fxi
        fy[cur] += fyi
        tq[cur] += tqi


@jit
def _disp2(x, y, xr, yr, i, Lx):
    """Squared displacement of particle i since the last build (minimum image in x)."""
    dx = minimum_image(x[i] - xr[i], Lx)
    dy = y[i] - yr[i]
    return dx * dx + dy * dy


#: rows the Verlet pass writes, kept for the plate grains (see ``_verlet_pass``)
VERLET_ROWS = (X0, Y0, T0, X1, Y1, T1, FX, FY, TQ)


@jit
def plate_keep(pidx):
    """Scratch of the Verlet pass: room for the rows it writes (VERLET_ROWS)
    of every plate grain (float64 (9, plate grains))."""
    return np.empty((len(VERLET_ROWS), pidx.shape[0]))


@jit
def drift_verlet(lo, hi, pa, body, pidx, keep, dt, g, Lx, hskin2):
    """First Verlet half: v += dt/2 a, x += dt v for free grains lo..hi-1; zeroes
    their forces.  Returns (a grain moved more than the half skin since the
    build, i.e. d^2 > hskin2; a grain went non-finite).  pidx: the plate
    grains; keep: ``plate_keep(pidx)``."""
    return _verlet_pass(lo, hi, pa, body, pidx, keep, dt, g, Lx, hskin2, False)


@jit
def kick_drift_verlet(lo, hi, pa, body, pidx, keep, dt, g, Lx, hskin2):
    """The second Verlet half of one step fused with the first half of the
    next, for free grains lo..hi-1: the same operations as ``kick_verlet``
    then ``drift_verlet`` (bitwise), in one pass over memory."""
    return _verlet_pass(lo, hi, pa, body, pidx, keep, dt, g, Lx, hskin2, True)


@jit
def _verlet_pass(lo, hi, pa, body, pidx, keep, dt, g, Lx, hskin2, finish_previous):
    """Every grain of lo..hi-1 moved, then the plate grains' rows put back:
    a loop without a branch or a conditional store, which the compiler
    vectorises (a loop that skips the plate grains, or stores under their
    mask, is several times slower: docs/benchmark.md, eleventh round)."""
    _plate_rows(lo, hi, pa, pidx, keep, False)
    hdt = 0.5 * dt
    x = pa[X0]
    y = pa[Y0]
    th = pa[T0]
    vx = pa[X1]
    vy = pa[Y1]
    w = pa[T1]
    fx = pa[FX]
    fy = pa[FY]
    tq = pa[TQ]
    invm = pa[INVM]
    invi = pa[INVI]
    xr = pa[XREF]
    yr = pa[YREF]
    moved = U(0)
    bad = U(0)
    for i in range(U(lo), U(hi)):
        im = invm[i]
        ax = hdt * fx[i] * im
        ay = hdt * (fy[i] * im - g)
        aw = hdt * tq[i] * invi[i]
        vxi = vx[i]
        vyi = vy[i]
        wi = w[i]
        if finish_previous:
            vxi += ax
            vyi += ay
            wi += aw
        vxi += ax
        vyi += ay
        wi += aw
        fx[i] = 0.0
        fy[i] = 0.0
        tq[i] = 0.0
        vx[i] = vxi
        vy[i] = vyi
        w[i] = wi
        xi = wrap(x[i] + dt * vxi, Lx)
        yi = y[i] + dt * vyi
        x[i] = xi
        y[i] = yi
        th[i] += dt * wi
        dx = minimum_image(xi - xr[i], Lx)
        dy = yi - yr[i]
        d2 = dx * dx + dy * dy
        free = U(body[i] == 0)
        moved += free & U(d2 > hskin2)
        bad += free & U(not d2 < 1e300)
    _plate_rows(lo, hi, pa, pidx, keep, True)
    return moved != 0, bad != 0


@jit
def _plate_rows(lo, hi, pa, pidx, keep, restore):
    """Copy the VERLET_ROWS of the plate grains in lo..hi-1 into keep's
    columns (or back, restore)."""
    for k in range(pidx.shape[0]):
        i = pidx[k]
        if not lo <= i < hi:
            continue
        for r in range(len(VERLET_ROWS)):
            if restore:
                pa[VERLET_ROWS[r], i] = keep[r, k]
            else:
                keep[r, k] = pa[VERLET_ROWS[r], i]


@jit
def kick_verlet(lo, hi, pa, pidx, keep, dt, g):
    """Second Verlet half: v += dt/2 a for free grains lo..hi-1 (every grain,
    then the plate grains' rows put back, as in ``_verlet_pass``)."""
    _plate_rows(lo, hi, pa, pidx, keep, False)
    hdt = 0.5 * dt
    vx = pa[X1]
    vy = pa[Y1]
    w = pa[T1]
    fx = pa[FX]
    fy = pa[FY]
    tq = pa[TQ]
    invm = pa[INVM]
    invi = pa[INVI]
    for i in range(U(lo), U(hi)):
        im = invm[i]
        vx[i] += hdt * fx[i] * im
        vy[i] += hdt * (fy[i] * im - g)
        w[i] += hdt * tq[i] * invi[i]
    _plate_rows(lo, hi, pa, pidx, keep, True)


@jit
def _gear_coefficients(dt):
    """g_k = c_k k!/2 dt^(2-k): corrections of the unscaled derivatives per unit
    acceleration error."""
    g = np.empty(6)
    fact = (1.0, 1.0, 2.0, 6.0, 24.0, 120.0)
    for k in range(6):
        g[k] = GEAR_C[k] * fact[k] / 2.0 * dt ** (2 - k)
    return g


@jit
def _gear_rows(lo, hi, body, f, inv, shift, r0, r1, r2, r3, r4, r5, correct, predict, gc, dt):
    """Corrector (acceleration f inv - shift) and/or Taylor predictor of one
    degree of freedom for free grains lo..hi-1; r0..r5 are its derivative rows."""
    c2 = dt * dt / 2.0
    c3 = c2 * dt / 3.0
    c4 = c3 * dt / 4.0
    c5 = c4 * dt / 5.0
    g0, g1, g3, g4, g5 = gc[0], gc[1], gc[3], gc[4], gc[5]
    for i in range(U(lo), U(hi)):
        if body[i] != 0:
            continue
        a0 = r0[i]
        a1 = r1[i]
        a2 = r2[i]
        a3 = r3[i]
        a4 = r4[i]
        a5 = r5[i]
        if correct:
            acc = f[i] * inv[i] - shift
            da = acc - a2
            a0 += g0 * da
            a1 += g1 * da
            a2 = acc
            a3 += g3 * da
            a4 += g4 * da
            a5 += g5 * da
        if predict:
            a0 = a0 + (dt * a1 + c2 * a2 + c3 * a3 + c4 * a4 + c5 * a5)
            a1 = a1 + dt * a2 + c2 * a3 + c3 * a4 + c4 * a5
            a2 = a2 + dt * a3 + c2 * a4 + c3 * a5
            a3 = a3 + dt * a4 + c2 * a5
            a4 = a4 + dt * a5
        r0[i] = a0
        r1[i] = a1
        r2[i] = a2
        r3[i] = a3
        r4[i] = a4
        r5[i] = a5


@jit
def _gear_pass(lo, hi, pa, body, gc, g, dt, Lx, correct, predict):
    fx = pa[FX]
    fy = pa[FY]
    tq = pa[TQ]
    invm = pa[INVM]
    _gear_rows(lo, hi, body, fx, invm, 0.0, pa[X0], pa[X0 + 1], pa[X0 + 2], pa[X0 + 3],
               pa[X0 + 4], pa[X0 + 5], correct, predict, gc, dt)
    _gear_rows(lo, hi, body, fy, invm, g, pa[Y0], pa[Y0 + 1], pa[Y0 + 2], pa[Y0 + 3],
               pa[Y0 + 4], pa[Y0 + 5], correct, predict, gc, dt)
    _gear_rows(lo, hi, body, tq, pa[INVI], 0.0, pa[T0], pa[T0 + 1], pa[T0 + 2], pa[T0 + 3],
               pa[T0 + 4], pa[T0 + 5], correct, predict, gc, dt)
    d2max = 0.0
    d2sum = 0.0
    if predict:
        x0 = pa[X0]
        y0 = pa[Y0]
        xr = pa[XREF]
        yr = pa[YREF]
        for i in range(U(lo), U(hi)):
            if body[i] != 0:
                continue
            x0[i] = wrap(x0[i], Lx)
            fx[i] = 0.0
            fy[i] = 0.0
            tq[i] = 0.0
            d2 = _disp2(x0, y0, xr, yr, i, Lx)
            d2sum += d2
            d2max = max(d2max, d2)
    return d2max, not d2sum < 1e300


@jit
def predict_gear(lo, hi, pa, body, dt, Lx):
    """Gear predictor (Taylor series of the derivatives) for free grains
    lo..hi-1; zeroes their forces.  Returns (largest squared displacement, bad)."""
    return _gear_pass(lo, hi, pa, body, _gear_coefficients(dt), 0.0, dt, Lx, False, True)


@jit
def correct_gear(lo, hi, pa, body, gc, g):
    """Gear corrector for free grains lo..hi-1 with the new accelerations
    (F/m - g along y, torque/I)."""
    _gear_pass(lo, hi, pa, body, gc, g, 1.0, 1.0, True, False)


@jit
def correct_predict_gear(lo, hi, pa, body, gc, g, dt, Lx):
    """Gear corrector of one step fused with the predictor of the next, for
    free grains lo..hi-1: the same operations as ``correct_gear`` then
    ``predict_gear`` (bitwise), in one pass.  Returns what predict_gear returns."""
    return _gear_pass(lo, hi, pa, body, gc, g, dt, Lx, True, True)


@jit
def _plate_integrated(pmode, p, a):
    m = pmode[p, a]
    if a == 0:
        return m == X_FREE or m == X_FORCE
    return m == Y_LOAD


@jit
def plate_drift(p, pa, pq, pinvm, pmode, pext, pf, pidx, pptr, integ, dt, Lx):
    """Advance plate p to the force evaluation point (Verlet: half kick and
    drift; Gear: predictor) and place its grains.  Returns (largest squared
    displacement of its grains since the build, bad)."""
    d2max = 0.0
    bad = False
    if pptr[p + 1] == pptr[p]:
        return d2max, bad
    hdt = 0.5 * dt
    c2 = dt * dt / 2.0
    c3 = c2 * dt / 3.0
    c4 = c3 * dt / 4.0
    c5 = c4 * dt / 5.0
    for a in range(2):
        q = pq[p, a]
        if _plate_integrated(pmode, p, a):
            if integ == GEAR:
                q[0] += dt * q[1] + c2 * q[2] + c3 * q[3] + c4 * q[4] + c5 * q[5]
                q[1] = q[1] + dt * q[2] + c2 * q[3] + c3 * q[4] + c4 * q[5]
                q[2] = q[2] + dt * q[3] + c2 * q[4] + c3 * q[5]
                q[3] = q[3] + dt * q[4] + c2 * q[5]
                q[4] = q[4] + dt * q[5]
            else:
                q[1] += hdt * (pf[p, a] + pext[p, a]) * pinvm[p]
                q[0] += dt * q[1]
        elif a == 0 and pmode[p, 0] == X_VELOCITY:
            q[0] += dt * q[1]
    px = pq[p, 0, 0]
    py = pq[p, 1, 0]
    vx = pq[p, 0, 1]
    vy = pq[p, 1, 1]
    for k in range(pptr[p], pptr[p + 1]):
        i = pidx[k]
        xi = px + pa[OFFX, i]
        pa[X0, i] = xi - Lx * math.floor(xi / Lx)
        pa[Y0, i] = py + pa[OFFY, i]
        pa[X1, i] = vx
        pa[Y1, i] = vy
        pa[T1, i] = 0.0
        pa[FX, i] = 0.0
        pa[FY, i] = 0.0
        pa[TQ, i] = 0.0
        d2 = _disp2(pa[X0], pa[Y0], pa[XREF], pa[YREF], i, Lx)
        if d2 > d2max:
            d2max = d2
        if not d2 < 1e300:
            bad = True
    return d2max, bad


@jit
def plate_finish(p, pa, pq, pinvm, pmode, pext, pf, pimp, pidx, pptr, integ, dt, gc):
    """Sum the contact forces on plate p into pf[p] and finish its step
    (Verlet: second half kick; Gear: corrector); sets its grains' velocity.

    Also accumulates the step's mean contact force by the trapezoidal rule,
    pimp[p, a] += (F_old + F_new) / 2; the step loops count the steps in
    pnimp[0], so pimp / pnimp is the mean force since the last reset, exact
    for a force linear in time (and, with Verlet, exactly the impulse the
    plate received divided by the time span)."""
    if pptr[p + 1] == pptr[p]:
        return
    hdt = 0.5 * dt
    sx = 0.0
    sy = 0.0
    for k in range(pptr[p], pptr[p + 1]):
        i = pidx[k]
        sx += pa[FX, i]
        sy += pa[FY, i]
    pimp[p, 0] += 0.5 * (pf[p, 0] + sx)
    pimp[p, 1] += 0.5 * (pf[p, 1] + sy)
    pf[p, 0] = sx
    pf[p, 1] = sy
    for a in range(2):
        if not _plate_integrated(pmode, p, a):
            continue
        q = pq[p, a]
        acc = (pf[p, a] + pext[p, a]) * pinvm[p]
        if integ == GEAR:
            da = acc - q[2]
            q[0] += gc[0] * da
            q[1] += gc[1] * da
            q[2] = acc
            q[3] += gc[3] * da
            q[4] += gc[4] * da
            q[5] += gc[5] * da
        else:
            q[1] += hdt * acc
    for k in range(pptr[p], pptr[p + 1]):
        i = pidx[k]
        pa[X1, i] = pq[p, 0, 1]
        pa[Y1, i] = pq[p, 1, 1]


@jit
def _move_plates(c, powner, pa, pq, pinvm, pmode, pext, pf, pimp, pidx, pptr, integ, dt, gc, Lx,
                 hskin2, finish, begin):
    """For the plates p with powner[p] == c: finish the step (finish) and/or
    begin the next (begin).  Returns (a grain of theirs moved more than the
    half skin since the build, bad)."""
    d2max = 0.0
    bad = False
    for p in range(2):
        if powner[p] != c:
            continue
        if finish:
            plate_finish(p, pa, pq, pinvm, pmode, pext, pf, pimp, pidx, pptr, integ, dt, gc)
        if begin:
            d2, badp = plate_drift(p, pa, pq, pinvm, pmode, pext, pf, pidx, pptr, integ, dt, Lx)
            d2max = max(d2max, d2)
            bad = bad or badp
    return d2max > hskin2, bad


@jit
def _move_grains(lo, hi, pa, body, pidx, keep, integ, gc, g, dt, Lx, hskin2, finish, begin):
    """For the free grains lo..hi-1: finish the step (finish) and/or begin the
    next (begin), in one pass.  Returns (a grain moved more than the half skin
    since the build, a grain went non-finite); (False, False) when only
    finishing.  pidx, keep: the plate grains and ``plate_keep(pidx)``."""
    if integ == GEAR:
        if not begin:
            correct_gear(lo, hi, pa, body, gc, g)
            return False, False
        if finish:
            d2, bad = correct_predict_gear(lo, hi, pa, body, gc, g, dt, Lx)
        else:
            d2, bad = predict_gear(lo, hi, pa, body, dt, Lx)
        return d2 > hskin2, bad
    if not begin:
        kick_verlet(lo, hi, pa, pidx, keep, dt, g)
        return False, False
    if finish:
        return kick_drift_verlet(lo, hi, pa, body, pidx, keep, dt, g, Lx, hskin2)
    return drift_verlet(lo, hi, pa, body, pidx, keep, dt, g, Lx, hskin2)


@jit
def advance(pa, body, start, nbr, cdt, ct0, cfn, cst, pq, pinvm, pmode, pext, pf, pimp, pnimp,
            pidx, pptr, prm, iprm, clock, stepc, nsteps, mid_step):
    """Run up to nsteps steps on one thread (see module docstring).

    pa: (NROW, N) rows; body int8 (N); start/nbr: CSR half list; cdt/ct0/cfn/cst:
    per-pair history; pq (2, 2, 6) plate derivatives; pinvm (2) inverse plate
    masses; pmode (2, 2) control codes; pext (2, 2) external forces; pf (2, 2)
    contact forces on the plates; pimp (2, 2) / pnimp (1): their running sum and
    step count for the mean force (see ``plate_finish``); pidx/pptr: plate grains per plate; prm/iprm:
    parameters; clock[0]: time; stepc[0]: step.
    Returns (status, steps done, number of bad overlaps).
    """
    N = pa.shape[1]
    dt = prm[P_DT]
    g = prm[P_G]
    Lx = prm[P_LX]
    integ = iprm[I_INTEG]
    clamp = iprm[I_CLAMP] != 0
    gc = _gear_coefficients(dt)
    hskin2 = prm[P_HSKIN2]
    scratch = pair_scratch(start, pa)
    keep = plate_keep(pidx)
    both = np.zeros(2, np.int64)  # both plates on this thread (c = 0)
    done = 0
    pending = False  # the free grains' finishing half of the previous step is still to do
    while done < nsteps:
        if not mid_step:
            moved, bad = _move_grains(0, N, pa, body, pidx, keep, integ, gc, g, dt, Lx, hskin2,
                                      pending, True)
            pending = False
            movedp, badp = _move_plates(0, both, pa, pq, pinvm, pmode, pext, pf, pimp, pidx, pptr,
                                        integ, dt, gc, Lx, hskin2, False, True)
            status = _step_status(moved or movedp, bad or badp)
            if status != OK:
                return status, done, 0
            pack_grains(0, N, pa, scratch[2])
        mid_step = False
        t_eval = clock[0] + dt
        nbad = pair_forces(0, N, pa, start, nbr, cdt, ct0, cfn, cst, pa[FX], pa[FY], pa[TQ],
                           Lx, prm[P_KN], prm[P_KT], prm[P_GN], prm[P_MU], clamp, dt,
                           t_eval, prm[P_MAXOV], scratch)
        if nbad > 0:
            return BLOWUP_OVERLAP, done, nbad
        if done + 1 < nsteps:
            pending = True
        else:
            _move_grains(0, N, pa, body, pidx, keep, integ, gc, g, dt, Lx, hskin2, True, False)
        _move_plates(0, both, pa, pq, pinvm, pmode, pext, pf, pimp, pidx, pptr, integ, dt, gc, Lx,
                     hskin2, True, False)
        pnimp[0] += 1
        clock[0] = t_eval
        stepc[0] += 1
        done += 1
    return OK, done, 0


@pjit
def advance_threads(pa, body, start, nbr, cdt, ct0, cfn, cst, pq, pinvm, pmode, pext, pf,
                    pimp, pnimp, pidx, pptr, prm, iprm, clock, stepc, nsteps, mid_step,
                    slabs, rows, powner):
    """``advance`` with the particle and pair loops split over T threads, in
    one parallel region a call: thread c runs ``_thread_steps``.

    slabs (2T+1): row ranges of the pair list, 2T slabs such that the grains
    the pairs of slab s touch lie below those of slab s + 2
    (``neighbors.slab_bounds``).  Thread c computes slab 2c in the first
    phase of a step and slab 2c+1 in the second, the threads meeting at a
    barrier (``spin.barrier``) after each phase, so no two threads ever add to
    the same grain: no force buffers, and the order of the additions is fixed
    (deterministic).  rows (T+1), powner (2): the grains and the plates thread
    c moves (``neighbors.thread_rows``; a plate of powner -1 is moved by
    thread 0 between the step's second barrier and a third); no other
    thread's second slab touches them, so thread c finishes their step and
    begins the next right after its slab 2c+1, while the others still compute
    theirs.  Returns what ``advance`` returns, or (NOT_CONCURRENT, 0, 0),
    nothing done, when the threads did not run at once.
    """
    T = (slabs.shape[0] - 1) // 2
    iscr, fscr, packed = pair_scratch(start, pa)  # each slab uses its own rows' columns
    keep = plate_keep(pidx)  # each thread uses its own grains' columns
    movedc, badc, nbadc, platec, out = _thread_results(T)
    words = new_words()
    args = (T, words, pa, body, start, nbr, cdt, ct0, cfn, cst, pq, pinvm, pmode, pext, pf, pimp,
            pnimp, pidx, pptr, prm, iprm, clock, stepc, nsteps, mid_step, slabs, rows, powner,
            iscr, fscr, packed, keep, movedc, badc, nbadc, platec)
    if INTERPRETED:
        python_threads(T, _thread_steps, out, words, args)
    else:
        for c in prange(T):
            out[c, 0], out[c, 1], out[c, 2] = _thread_steps(c, *args)
    return out[0, 0], out[0, 1], out[0, 2]


@jit
def _thread_results(T):
    """Zeroed arrays of what the T threads of ``advance_threads`` tell each
    other about a step: per thread, moved past the half skin, went bad; per
    slab, bad overlaps; moved, bad of the plates no thread owns; and of what
    each returns (T, 3).  The first three by the step's parity, since a thread
    may start a step while another still reads the last one's.  (A serial
    function: in a parallel one, each np.zeros is a parallel region.)"""
    movedc = np.zeros((2, T), np.bool_)
    badc = np.zeros((2, T), np.bool_)
    nbadc = np.zeros((2, 2 * T), np.int64)
    platec = np.zeros((2, 2), np.bool_)
    out = np.zeros((T, 3), np.int64)
    return movedc, badc, nbadc, platec, out


@jit
def _thread_steps(c, T, words, pa, body, start, nbr, cdt, ct0, cfn, cst, pq, pinvm, pmode, pext,
                  pf, pimp, pnimp, pidx, pptr, prm, iprm, clock, stepc, nsteps, mid_step, slabs,
                  rows, powner, iscr, fscr, packed, keep, movedc, badc, nbadc, platec):
    """Thread c's part of ``advance_threads``: its slabs and moves of every
    step, and the serial part (the plates no thread owns, the step counters,
    clock[0] and stepc[0] at the end) on thread 0.  Every thread reads the
    same per-thread results after a step's barriers and so returns at the
    same step with the same (status, steps done, bad overlaps).  iscr, fscr,
    packed: ``pair_scratch``."""
    scratch = (iscr, fscr, packed)
    dt = prm[P_DT]
    g = prm[P_G]
    Lx = prm[P_LX]
    integ = iprm[I_INTEG]
    clamp = iprm[I_CLAMP] != 0
    gc = _gear_coefficients(dt)
    hskin2 = prm[P_HSKIN2]
    between = powner[0] == -1 or powner[1] == -1
    if not arrive(words, T, START_PATIENCE):
        return NOT_CONCURRENT, 0, 0
    gen = 0
    if not mid_step:
        movedc[0, c], badc[0, c] = _move_thread(c, rows, powner, pa, body, pq, pinvm, pmode, pext,
                                                pf, pimp, pidx, pptr, keep, integ, gc, g, dt, Lx,
                                                hskin2, False, True, scratch[2])
        gen = barrier(words, T, gen)
        if between:
            if c == 0:
                platec[0, 0], platec[0, 1] = _move_plates(-1, powner, pa, pq, pinvm, pmode, pext,
                                                          pf, pimp, pidx, pptr, integ, dt, gc, Lx,
                                                          hskin2, False, True)
                pack_plate_grains(-1, powner, pa, pidx, pptr, scratch[2])
            gen = barrier(words, T, gen)
        status = _moved_status(movedc[0], badc[0], platec[0, 0], platec[0, 1])
        if status != OK:
            return status, 0, 0
    clk = clock[0]
    done = 0
    while done < nsteps:
        par = done % 2
        t_eval = clk + dt
        begin = done + 1 < nsteps
        for phase in range(2):
            s = 2 * c + phase
            nbadc[par, s] = pair_forces(slabs[s], slabs[s + 1], pa, start, nbr, cdt, ct0, cfn,
                                        cst, pa[FX], pa[FY], pa[TQ], Lx, prm[P_KN], prm[P_KT],
                                        prm[P_GN], prm[P_MU], clamp, dt, t_eval, prm[P_MAXOV],
                                        scratch)
            if phase == 1:
                movedc[par, c], badc[par, c] = _move_thread(c, rows, powner, pa, body, pq, pinvm,
                                                            pmode, pext, pf, pimp, pidx, pptr,
                                                            keep, integ, gc, g, dt, Lx, hskin2,
                                                            True, begin, scratch[2])
            gen = barrier(words, T, gen)
        if between:
            if c == 0:
                platec[par, 0], platec[par, 1] = _move_plates(-1, powner, pa, pq, pinvm, pmode,
                                                              pext, pf, pimp, pidx, pptr, integ,
                                                              dt, gc, Lx, hskin2, True, begin)
                if begin:
                    pack_plate_grains(-1, powner, pa, pidx, pptr, scratch[2])
            gen = barrier(words, T, gen)
        nbad = _total(nbadc[par])
        if nbad > 0:
            _count_steps(c, clock, stepc, clk, done)
            return BLOWUP_OVERLAP, done, nbad
        if c == 0:
            pnimp[0] += 1
        clk = t_eval
        done += 1
        if begin:
            status = _moved_status(movedc[par], badc[par], platec[par, 0], platec[par, 1])
            if status != OK:
                _count_steps(c, clock, stepc, clk, done)
                return status, done, 0
    _count_steps(c, clock, stepc, clk, done)
    return OK, done, 0


@jit
def _count_steps(c, clock, stepc, clk, done):
    """Thread 0 records the time clk and the steps done of a threaded call."""
    if c == 0:
        clock[0] = clk
        stepc[0] += done


@jit
def _step_status(moved, bad):
    """What the positions of a new step allow: BLOWUP_NAN where a grain went
    bad (non-finite), else REBUILD where one moved more than the half skin
    since the build (moved), else OK."""
    if bad:
        return BLOWUP_NAN
    if moved:
        return REBUILD
    return OK


# The reductions over the threads' results are loops of their own: every
# thread runs them on the same results after a step's barriers (so all return
# at the same step), and an array's .max() or .sum() in a parallel function
# would be a parallel region of its own.

@jit
def _moved_status(movedc, badc, movedp, badp):
    """``_step_status`` of the threaded loop: movedc/badc per thread,
    movedp/badp of the plates no thread owns (moved by thread 0 after the
    step's phases)."""
    bad = badp
    moved = movedp
    for c in range(movedc.shape[0]):
        bad = bad or badc[c]
        moved = moved or movedc[c]
    return _step_status(moved, bad)


@jit
def _total(a):
    """Sum of an integer array, serially (see above)."""
    n = 0
    for k in range(a.shape[0]):
        n += a[k]
    return n


@jit
def _move_thread(c, rows, powner, pa, body, pq, pinvm, pmode, pext, pf, pimp, pidx, pptr, keep,
                 integ, gc, g, dt, Lx, hskin2, finish, begin, packed):
    """Thread c's part of ``advance_threads``' integration: its free grains
    rows[c]..rows[c+1]-1 and its plates, their rows of ``packed`` packed again
    when a step begins (the grains of the plates no thread owns are packed
    by thread 0 after the step's phases).  Returns (a grain moved more than
    the half skin since the build, bad)."""
    moved, bad = _move_grains(rows[c], rows[c + 1], pa, body, pidx, keep, integ, gc, g, dt, Lx,
                              hskin2, finish, begin)
    movedp, badp = _move_plates(c, powner, pa, pq, pinvm, pmode, pext, pf, pimp, pidx, pptr,
                                integ, dt, gc, Lx, hskin2, finish, begin)
    if begin:
        pack_free_grains(rows[c], rows[c + 1], pa, body, packed)
        pack_plate_grains(c, powner, pa, pidx, pptr, packed)
    return moved or movedp, bad or badp


@jit
def evaluate_forces(pa, start, nbr, cdt, ct0, cfn, cst, prm, iprm, t_eval):
    """Contact forces at the current state without advancing the tangential
    history (initial forces of a run); fills the FX, FY, TQ rows."""
    N = pa.shape[1]
    for i in range(N):
        pa[FX, i] = 0.0
        pa[FY, i] = 0.0
        pa[TQ, i] = 0.0
    return pair_forces(0, N, pa, start, nbr, cdt, ct0, cfn, cst, pa[FX], pa[FY], pa[TQ],
                       prm[P_LX], prm[P_KN], prm[P_KT], prm[P_GN], prm[P_MU],
                       iprm[I_CLAMP] != 0, 0.0, t_eval, prm[P_MAXOV],
                       pair_scratch(start, pa))


@jit
def contact_counts(start, nbr, cst, pid):
    """Touching contacts per grain (int64, N, original order) from the pair
    states cst of the half list start/nbr; pid: original index of each row."""
    n = start.shape[0] - 1
    out = np.zeros(n, np.int64)
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            if cst[k] != 0:
                out[pid[i]] += 1
                out[pid[nbr[k]]] += 1
    return out
