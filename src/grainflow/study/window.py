"""Knob ``window``: averaging window and settle time per ramp step.

One long thin ramp at P = 40 records every step from its start
(scene settle_time 0, sample_time = max settle + max window).  Each
(settle S, window W) setting is the same run seen through a shorter lens: the
first S of every step is discarded (``grainflow reduce thin`` settle_time) and
only the next W kept (frames beyond S + W dropped from a copy of the
trajectory); then the fits give sigma_1, sigma_2, mu_f and the q exponent.
Bias = value - value of the longest (S, W); stderr = the fit's.  Because all
settings share one realisation, the bias isolates the window, not seed noise
(seed noise is the protocol knob's spread).  Cost = the ramp's measured cost
times the fraction (S + W) / (S_max + W_max) of simulated time the setting needs.
"""

import numpy as np

from grainflow.study import pipeline, thin_fits
from grainflow.study.common import Table, contact_material, log

PARAM_COLUMNS = {"window": "averaging window per ramp step (sqrt(d/g))",
                 "settle": "time discarded at the start of each ramp step (sqrt(d/g))"}
OBSERVABLES = ("sigma_1", "sigma_2", "mu_f", "q_exponent")


def step_clock(traj):
    """Per frame: time since the first frame of its ramp step (sqrt(d/g))."""
    lab = pipeline.frame_labels(traj, ("time", "ramp_step"))
    t, k = lab["time"].astype(float), lab["ramp_step"].astype(int)
    since = np.empty_like(t)
    for step in np.unique(k):
        m = k == step
        since[m] = t[m] - t[m].min()
    return since


def run(params, scale, workdir):
    """Measure the window knob; returns a :class:`Table`."""
    table = Table("window", PARAM_COLUMNS)
    thin = dict(scale["thin"])
    windows, settles = sorted(scale["windows"]), sorted(scale["settles"])
    thin["settle_time"] = 0.0
    thin["sample_time"] = max(settles) + max(windows)
    cfg = contact_material(params["material"]["thin"])
    poly = params["material"]["thin"]["polydispersity"]
    geometry = pipeline.thin_geometry(thin["n_grains"], thin["Lx"], thin["Ly"], thin["P"], poly)
    engine = pipeline.engine_section(params["engine"])
    prep, _ = pipeline.prepare_thin(workdir, "window", geometry, cfg, engine, thin["prep_time"],
                                    params["seed"])
    traj, cost = pipeline.ramp_thin(workdir, "window", prep, geometry, cfg, engine,
                                    pipeline.ramp_protocol(thin), params["seed"])
    since = step_clock(traj)
    total = max(settles) + max(windows)
    results = {}
    for S in settles:
        for W in windows:
            keep = since < S + W - 1e-9
            sub = pipeline.subset_trajectory(traj, f"{workdir}/window_S{S:g}_W{W:g}_ramp.nc", keep)
            try:
                reduced = pipeline.reduce_thin(sub, settle_time=S)
                results[(S, W)] = thin_fits.thin_constants(reduced, thin["P"], workdir,
                                                           f"window_S{S:g}_W{W:g}", OBSERVABLES)
            except (ValueError, RuntimeError) as err:
                results[(S, W)] = {o: (np.nan, np.nan, "", f"reduce failed: {err}")
                                   for o in OBSERVABLES}
            log(f"window S = {S:g}, W = {W:g}: " + ", ".join(
                f"{o} = {results[(S, W)][o][0]:.4g}" for o in OBSERVABLES))
    ref = results[(max(settles), max(windows))]
    table.notes.update(reference={"settle": max(settles), "window": max(windows)},
                       ramp_cpu_s=cost.cpu_s, thin=thin, P=thin["P"])
    for (S, W), res in results.items():
        for obs in OBSERVABLES:
            v, se, units, outcome = res[obs]
            table.add(setting=f"S{S:g} W{W:g}", observable=obs, units=units or ref[obs][2],
                      value=v, stderr=se, reference=ref[obs][0], outcome=outcome,
                      cost=cost.scaled((S + W) / total), window=W, settle=S)
    return table
