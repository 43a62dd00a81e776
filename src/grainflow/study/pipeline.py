"""Run the project's own steps (simulate, reduce, fit) for the study, in a work dir.

The study measures the real pipeline, not a copy of it: each setting's scene
comes out of the workflow's own gate (:func:`grainflow.scenes.config.resolve_scene`)
from the preset's engine and the config's material of ``--params``, with the
geometry, protocol and engine changes the knob states -- so a study scene differs
from the preset's only by those -- and it calls the same
``grainflow simulate | reduce | fit`` commands the workflow rules call, in this
process (so CPU time is measured with ``time.process_time``).  The cost of a step is its CPU/wall time and its
particle-steps (all grains, plate grains included, times the steps taken).
"""

import json
import math
import os
import warnings

import numpy as np

from grainflow.scenes.config import ENGINE, resolve_scene
from grainflow.scenes.config import steps as steps_of
from grainflow.study.common import Cost, log, measure

#: reduction parameters of the study (reduce package keys); min_blocks is small
#: because study runs are short -- the reduction then reports a conservative se
REDUCE = {"bin_height": 1.0, "bulk_margin": 1.5, "min_blocks": 4, "chunk_frames": 64}
#: checkpoints only matter for resuming long jobs; study runs are short
CHECKPOINT_INTERVAL = 1e6


_PARSER = []


def _parser():
    """The grainflow argument parser, built once per process."""
    if not _PARSER:
        from grainflow.cli import build_parser

        _PARSER.append(build_parser())
    return _PARSER[0]


def cli(argv):
    """Run ``grainflow ARGV`` in this process, letting its errors propagate
    (ValueError from a refused setting keeps its message) and its warnings
    (each distinct message once); RuntimeError on a non-zero status."""
    argv = [str(a) for a in argv]
    args = _parser().parse_args(argv)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        rc = args.func(args) or 0
    # passed on once per distinct message, so that a knob can record them (the
    # timestep knob marks a dt the engine warns about) without flooding the log
    for message in dict.fromkeys(str(w.message) for w in caught):
        warnings.warn(message, UserWarning, stacklevel=2)
    if rc:
        raise RuntimeError(f"grainflow {' '.join(argv[:2])} failed with status {rc}")


def thin_geometry(n_grains, Lx, Ly, P, polydispersity):
    """Thin-layer scene geometry (scenes package keys)."""
    return {"n_grains": int(n_grains), "Lx": float(Lx), "Ly": float(Ly),
            "polydispersity": float(polydispersity), "P": float(P)}


def engine_section(engine, **override):
    """Scene engine section: the preset's engine (every key of the scene's engine
    section, no defaults here) with the knob's ``override`` applied."""
    out = {k: engine[k] for k in ENGINE if k in engine}
    out.update(override)
    return out


def thin_scene(kind, geometry, material, engine, protocol, seed):
    """A thin-layer scene through the gate: kind thin_prep or thin_ramp; material a
    config entry (``material.thin``), the rest scene sections."""
    return resolve_scene(kind, int(seed), geometry, material, engine, protocol)


def prep_protocol(prep_time):
    """Scene protocol of a thin preparation of ``prep_time``."""
    return {"time": float(prep_time), "checkpoint_interval": CHECKPOINT_INTERVAL}


def prepare_thin(workdir, name, geometry, material, engine, prep_time, seed):
    """Compact a thin layer (``grainflow simulate thin-prep``); returns (path, Cost)."""
    scene = thin_scene("thin_prep", geometry, material, engine, prep_protocol(prep_time), seed)
    out = os.path.join(workdir, f"{name}_prep.npz")
    cost = Cost()
    n = geometry["n_grains"] + int(geometry["Lx"])  # two plates of Lx/2 grains
    with measure(cost, n * steps_of(prep_time, engine["dt"])):
        cli(["simulate", "thin-prep", "--scene", json.dumps(scene), "--threads", 1, "--out", out])
    log(f"prepared {out} ({cost.cpu_s:.1f} CPU s)")
    return out, cost


