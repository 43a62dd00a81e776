"""Bins of a trajectory, plate surfaces and the bulk, plus the shared reading pass.

Bins start at the bottom of the lowest grain (the bottom plate's grains, which
do not move in y) and cover the highest reach of the top plate over the frames
being reduced, so every grain of those frames is binned whole.  A plate's centre line at frame t is its
``plate_y`` plus the offset between the mean y of its grains and ``plate_y`` in
the first frame; its surface is the centre line +- the mean radius of its
grains.  Without a plate (synthetic files), the extent of the grains in the
first frame stands in for it.  Bulk bins lie wholly at least ``bulk_margin``
above the highest bottom surface and below the lowest top surface of the
averaging window.
"""

import json
from dataclasses import dataclass

import numpy as np

from grainflow.io.provenance import stage_hash
from grainflow.reduce.blocking import SeriesStore
from grainflow.reduce.frames import iter_chunks
from grainflow.reduce.geometry import Bins, max_span
from grainflow.reduce.moments import NMOM, chunk_moments

#: memory for the per-window series of one file (bytes)
SERIES_BUDGET = 256 * 2**20


@dataclass
class Layout:
    """Bins and plate surfaces of one trajectory.

    ``bottom``/``top`` (F,) plate surfaces per frame (d), ``has_plate`` (bottom,
    top) flags, ``span`` bins per grain.
    """

    bins: Bins
    bottom: np.ndarray
    top: np.ndarray
    has_plate: tuple
    span: int

    def bulk(self, frames, margin):
        """Boolean mask (n_bins,) of the bulk bins over the given frame indices."""
        lo = np.max(self.bottom[frames]) + margin
        hi = np.min(self.top[frames]) - margin
        edges = self.bins.edges
        tol = 1e-9 * self.bins.h
        return (edges[:-1] >= lo - tol) & (edges[1:] <= hi + tol)


def make_layout(header, bin_height, frames=None):
    """The :class:`Layout` of a trajectory :class:`Header` for bins of ``bin_height``.

    ``frames``: the frame indices to be reduced (default all); the bins cover
    the top plate's highest reach over these frames only.
    """
    use = np.arange(header.n_frames) if frames is None else np.asarray(frames)
    nf = header.n_frames
    r, y0 = header.radius, header.y_first
    centres, radii, reach = {}, {}, {}
    for body in (1, 2):
        sel = header.body == body
        if not np.any(sel):
            continue
        if "plate_y" not in header.plates:
            raise ValueError(f"trajectory {header.path} has plate grains but no plate_y variable")
        py = header.plates["plate_y"][:, body - 1]
        centres[body] = py + (np.mean(y0[sel]) - py[0])
        radii[body] = float(np.mean(r[sel]))
        reach[body] = float(np.max(np.abs(y0[sel] - np.mean(y0[sel])) + r[sel]))
    if 1 in centres:
        bottom = centres[1] + radii[1]
        y_lo = float(np.min(centres[1][use] - reach[1]))
    else:
        bottom = np.full(nf, float(np.min(y0 - r)))
        y_lo = float(np.min(y0 - r))
    if 2 in centres:
        top = centres[2] - radii[2]
        y_hi = float(np.max(centres[2][use] + reach[2]))
    else:
        top = np.full(nf, float(np.max(y0 + r)))
        y_hi = float(np.max(y0 + r))
    bins = Bins.covering(y_lo, y_hi, bin_height, header.Lx)
    return Layout(bins, bottom, top, (1 in centres, 2 in centres), max_span(bins, float(np.max(r))))


