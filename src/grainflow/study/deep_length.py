"""Knob ``deep_length``: how long a deep run must average for steady profiles.

One deep-layer run of Table 1 (P10V5 by default) at the preset's size scale:
preparation, a transient capped at ``transient`` (the scenes package's steady
state detection may end it earlier), then a long production window.  Each
setting keeps only the first fraction f of the production frames (same
realisation) and is reduced by ``grainflow reduce deep``; its profiles u(y),
rho(y) and the plate stress are compared with those of the whole window:

- u_profile_rms_dev = rms_y(u - u_ref) / rms_y(u_ref) (relative),
- rho_profile_rms_dev = rms_y(rho - rho_ref) (rho is already in [0, 1]),
- sigma_yx_plate (value, se) against the whole window's,

over the bins inside the bed (nu_ref > 0.1).  Cost = preparation + transient +
the fraction f of the production window's measured cost.
"""

import json
import math
import os
from pathlib import Path

import numpy as np

from grainflow import config as gfconfig
from grainflow.study import pipeline
from grainflow.scenes.config import resolve_scene
from grainflow.study.common import Cost, Table, log, measure

PARAM_COLUMNS = {"run": "Table 1 run id", "size_scale": "fraction of Table 1's grain number",
                 "fraction": "fraction of the production window averaged",
                 "window": "averaged production time (sqrt(d/g))"}


def table1_row(run, path=None):
    """Row ``run`` of Table 1 (config/table1.tsv from the working directory or the source tree)."""
    candidates = [Path(path)] if path else [Path("config") / "table1.tsv",
                                            Path(gfconfig.__file__).resolve().parents[2] / "config"
                                            / "table1.tsv"]
    for p in candidates:
        if p.is_file():
            rows = {r["run"]: r for r in gfconfig.read_table1(p)}
            if run not in rows:
                raise ValueError(f"deep_length run = {run!r} is not in {p}; allowed {sorted(rows)}")
            return rows[run]
    raise FileNotFoundError(f"Table 1 not found (looked for {', '.join(map(str, candidates))})")


def deep_scenes(params, scale):
    """(prep scene, run scene) of the study's deep run."""
    row = table1_row(scale["run"])
    config = {"material": params["material"]}
    geometry = gfconfig.deep_geometry(config, {"deep": {"size_scale": scale["size_scale"]}}, row)
    material = params["material"]["deep"]
    engine = pipeline.engine_section(params["engine"])
    prep_geometry = {k: v for k, v in geometry.items() if k not in ("drive", "V", "F_t")}
    prep = resolve_scene("deep_prep", params["seed"], prep_geometry, material, engine,
                         {"time": scale["prep_time"], "checkpoint_interval": pipeline.CHECKPOINT_INTERVAL})
    block = scale["transient"] / 4.0
    run = resolve_scene("deep", params["seed"], geometry, material, engine,
                        {"block_time": block, "max_time": scale["transient"], "window": scale["window"],
                         "sample_interval": scale["sample_interval"], "steady_tolerance": 2.5,
                         "steady_window": scale["transient"] / 2.0,
                         "checkpoint_interval": pipeline.CHECKPOINT_INTERVAL})
    return prep, run


def profiles(reduced):
    """y, nu, u, rho, their se, and the plate stress (value, se) of a reduced deep file."""
    import xarray as xr

    with xr.open_dataset(reduced) as ds:
        out = {k: ds[k].values.astype(float) for k in ("nu", "u", "rho", "u_se", "rho_se")}
        out["y"] = ds["y"].values.astype(float)
        out["sigma_yx_plate"] = (float(ds.attrs["sigma_yx_plate"]),
                                 float(ds.attrs.get("sigma_yx_plate_se", math.nan)))
        out["steady_start"] = float(ds.attrs.get("steady_start", math.nan))
    return out