def ramp_protocol(ramp):
    """Scene protocol of a thin ramp from a study ramp dict."""
    keys = ("delta_start", "delta_max", "delta_step", "delta_min", "settle_time", "sample_time",
            "sample_interval")
    out = {k: float(ramp[k]) for k in keys}
    out["checkpoint_interval"] = CHECKPOINT_INTERVAL
    return out


def ramp_thin(workdir, name, prep, geometry, material, engine, protocol, seed):
    """Run a thin ramp from preparation ``prep`` (``grainflow simulate thin-ramp``).

    Returns (trajectory path, Cost).  The number of ramp steps follows the
    scenes package's rule (up by delta_step to delta_max, down to delta_min).
    """
    from grainflow.scenes.protocols import ramp_deltas

    scene = thin_scene("thin_ramp", geometry, material, engine, protocol, seed)
    out = os.path.join(workdir, f"{name}_ramp.nc")
    nsteps = len(ramp_deltas(protocol)) * (steps_of(protocol["settle_time"], engine["dt"])
                                           + steps_of(protocol["sample_time"], engine["dt"]))
    n = geometry["n_grains"] + int(geometry["Lx"])
    cost = Cost()
    with measure(cost, n * nsteps):
        cli(["simulate", "thin-ramp", "--scene", json.dumps(scene), "--threads", 1, "--prep", prep,
             "--out", out])
    log(f"ramp {out}: {cost.cpu_s:.1f} CPU s, {cost.particle_steps:.3g} particle-steps")
    return out, cost


def reduce_thin(traj, out=None, **params):
    """``grainflow reduce thin`` of a ramp trajectory; returns the reduced path."""
    out = out or traj.replace("_ramp.nc", "_reduced.nc")
    cli(["reduce", "thin", "--params", json.dumps({**REDUCE, **params}), "--traj", traj,
         "--out", out])
    return out


#: fit options of the study: its rows carry the fits' own standard errors, so the
#: block bootstrap (which dominates the fits' cost) is skipped
FIT_PARAMS = {"n_boot": 0}


def fit(kind, thin_files, out, extra=()):
    """``grainflow fit KIND --thin FILES --out OUT``; returns the JSON's constants."""
    cli(["fit", kind, "--thin", *thin_files, *extra, "--params", json.dumps(FIT_PARAMS), "--out", out])
    with open(out) as fh:
        return json.load(fh)["constants"]


def constant(constants, key):
    """(value, stderr) of a fit constant; (NaN, NaN) when the fit did not give it."""
    c = constants.get(key)
    if not c:
        return math.nan, math.nan
    v = c.get("value")
    se = c.get("stderr")
    return (math.nan if v is None else float(v)), (math.nan if se is None else float(se))


def layer_probe(reduced):
    """Layer averages of the last ramp step of a reduced thin file.

    Returns {name: (value, se)} for rho, gamma_dot, nu, T and -sigma_f_yx
    (the fluid shear stress, positive), and the step's flow_state.
    """
    import xarray as xr

    with xr.open_dataset(reduced) as ds:
        k = ds.sizes["step"] - 1
        out = {}
        for name, sign in (("rho", 1), ("gamma_dot", 1), ("nu", 1), ("T", 1), ("sigma_f_yx", -1)):
            v = float(ds[name].isel(step=k)) * sign
            se = float(ds[name + "_se"].isel(step=k)) if name + "_se" in ds else math.nan
            out[name] = (v, se)
        out["flow_state"] = str(ds["flow_state"].isel(step=k).values)
    return out


def probe_protocol(probe):
    """Ramp protocol of a single step at ``probe['delta']``."""
    d = float(probe["delta"])
    return {"delta_start": d, "delta_max": d, "delta_step": 1.0, "delta_min": d,
            "settle_time": float(probe["settle_time"]), "sample_time": float(probe["sample_time"]),
            "sample_interval": float(probe["sample_interval"]),
            "checkpoint_interval": CHECKPOINT_INTERVAL}


