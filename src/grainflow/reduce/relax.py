"""Relaxation after kicks: rho(t) and gamma_dot(t) per branch from single frames.

No time average: every frame gives layer averages over the bulk bins of its
branch (the frames with that ``branch`` label), with the kinetic part against
the frame's own bin velocities (v~ = v - u_b(t)).  rho(t) = sum_bulk Cs /
sum_bulk C; gamma_dot(t) is the least-squares slope of the frame's bin
velocities over the bulk (:func:`grainflow.reduce.thin.slope`).  The time axis
is ``time_since_kick``: the union of the branches' sample times, NaN where a
branch has no frame at that time.
"""

import json

import numpy as np
import xarray as xr

from grainflow.reduce.fields import META, fields, fluctuate, mean_velocity
from grainflow.reduce.frames import iter_chunks, read_header
from grainflow.reduce.layout import EXTRA_META, EXTRA_NAMES, common_attrs, make_layout, plate_extras
from grainflow.reduce.moments import chunk_moments
from grainflow.reduce.params import parse_params
from grainflow.reduce.thin import slope

RELAX_NAMES = ("rho", "gamma_dot", "nu", "Z", "Z_s", "T", "sigma_xx", "sigma_yy", "sigma_yx",
               "sigma_xy", "sigma_f_yx", "sigma_s_yx") + EXTRA_NAMES
AMPLITUDE_KEYS = ("kick_amplitudes", "amplitudes", "kick_amplitude", "amplitude")


def _amplitudes(scene, n, attrs=None):
    """Kick amplitude per branch index from the global attribute ``kick_amplitudes``
    (JSON list) or the scene config (NaN if not found)."""
    text = (attrs or {}).get("kick_amplitudes")
    if isinstance(text, str):
        try:
            scene = {"kick_amplitudes": json.loads(text), "scene": scene}
        except json.JSONDecodeError:
            pass
    stack = [scene]
    while stack:
        d = stack.pop(0)
        if isinstance(d, dict):
            for k in AMPLITUDE_KEYS:
                v = d.get(k)
                if isinstance(v, list) and len(v) >= n:
                    try:
                        return np.array([float(a) for a in v[:n]])
                    except (TypeError, ValueError):
                        pass
            stack.extend(v for v in d.values() if isinstance(v, dict))
    return np.full(n, np.nan)


def frame_fields(mom, bulk, layout):
    """Per-frame layer fields of moments (k, n_bins, 18) over the ``bulk`` bins."""
    fl = fluctuate(mom, mean_velocity(mom))
    area = layout.bins.area * int(bulk.sum())
    out = fields(fl[:, bulk, :].sum(axis=1), area)
    out["gamma_dot"] = slope(mean_velocity(mom[:, bulk, :])[..., 0], layout.bins.centres[bulk])
    return out


def reduce_relaxation(path, params=None):
    """Reduce a relaxation trajectory to rho(branch, time), gamma_dot(branch, time), ...

    ``path`` a trajectory with the labels ``branch`` and ``time_since_kick``.
    Output layout: interfaces.md section 3.
    """
    p = parse_params(params)
    hdr = read_header(path)
    for key in ("branch", "time_since_kick"):
        if key not in hdr.labels:
            raise ValueError(f"trajectory {path} lacks the relaxation label {key}")
    branch = hdr.labels["branch"].astype(np.int64)
    tsk = hdr.labels["time_since_kick"].astype(np.float64)
    frames = np.flatnonzero(branch >= 0)
    if frames.size == 0:
        raise ValueError(f"trajectory {path} has no frame with branch >= 0")
    layout = make_layout(hdr, p.bin_height, frames)
    branches = np.unique(branch[frames])
    bulks = {}
    for b in branches:
        bulk = layout.bulk(np.flatnonzero(branch == b), p.bulk_margin)
        if bulk.sum() < 2:
            raise ValueError(f"bulk_margin = {p.bulk_margin} out of range for branch {b} of "
                             f"{path}: fewer than 2 bulk bins between the plates")
        bulks[b] = bulk
    per_frame = {name: np.full(hdr.n_frames, np.nan) for name in RELAX_NAMES}
    extras = plate_extras(hdr)
    for chunk in iter_chunks(hdr, frames, p.chunk_frames):
        k = chunk.y.shape[0]
        ids = np.arange(chunk.start, chunk.start + k)
        mom = chunk_moments(chunk, hdr.radius, hdr.mass, layout.bins, layout.span)
        for b in np.unique(branch[ids]):
            sel = branch[ids] == b
            out = frame_fields(mom[sel], bulks[b], layout)
            for name in RELAX_NAMES[: -len(EXTRA_NAMES)]:
                per_frame[name][ids[sel]] = out[name]
    for j, name in enumerate(EXTRA_NAMES):
        per_frame[name][frames] = extras[frames, j]
    times = np.unique(np.round(tsk[frames], 9))
    ds = xr.Dataset(coords={
        "branch": ("branch", branches.astype(np.int32), {"units": "1", "long_name": "kick branch index"}),
        "time": ("time", times, {"units": "sqrt(d/g)", "long_name": "time since the kick"}),
        "kick_amplitude": ("branch", _amplitudes(hdr.scene, int(branches.max()) + 1, hdr.attrs)[branches],
                           {"units": "sqrt(g d)", "long_name": "kick velocity amplitude"}),
    })
    meta = {**META, **EXTRA_META}
    for name in RELAX_NAMES:
        arr = np.full((branches.size, times.size), np.nan)
        for r, b in enumerate(branches):
            fb = frames[branch[frames] == b]
            arr[r, np.searchsorted(times, np.round(tsk[fb], 9))] = per_frame[name][fb]
        units, long_name = meta[name]
        ds[name] = (("branch", "time"), arr, {"units": units, "long_name": long_name
                                              + " (single frame, bulk layer average)"})
    ds["n_bulk_bins"] = ("branch", np.array([int(bulks[b].sum()) for b in branches]),
                         {"units": "1", "long_name": "bins in the bulk"})
    ds.attrs.update(common_attrs(hdr, p, layout))
    ds.attrs["title"] = "relaxation after kicks: single-frame layer averages per branch"
    for key in ("P", "sigma_target", "delta_target", "kick_fraction"):
        if key in hdr.attrs:
            ds.attrs[key] = hdr.attrs[key]
    return ds
