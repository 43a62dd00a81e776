"""Thin Couette ramp: one record of layer averages per ramp step.

Frames are grouped by their ``ramp_step`` label (steps in time order); the
first ``settle_time`` of every step is dropped.  Layer averages are over the
bulk bins (:meth:`Layout.bulk`): moments summed over the bulk, fields as in
:mod:`grainflow.reduce.fields` with the summed area (kinetic part with each
bin's own mean velocity).  gamma_dot is the least-squares slope of the bulk
bins' mean velocities u_b against their centres y_b:

    gamma_dot = sum_b (y_b - <y>) u_b / sum_b (y_b - <y>)^2 .

flow_state of a step, from the strain rates of its time blocks (the blocks of
the standard error, at least ``min_blocks`` of them): "jammed" if no block has
|gamma_dot| > jam_rate, "flowing" if all do or if flow only starts during the
step (jammed blocks, then flowing ones to the end), "intermittent" if a flowing
block is followed by a jammed one (the flow re-jams within the step).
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

THIN_NAMES = FIELD_NAMES + ("gamma_dot",) + EXTRA_NAMES
TAU_KEYS = ("nu", "rho", "Z", "T", "sigma_yx", "sigma_yy", "gamma_dot", "sigma_yx_plate")


def slope(u, y):
    """Least-squares slope of u (..., n) against y (n,)."""
    dy = y - y.mean()
    return np.tensordot(u, dy, axes=([-1], [0])) / np.sum(dy * dy)


def flow_state(block_rates, jam_rate):
    """"jammed", "flowing" or "intermittent" from per-block strain rates (module docstring)."""
    rates = np.asarray(block_rates, dtype=np.float64)
    rates = rates[np.isfinite(rates)]
    flowing = np.abs(rates) > jam_rate
    if not flowing.any():
        return "jammed"
    if flowing.all():
        return "flowing"
    first_flow = int(np.argmax(flowing))
    return "intermittent" if not flowing[first_flow:].all() else "flowing"


def layer_fields(layout, bulk, u_fixed):
    """The field function g(x) of one step: layer averages over the ``bulk`` bins."""
    nb = layout.bins.n
    area = layout.bins.area * int(bulk.sum())
    yb = layout.bins.centres[bulk]

    def g(vec):
        mom, extra = split(vec, nb)
        fl = fluctuate(mom, u_fixed)
        out = fields(fl[..., bulk, :].sum(axis=-2), area)
        out["gamma_dot"] = slope(mean_velocity(mom[..., bulk, :])[..., 0], yb)
        for k, name in enumerate(EXTRA_NAMES):
            out[name] = extra[..., k]
        return out

    return g


def reduce_thin_ramp(path, params=None):
    """Reduce a thin-layer ramp trajectory to per-step layer averages (xarray.Dataset).

    ``path`` the trajectory (interfaces.md section 2) with labels ``ramp_step``,
    ``ramp_direction``, ``applied_delta``; ``params`` dict or JSON
    (:mod:`grainflow.reduce.params`).  Output layout: interfaces.md section 3.
    """
    p = parse_params(params)
    hdr = read_header(path)
    for key in ("ramp_step", "ramp_direction", "applied_delta"):
        if key not in hdr.labels:
            raise ValueError(f"trajectory {path} lacks the ramp label {key}")
    step_label = hdr.labels["ramp_step"].astype(np.int64)
    labels, first = np.unique(step_label, return_index=True)
    order = np.argsort(first)
    labels, first = labels[order], first[order]
    window = np.full(hdr.n_frames, -1, dtype=np.int64)
    for k, (lab, f0) in enumerate(zip(labels, first)):
        sel = (step_label == lab) & (hdr.time - hdr.time[f0] >= p.settle_time - 1e-12)
        if not sel.any():
            raise ValueError(f"settle_time = {p.settle_time} out of range: ramp step {lab} "
                             f"of {path} lasts only {np.ptp(hdr.time[step_label == lab]):.6g}")
        window[sel] = k
    layout = make_layout(hdr, p.bin_height, np.flatnonzero(window >= 0))
    stores = accumulate(hdr, layout, window, len(labels), p.chunk_frames)
    dt = frame_interval(hdr.time)
    results, info = [], []
    for k, store in enumerate(stores):
        frames = np.flatnonzero(window == k)
        bulk = layout.bulk(frames, p.bulk_margin)
        if bulk.sum() < 2:
            raise ValueError(f"bulk_margin = {p.bulk_margin} out of range for ramp step "
                             f"{labels[k]} of {path}: fewer than 2 bulk bins between the plates")
        mom, _ = split(store.mean, layout.bins.n)
        g = layer_fields(layout, bulk, mean_velocity(mom))
        est = estimate(store, g, {name: None for name in TAU_KEYS}, p.block_factor, p.min_blocks)
        results.append(est)
        info.append((frames, bulk))
    return _assemble(hdr, layout, p, labels, first, results, info, dt)


def _assemble(hdr, layout, p, labels, first, results, info, dt):
    nblk = max(e.plan.count for e in results)
    mean = {n: np.array([e.mean[n] for e in results]) for n in THIN_NAMES}
    se = {n: np.array([e.se[n] for e in results]) for n in THIN_NAMES}
    blocks = {}
    for n in THIN_NAMES:
        arr = np.full((len(results), nblk), np.nan)
        for k, e in enumerate(results):
            arr[k, : e.plan.count] = e.blocks[n]
        blocks[n] = arr
    direction = np.where(hdr.labels["ramp_direction"][first] > 0, "up", "down").astype(object)
    coords = {
        "step": ("step", labels.astype(np.int32), {"units": "1", "long_name": "ramp step label"}),
        "direction": ("step", direction, {"units": "1", "long_name": "ramp direction (up/down)"}),
        "applied_delta": ("step", hdr.labels["applied_delta"][first].astype(np.float64),
                          {"units": "1", "long_name": "applied shear stress / pressure, F/(Lx P)"}),
    }
    ds = xr.Dataset(coords=coords)
    meta = {**META, **EXTRA_META}
    put_estimate(ds, THIN_NAMES, meta, mean, se, blocks, ("step",), ("step", "block"))
    ds["flow_state"] = ("step", np.array([flow_state(blocks["gamma_dot"][k], p.jam_rate)
                                          for k in range(len(results))], dtype=object),
                        {"units": "1", "long_name": "jammed / flowing / intermittent, from the "
                         f"per-block strain rates with threshold jam_rate = {p.jam_rate}"})
    _put_window_info(ds, results, info, layout, hdr, dt)
    if "P" not in hdr.attrs:
        raise ValueError(f"thin trajectory {hdr.path} lacks the global attribute 'P' (every thin ramp writes it)")
    P = float(hdr.attrs["P"])
    ds.attrs.update(common_attrs(hdr, p, layout))
    ds.attrs.update({"title": "thin Couette ramp: layer averages per ramp step", "P": P})
    return ds


def _put_window_info(ds, results, info, layout, hdr, dt, dim="step"):
    vals = {
        "n_frames": ([e.n_frames for e in results], "1", "frames averaged"),
        "n_blocks": ([e.plan.count for e in results], "1", "time blocks of the standard error"),
        "block_frames": ([e.plan.length * e.m for e in results], "1", "frames per time block"),
        "tau_int": ([e.tau * dt for e in results], "sqrt(d/g)",
                    "longest integrated autocorrelation time of the key fields"),
        "se_reliable": ([int(e.plan.reliable) for e in results], "1",
                        "1 if at least min_blocks blocks of block_factor * tau_int fit, else 0 "
                        "(then _se is the conservative estimate)"),
        "t_start": ([hdr.time[f[0]] for f, _ in info], "sqrt(d/g)", "time of the first averaged frame"),
        "t_end": ([hdr.time[f[-1]] for f, _ in info], "sqrt(d/g)", "time of the last averaged frame"),
        "n_bulk_bins": ([int(b.sum()) for _, b in info], "1", "bins in the bulk"),
        "y_bulk_lo": ([layout.bins.edges[:-1][b].min() for _, b in info], "d", "bottom of the bulk"),
        "y_bulk_hi": ([layout.bins.edges[1:][b].max() for _, b in info], "d", "top of the bulk"),
    }
    for name, (v, units, long_name) in vals.items():
        ds[name] = (dim, np.asarray(v), {"units": units, "long_name": long_name})