def run_probe(workdir, name, prep, probe, material, engine, seed, polydispersity):
    """Short thin-layer measurement at one delta: simulate one ramp step, reduce it.

    Returns (layer_probe dict, Cost of the simulation).
    """
    geometry = thin_geometry(probe["n_grains"], probe["Lx"], probe["Ly"], probe["P"], polydispersity)
    traj, cost = ramp_thin(workdir, name, prep, geometry, material, engine, probe_protocol(probe), seed)
    reduced = reduce_thin(traj)
    return layer_probe(reduced), cost


def _runs(frames):
    """Maximal runs [a, b) of consecutive integers in a sorted index array."""
    if frames.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(frames) != 1)
    starts = np.concatenate([[frames[0]], frames[breaks + 1]])
    ends = np.concatenate([frames[breaks] + 1, [frames[-1] + 1]])
    return list(zip(starts.tolist(), ends.tolist()))


def subset_trajectory(src, dst, keep):
    """Copy trajectory ``src`` to ``dst`` keeping only frames where ``keep`` is True.

    keep: bool array of shape (frames,).  Per-frame variables are sliced, the
    ragged contacts re-packed (contact_start/contact_count rebuilt); global and
    variable attributes are kept.  Copies run by run of consecutive kept frames
    (contiguous slices, so memory stays bounded and netCDF reads stay fast).
    Written whole (temporary name + os.replace).  Used to emulate shorter
    averaging windows from one long run.
    """
    import netCDF4

    keep = np.asarray(keep, bool)
    tmp = dst + ".part.tmp"
    with netCDF4.Dataset(src) as a, netCDF4.Dataset(tmp, "w", format=a.data_model) as b:
        nf = a.dimensions["frame"].size
        if keep.shape != (nf,):
            raise ValueError(f"keep has shape {keep.shape}, expected ({nf},) frames of {src}")
        runs = _runs(np.flatnonzero(keep))
        has_contacts = "contact_start" in a.variables
        if has_contacts:
            start = np.asarray(a["contact_start"][:], np.int64)
            count = np.asarray(a["contact_count"][:], np.int64)
            new_count = np.concatenate([count[f0:f1] for f0, f1 in runs]) if runs else count[:0]
            new_start = np.concatenate([[0], np.cumsum(new_count)[:-1]]) if runs else new_count
            contact_runs = [(int(start[f0]), int(start[f1 - 1] + count[f1 - 1])) for f0, f1 in runs]
        b.setncatts({k: a.getncattr(k) for k in a.ncattrs()})
        for name, dim in a.dimensions.items():
            b.createDimension(name, None if dim.isunlimited() else dim.size)
        for name, var in a.variables.items():
            fill = var.getncattr("_FillValue") if "_FillValue" in var.ncattrs() else None
            filters = var.filters() or {}
            w = b.createVariable(name, var.datatype, var.dimensions, fill_value=fill,
                                 zlib=bool(filters.get("zlib")), complevel=filters.get("complevel", 4))
            w.setncatts({k: var.getncattr(k) for k in var.ncattrs() if k != "_FillValue"})
            dims = var.dimensions
            if name == "contact_start":
                w[:] = new_start.astype(var.datatype)
            elif name == "contact_count":
                w[:] = new_count.astype(var.datatype)
            elif dims and dims[0] in ("frame", "contact"):
                pieces = runs if dims[0] == "frame" else (contact_runs if has_contacts else [])
                at = 0
                for lo, hi in pieces:
                    if hi > lo:
                        w[at:at + hi - lo] = var[lo:hi]
                        at += hi - lo
            else:
                w[...] = var[...]
    os.replace(tmp, dst)
    return dst


def frame_labels(traj, names):
    """Per-frame label arrays of a trajectory (e.g. time, ramp_step, phase)."""
    import netCDF4

    with netCDF4.Dataset(traj) as ds:
        return {n: np.asarray(ds[n][:]) for n in names}