def compare(sub, ref):
    """Profile deviations of ``sub`` from ``ref`` on their common bins inside the bed."""
    yr = np.round(ref["y"], 6)
    ys = np.round(sub["y"], 6)
    common, ir, js = np.intersect1d(yr, ys, return_indices=True)
    bed = ref["nu"][ir] > 0.1
    ur, us = ref["u"][ir][bed], sub["u"][js][bed]
    rr, rs = ref["rho"][ir][bed], sub["rho"][js][bed]
    ok_u = np.isfinite(ur) & np.isfinite(us)
    ok_r = np.isfinite(rr) & np.isfinite(rs)
    u_dev = math.sqrt(np.mean((us[ok_u] - ur[ok_u]) ** 2)) / math.sqrt(np.mean(ur[ok_u] ** 2)) \
        if ok_u.any() else math.nan
    rho_dev = math.sqrt(np.mean((rs[ok_r] - rr[ok_r]) ** 2)) if ok_r.any() else math.nan
    u_se = float(np.nanmean(sub["u_se"][js][bed]) / math.sqrt(np.mean(ur[ok_u] ** 2))) \
        if ok_u.any() else math.nan
    rho_se = float(np.nanmean(sub["rho_se"][js][bed])) if ok_r.any() else math.nan
    return u_dev, u_se, rho_dev, rho_se


def run(params, scale, workdir):
    """Measure the deep_length knob; returns a :class:`Table`."""
    table = Table("deep_length", PARAM_COLUMNS)
    prep_scene, run_scene = deep_scenes(params, scale)
    n = prep_scene["geometry"]["n_grains"] + int(prep_scene["geometry"]["Lx"])
    dt = run_scene["engine"]["dt"]
    prep = os.path.join(workdir, "deep_prep.npz")
    traj = os.path.join(workdir, "deep_run.nc")
    cost = Cost()
    with measure(cost, n * pipeline.steps_of(scale["prep_time"], dt)):
        pipeline.cli(["simulate", "deep-prep", "--scene", json.dumps(prep_scene), "--threads", 1,
                      "--out", prep])
    run_cost = Cost()
    with measure(run_cost):
        pipeline.cli(["simulate", "deep", "--scene", json.dumps(run_scene), "--threads", 1,
                      "--prep", prep, "--out", traj])
    lab = pipeline.frame_labels(traj, ("time", "phase"))
    t, phase = lab["time"].astype(float), lab["phase"].astype(int)
    prod = phase == 1
    if not prod.any():
        raise RuntimeError(f"deep run {traj} has no production frames (phase 1)")
    t0 = t[prod].min()
    t_steady = t0 - float(np.min(t))
    production = scale["window"]
    total_time = t[prod].max() - float(np.min(t)) + scale["sample_interval"]
    run_cost.particle_steps = n * pipeline.steps_of(total_time, dt)
    transient_share = max(0.0, 1.0 - production / total_time)
    results = {}
    for f in sorted(scale["fractions"], reverse=True):
        keep = ~prod | (t - t0 < f * production - 1e-9)
        sub = traj if f >= 1.0 else pipeline.subset_trajectory(traj, f"{workdir}/deep_f{f:g}.nc", keep)
        reduced = os.path.join(workdir, f"deep_f{f:g}_reduced.nc")
        pipeline.cli(["reduce", "deep", "--params", json.dumps(pipeline.REDUCE), "--traj", sub,
                      "--out", reduced])
        results[f] = profiles(reduced)
        c = cost + run_cost.scaled(transient_share + (1 - transient_share) * f)
        results[f]["cost"] = c
    ref = results[max(results)]
    table.notes.update(scenes={"prep": prep_scene, "run": run_scene}, steady_start=t_steady,
                       production_window=production, reference_fraction=max(results))
    for f, res in sorted(results.items()):
        u_dev, u_se, rho_dev, rho_se = compare(res, ref)
        common = dict(run=scale["run"], size_scale=scale["size_scale"], fraction=f,
                      window=f * production, cost=res["cost"])
        label = f"window {f * production:g}"
        table.add(setting=label, observable="u_profile_rms_dev", units="1", value=u_dev,
                  stderr=u_se, reference=0.0, rel_error=u_dev, **common)
        table.add(setting=label, observable="rho_profile_rms_dev", units="1", value=rho_dev,
                  stderr=rho_se, reference=0.0, rel_error=rho_dev, **common)
        v, se = res["sigma_yx_plate"]
        table.add(setting=label, observable="sigma_yx_plate", units="m g / d", value=v, stderr=se,
                  reference=ref["sigma_yx_plate"][0], **common)
        log(f"deep window {f * production:g}: u dev {u_dev:.3g}, rho dev {rho_dev:.3g}, "
            f"sigma_yx {v:.4g} +- {se:.2g}")
    return table
