"""Per-frame, per-bin moments: the linear sums every coarse-grained field is built from.

For each frame and bin b (area A_b = Lx h), with w_ib the area fraction of grain i
in bin b (:func:`grainflow.reduce.geometry.area_fractions`), the moments are

    N   = sum_i w_ib                         (grains, area-weighted)
    V   = sum_i w_ib V_i                     (grain area, V_i = pi R_i^2)
    M   = sum_i w_ib m_i                     (mass)
    P_a = sum_i w_ib m_i v_ia                (momentum, a = x, y)
    K_ab= sum_i w_ib m_i v_ia v_ib           (ab = xx, xy, yy; symmetric)
    C   = sum_i w_ib z_i,   Cs = sum_i w_ib z^s_i   (contact ends, all / solid)
    S_ab, Fl_ab = sum over solid / fluid contacts c = (i, j) of
                  (w_ib + w_jb) / 2 * l_a f_b        (ab = xx, xy, yx, yy)

with the branch vector l = r_i - r_j (minimum image in x), n = l/|l|,
t = (n_y, -n_x) and the force on i from j f = fn n + ft t.  Each of the two
grains carries half of l (x) f, spread over its bins with its own area
fractions; for a contact with a plate grain the plate grain's half goes to the
bins that the plate grain covers.  Plate grains are grains here: they count in
all moments of the bins they overlap.  A repulsive contact has l (x) f with a
positive trace, so sigma = +(1/A) sum l (x) f is compression-positive.
"""

import numpy as np
import scipy.sparse as sp

from grainflow.reduce.frames import Chunk
from grainflow.reduce.geometry import area_fractions

#: names of the moment columns, in order
NAMES = ("N", "V", "M", "Px", "Py", "Kxx", "Kxy", "Kyy", "C", "Cs",
         "Sxx", "Sxy", "Syx", "Syy", "Fxx", "Fxy", "Fyx", "Fyy")
IDX = {name: k for k, name in enumerate(NAMES)}
NMOM = len(NAMES)


def contact_tensors(ri, rj, fn, ft, Lx):
    """Branch-vector (x) force tensors of contacts.

    ``ri = (xi, yi)``, ``rj = (xj, yj)``: centres of the two grains of each
    contact, arrays (n_c,) in d; ``fn, ft`` (n_c,) the normal and tangential
    force on i from j.  Returns (n_c, 4) with columns l_x f_x, l_x f_y,
    l_y f_x, l_y f_y, where l = r_i - r_j (minimum image with period ``Lx``)
    and f = fn n + ft t, n = l/|l|, t = (n_y, -n_x).
    """
    xi, yi = ri
    xj, yj = rj
    lx = xi - xj
    lx -= Lx * np.round(lx / Lx)
    ly = yi - yj
    dist = np.hypot(lx, ly)
    with np.errstate(invalid="ignore", divide="ignore"):
        nx = np.where(dist > 0, lx / dist, 0.0)
        ny = np.where(dist > 0, ly / dist, 0.0)
    fx = fn * nx + ft * ny
    fy = fn * ny - ft * nx
    return np.stack([lx * fx, lx * fy, ly * fx, ly * fy], axis=-1)


#: grain-frames handled at once by :func:`chunk_moments` (bounds its temporaries)
BATCH_GRAIN_FRAMES = 1 << 17


def chunk_moments(chunk, radius, mass, bins, span):
    """Moments of every frame of a :class:`~grainflow.reduce.frames.Chunk`.

    ``radius``, ``mass`` (N,) per atom; ``bins`` a :class:`Bins`; ``span`` bins
    per grain.  Returns (k, n_bins, 18) float64 in the order of :data:`NAMES`.
    Frames are processed in batches of about :data:`BATCH_GRAIN_FRAMES`
    grain-frames, so temporaries stay small whatever the chunk size.
    """
    k, n = chunk.y.shape
    step = max(1, BATCH_GRAIN_FRAMES // max(n, 1))
    if k <= step:
        return _batch_moments(chunk, radius, mass, bins, span)
    bounds = np.searchsorted(chunk.cframe, np.arange(0, k + step, step).clip(max=k))
    parts = []
    for b, a in enumerate(range(0, k, step)):
        c0, c1 = bounds[b], bounds[b + 1]
        sub = Chunk(chunk.start + a, chunk.x[a:a + step], chunk.y[a:a + step], chunk.vx[a:a + step],
                    chunk.vy[a:a + step], chunk.cframe[c0:c1] - a, chunk.ci[c0:c1], chunk.cj[c0:c1],
                    chunk.fn[c0:c1], chunk.ft[c0:c1], chunk.solid[c0:c1])
        parts.append(_batch_moments(sub, radius, mass, bins, span))
    return np.concatenate(parts)


def _batch_moments(chunk, radius, mass, bins, span):
    k, n = chunk.y.shape
    nb = bins.n
    idx, w = area_fractions(chunk.y, radius[None, :], bins, span)  # (k, N, span)
    rows = (np.arange(k)[:, None, None] * nb + idx).ravel()
    cols = np.broadcast_to((np.arange(k)[:, None] * n + np.arange(n))[:, :, None], idx.shape).ravel()
    W = sp.csr_matrix((w.ravel(), (rows, cols)), shape=(k * nb, k * n))

    q = np.zeros((k * n, NMOM))
    vx = chunk.vx.ravel()
    vy = chunk.vy.ravel()
    m = np.tile(mass, k)
    q[:, IDX["N"]] = 1.0
    q[:, IDX["V"]] = np.tile(np.pi * radius * radius, k)
    q[:, IDX["M"]] = m
    q[:, IDX["Px"]] = m * vx
    q[:, IDX["Py"]] = m * vy
    q[:, IDX["Kxx"]] = m * vx * vx
    q[:, IDX["Kxy"]] = m * vx * vy
    q[:, IDX["Kyy"]] = m * vy * vy

    if chunk.ci.size:
        gi = chunk.cframe * n + chunk.ci
        gj = chunk.cframe * n + chunk.cj
        xf = chunk.x.ravel()
        yf = chunk.y.ravel()
        tens = contact_tensors((xf[gi], yf[gi]), (xf[gj], yf[gj]), chunk.fn, chunk.ft, bins.Lx)
        size = k * n
        solid = chunk.solid
        ends = np.concatenate([gi, gj])
        q[:, IDX["C"]] = np.bincount(ends, minlength=size)
        q[:, IDX["Cs"]] = np.bincount(np.concatenate([gi[solid], gj[solid]]), minlength=size)
        for cls, base, mask in (("S", IDX["Sxx"], solid), ("F", IDX["Fxx"], ~solid)):
            if not np.any(mask):
                continue
            both = np.concatenate([gi[mask], gj[mask]])
            half = 0.5 * tens[mask]
            for c in range(4):
                q[:, base + c] = np.bincount(both, weights=np.tile(half[:, c], 2), minlength=size)
    return (W @ q).reshape(k, nb, NMOM)