def plate_extras(header):
    """Per-frame plate series (F, 4): top plate sigma_yx = plate_fx_mean/Lx,
    sigma_yy = plate_fy_mean/Lx (force on the top plate from the grains,
    averaged over the steps since the previous frame, so that the frames of a
    window together cover every step of it), top and bottom plate x velocity.
    A file with plates but without the averaged forces is refused (it predates
    them: rerun its simulation)."""
    nf = header.n_frames
    out = np.full((nf, 4), np.nan)
    p = header.plates
    if "plate_y" in p and "plate_fx_mean" not in p:
        raise ValueError(f"trajectory {header.path} has plates but no plate_fx_mean (the plate force "
                         "averaged between frames): it was written by an older grainflow; rerun its simulation")
    if "plate_fx_mean" in p:
        out[:, 0] = p["plate_fx_mean"][:, 1] / header.Lx
        out[:, 1] = p["plate_fy_mean"][:, 1] / header.Lx
    if "plate_vx" in p:
        out[:, 2] = p["plate_vx"][:, 1]
        out[:, 3] = p["plate_vx"][:, 0]
    return out


EXTRA_NAMES = ("sigma_yx_plate", "sigma_yy_plate", "u_top", "u_bottom")
EXTRA_META = {
    "sigma_yx_plate": ("m g (force per length; m = mass of a grain of diameter d)",
                       "shear stress from the top plate: x force on it from the grains (time-averaged) / Lx"),
    "sigma_yy_plate": ("m g (force per length; m = mass of a grain of diameter d)",
                       "normal stress from the top plate: y force on it from the grains (time-averaged) / Lx"),
    "u_top": ("sqrt(g d)", "top plate x velocity"),
    "u_bottom": ("sqrt(g d)", "bottom plate x velocity"),
}


def accumulate(header, layout, window, n_windows, chunk_frames):
    """One reading pass: per-window stores of flat vectors (bin moments, then
    the 4 plate series of :func:`plate_extras`).

    ``window`` (F,) int: the window of each frame, -1 to skip it.  Returns the
    list of :class:`SeriesStore` (one per window).
    """
    nb = layout.bins.n
    dim = nb * NMOM + 4
    cap = int(np.clip(SERIES_BUDGET // max(1, n_windows * dim * 8), 64, 1 << 16))
    stores = [SeriesStore((dim,), cap) for _ in range(n_windows)]
    extras = plate_extras(header)
    frames = np.flatnonzero(window >= 0)
    for chunk in iter_chunks(header, frames, chunk_frames):
        k = chunk.y.shape[0]
        ids = np.arange(chunk.start, chunk.start + k)
        mom = chunk_moments(chunk, header.radius, header.mass, layout.bins, layout.span)
        vec = np.concatenate([mom.reshape(k, -1), extras[ids]], axis=1)
        w = window[ids]
        cuts = np.flatnonzero(np.diff(w) != 0) + 1
        for a, b in zip(np.r_[0, cuts], np.r_[cuts, k]):
            stores[w[a]].push(vec[a:b])
    return stores


def split(vec, nb):
    """Split flat vectors (..., nb*18 + 4) into moments (..., nb, 18) and extras (..., 4)."""
    mom = vec[..., : nb * NMOM].reshape(vec.shape[:-1] + (nb, NMOM))
    return mom, vec[..., nb * NMOM:]


def frame_interval(time):
    """Median time between consecutive frames (NaN for a single frame)."""
    return float(np.median(np.diff(time))) if time.size > 1 else float("nan")


def common_attrs(hdr, p, layout):
    """Provenance and convention attributes shared by every reduced file."""
    return {
        "source": str(hdr.path),
        "source_code_hash": str(hdr.attrs.get("code_hash", "")),
        "source_seed": str(hdr.attrs.get("seed", "")),
        "t_c": float(hdr.attrs.get("t_c", float("nan"))),
        "code_hash": stage_hash("reduce"),
        "params": json.dumps(p.to_dict()),
        "Lx": hdr.Lx,
        "bin_height": p.bin_height,
        "bin_origin": layout.bins.y0,
        "stress_convention": "compression positive; sigma_ab = (1/A)[sum_c (w_i+w_j)/2 l_a f_b + "
                             "sum_i w_i m_i v~_a v~_b], l = r_i - r_j, f = force on i from j",
        "fluctuations": "v~ = v - u_b, u_b the time-mean velocity of the bin the grain's area lies in",
        "plate_contacts": "each grain of a free-plate contact carries half of l (x) f in its own bins",
    }
