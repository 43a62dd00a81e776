"""Deep layer: vertical profiles over the steady production window (frames with phase = 1).

Every field of :mod:`grainflow.reduce.fields` per bin, time-averaged over the
window (ratios of averages, kinetic part against each bin's mean velocity),
with standard errors and block values.  gamma_dot(y) = du/dy of the mean
profile by central differences (np.gradient), NaN outside the bulk (bins closer
than bulk_margin to a plate surface).  The plate shear stress is
sigma_yx_plate = <plate_fx(top)> / Lx, the x force on the top plate from the
grains per length: negative when the top plate is dragged in +x, like sigma_yx.
"""

import numpy as np
import xarray as xr

from grainflow.reduce.estimate import estimate
from grainflow.reduce.fields import FIELD_NAMES, META, fields, fluctuate, mean_velocity
from grainflow.reduce.frames import read_header
from grainflow.reduce.layout import (EXTRA_META, EXTRA_NAMES, accumulate, common_attrs,
                                     frame_interval, make_layout, split)
from grainflow.reduce.output import put_estimate
from grainflow.reduce.params import parse_params

PROFILE_NAMES = FIELD_NAMES + ("gamma_dot",)
TAU_KEYS = ("nu", "u", "rho", "Z", "sigma_yx", "sigma_yy")

#: scene-config keys searched (in order) for the run's attributes
SCENE_KEYS = {"run": ("run", "run_id", "id", "name"), "P_e": ("P_e", "Pe", "P", "pressure"),
              "V": ("V", "velocity", "plate_velocity"), "F": ("F_t", "F", "force")}


def _scene_lookup(scene, keys, attrs=None):
    """First value found under any of ``keys`` in the trajectory's global ``attrs``,
    then in the nested scene dict (None if none)."""
    for k in keys:
        if attrs and k in attrs and str(attrs[k]) != "":
            return attrs[k]
    stack = [scene]
    while stack:
        d = stack.pop(0)
        if not isinstance(d, dict):
            continue
        for k in keys:
            if k in d and not isinstance(d[k], (dict, list)):
                return d[k]
        stack.extend(v for v in d.values() if isinstance(v, dict))
    return None


def profile_fields(layout, bulk, u_fixed):
    """The field function g(x) of a profile window."""
    nb = layout.bins.n
    yc = layout.bins.centres

    def g(vec):
        mom, extra = split(vec, nb)
        out = fields(fluctuate(mom, u_fixed), layout.bins.area)
        gd = np.gradient(mean_velocity(mom)[..., 0], yc, axis=-1) if nb > 1 else np.full(
            mom.shape[:-1], np.nan)
        out["gamma_dot"] = np.where(bulk, gd, np.nan)
        for k, name in enumerate(EXTRA_NAMES):
            out[name] = extra[..., k]
        return out

    return g


def reduce_deep(path, params=None):
    """Reduce a deep-layer trajectory to vertical profiles (xarray.Dataset).

    ``path`` a trajectory with the ``phase`` label; the profiles average the
    frames with phase = 1.  Output layout: interfaces.md section 3.
    """
    p = parse_params(params)
    hdr = read_header(path)
    if "phase" not in hdr.labels:
        raise ValueError(f"trajectory {path} lacks the phase label")
    window = np.where(hdr.labels["phase"].astype(np.int64) == 1, 0, -1)
    frames = np.flatnonzero(window == 0)
    if frames.size == 0:
        raise ValueError(f"trajectory {path} has no frame with phase = 1 (steady window)")
    layout = make_layout(hdr, p.bin_height, frames)
    (store,) = accumulate(hdr, layout, window, 1, p.chunk_frames)
    bulk = layout.bulk(frames, p.bulk_margin)
    mom, _ = split(store.mean, layout.bins.n)
    g = profile_fields(layout, bulk, mean_velocity(mom))
    tau_cols = {name: bulk for name in TAU_KEYS}
    tau_cols["sigma_yx_plate"] = None
    est = estimate(store, g, tau_cols, p.block_factor, p.min_blocks)
    return _assemble(hdr, layout, p, est, frames, bulk)


def _assemble(hdr, layout, p, est, frames, bulk):
    yc = layout.bins.centres
    y_bottom = float(np.mean(layout.bottom[frames]))
    y_top = float(np.mean(layout.top[frames]))
    coords = {
        "y": ("y", yc, {"units": "d", "long_name": "bin centre height"}),
        "height": ("y", yc - y_bottom, {"units": "d",
                                        "long_name": "height above the bottom plate surface"}),
    }
    ds = xr.Dataset(coords=coords)
    put_estimate(ds, PROFILE_NAMES, META, est.mean, est.se, est.blocks, ("y",), ("block", "y"))
    ds["bulk"] = ("y", bulk.astype(np.int8), {"units": "1", "long_name": "1 for bulk bins "
                                              "(at least bulk_margin from both plate surfaces)"})
    dt = frame_interval(hdr.time)
    ds.attrs.update(common_attrs(hdr, p, layout))
    run = _scene_lookup(hdr.scene, SCENE_KEYS["run"], hdr.attrs)
    attrs = {
        "title": "deep layer: vertical profiles over the steady window (phase = 1)",
        "run": "" if run is None else str(run),
        "steady_start": float(hdr.time[frames[0]]),
        "window": float(hdr.time[frames[-1]] - hdr.time[frames[0]]),
        "n_frames": int(est.n_frames),
        "n_blocks": int(est.plan.count),
        "block_frames": int(est.plan.length * est.m),
        "tau_int": float(est.tau * dt),
        "se_reliable": int(est.plan.reliable),
        "y_bottom_surface": y_bottom,
        "y_top_surface": y_top,
    }
    for key in ("P_e", "V", "F"):
        v = _scene_lookup(hdr.scene, SCENE_KEYS[key], hdr.attrs)
        try:
            attrs[key] = float(v)
        except (TypeError, ValueError):
            attrs[key] = float("nan")
    pl = hdr.plates
    attrs["P_e_applied"] = (float(abs(np.mean(pl["applied_fy"][frames, 1])) / hdr.Lx)
                            if "applied_fy" in pl else float("nan"))
    attrs["F_applied"] = float(np.mean(pl["applied_fx"][frames, 1])) if "applied_fx" in pl else float("nan")
    for name in EXTRA_NAMES:
        attrs[name] = float(est.mean[name])
        attrs[f"{name}_se"] = float(est.se[name])
    ds.attrs.update(attrs)
    for name in EXTRA_NAMES:
        units, long_name = EXTRA_META[name]
        ds[f"{name}_blocks"] = ("block", est.blocks[name], {"units": units, "long_name": long_name
                                                            + ": mean over each time block"})
    return ds
