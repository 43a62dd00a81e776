"""Knob ``protocol``: how the ramp is run moves the thresholds.

Its ramps are independent, so they can run side by side (``workers`` processes).

Variants of the thin-layer ramp, each changing one thing from the base: the
run behind the threshold claims (``params["thin_base"]``: the preset's size,
preparation and ramp at the relax pressure) when the workflow passes it, else
the scale's own thin layer; compacted preparation, seed 0:

- ``seed``: the base with other seeds (new preparation each) -> the spread;
- ``presheared``: the preparation first sheared through one full up-down
  cycle of the base ramp (engine-driven from the preparation checkpoint);
- ``step``: a finer (or coarser) delta step;
- ``settle``: a longer settle time per step;
- ``dt``: the base ramp of the first seeds again at the time step x ``dt_factors``
  (scale key, optional), from the same preparation: a paired test of the time
  step on the thresholds themselves.

Rows: sigma_1, sigma_2, the jumps of gamma_dot and rho at yield, and the
intermittent steps (flow that re-jams within a step, counted by the reduction's
flow_state and reported as its own outcome).  Reference: the mean over the
base seeds; the ``seed spread`` rows give their standard deviation.
"""

import math
import os

import numpy as np

from grainflow.study import pipeline, thin_fits
from grainflow.study.common import Cost, Table, contact_material, log, measure

PARAM_COLUMNS = {"variant": "base, seed, presheared, step or settle",
                 "seed": "seed of the preparation and ramp",
                 "delta_step": "ramp step of delta = sigma/P",
                 "settle_time": "settle time per ramp step (sqrt(d/g))",
                 "preparation": "compacted or presheared",
                 "dt": "time step of the ramp (sqrt(d/g))"}
OBSERVABLES = ("sigma_1", "sigma_2", "gamma_dot_jump", "rho_jump")


def preshear(prep, out, ramp, P, material, engine):
    """Shear a prepared layer through one up-down cycle of ``ramp``; checkpoint to ``out``.

    Plate controls as the thin ramp (bottom: -F, y fixed; top: +F, load P Lx),
    F = delta P Lx for every delta of the ramp, each held settle + sample time.
    Returns (out, Cost).
    """
    from grainflow.dem import PlateControl, Simulation
    from grainflow.scenes.protocols import ramp_deltas

    sim = Simulation.from_checkpoint(prep)
    Lx = sim.state.Lx
    per = pipeline.steps_of(ramp["settle_time"] + ramp["sample_time"], sim.settings.dt)
    deltas = ramp_deltas(ramp)
    cost = Cost()
    with measure(cost, float(sim.n) * per * len(deltas)):
        for delta, _ in deltas:
            F = delta * P * Lx
            sim.set_plate(1, PlateControl("force", -F, y_mode="fixed"))
            sim.set_plate(2, PlateControl("force", F, y_mode="load", y_value=P * Lx))
            sim.run(per)
    sim.checkpoint(out)
    return out, cost


def intermittent_steps(reduced):
    """Number of ramp steps whose flow_state is 'intermittent'."""
    import xarray as xr

    with xr.open_dataset(reduced) as ds:
        return int(np.sum(ds["flow_state"].values.astype(str) == "intermittent"))


def _map(func, tasks, workers):
    """``[func(t) for t in tasks]``, in ``workers`` processes when more than one (each
    task runs its own simulations, so the results do not depend on ``workers``)."""
    if workers <= 1 or len(tasks) <= 1:
        return [func(t) for t in tasks]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from grainflow.dem import warm_cache

    # spawn: a fresh interpreter per worker (a forked Numba thread pool can hang); each
    # loads the compiled kernels before its first task, outside the tasks' timed costs
    with ProcessPoolExecutor(min(workers, len(tasks)), mp_context=multiprocessing.get_context("spawn"),
                             initializer=warm_cache, initargs=(False,)) as pool:
        return list(pool.map(func, tasks))


def _prepare(task):
    """The compacted preparation of one seed: (path, Cost)."""
    (base, geometry, cfg, engine, P, workdir), seed = task
    return pipeline.prepare_thin(workdir, f"protocol_s{seed}", geometry, cfg, engine, base["prep_time"], seed)


def _ramp(task):
    """One variant's ramp from its seed's preparation, reduced and fitted: the row tuple of
    :func:`run`."""
    (base, geometry, cfg, engine, P, workdir), (variant, seed, step, settle, preparation, dt_factor), \
        (prep, cost) = task
    tag = f"protocol_{variant}_{seed}_{step:g}_{settle:g}" + (f"_dt{dt_factor:g}" if dt_factor != 1.0 else "")
    run_engine = pipeline.engine_section(engine, dt=engine["dt"] * dt_factor)
    ramp = {**base, "delta_step": step, "settle_time": settle}
    if preparation == "presheared":
        prep, pre_cost = preshear(prep, os.path.join(workdir, f"{tag}_prep.npz"),
                                  pipeline.ramp_protocol(base), P, cfg, engine)
        cost = cost + pre_cost
    traj, ramp_cost = pipeline.ramp_thin(workdir, tag, prep, geometry, cfg, run_engine,
                                         pipeline.ramp_protocol(ramp), seed)
    reduced = pipeline.reduce_thin(traj)
    res = thin_fits.thin_constants(reduced, P, workdir, tag, OBSERVABLES)
    n_int = intermittent_steps(reduced)
    log(f"protocol {variant} seed {seed} step {step:g} settle {settle:g} {preparation} "
        f"dt {run_engine['dt']:.4g}: "
        + ", ".join(f"{o} = {res[o][0]:.4g}" for o in OBSERVABLES) + f", intermittent {n_int}")
    return variant, seed, step, settle, preparation, res, n_int, cost + ramp_cost, run_engine["dt"]


def run(params, scale, workdir, workers=1):
    """Measure the protocol knob; returns a :class:`Table`.  workers: processes that run
    the preparations, then the ramps, side by side (results do not depend on it; each
    row's cost is its own process's CPU time)."""
    table = Table("protocol", PARAM_COLUMNS)
    # the base is the run behind the threshold claims when the workflow gives it
    # (so the seed spread is that run's), else the scale's own thin layer
    base = dict(params.get("thin_base") or scale["thin"])
    base_source = "thin_base (the claims' run)" if params.get("thin_base") else "study scale"
    P = base["P"]
    cfg = contact_material(params["material"]["thin"])
    poly = params["material"]["thin"]["polydispersity"]
    geometry = pipeline.thin_geometry(base["n_grains"], base["Lx"], base["Ly"], P, poly)
    engine = pipeline.engine_section(params["engine"])
    seeds = [params["seed"] + k for k in range(int(scale["seeds"]))]
    variants = [("base" if k == 0 else "seed", s, base["delta_step"], base["settle_time"], "compacted", 1.0)
                for k, s in enumerate(seeds)]
    for step in scale["delta_steps"]:
        if not math.isclose(step, base["delta_step"]):
            variants.append(("step", seeds[0], step, base["settle_time"], "compacted", 1.0))
    for f in scale["settle_factors"]:
        if not math.isclose(f, 1.0):
            variants.append(("settle", seeds[0], base["delta_step"], base["settle_time"] * f,
                             "compacted", 1.0))
    variants.append(("presheared", seeds[0], base["delta_step"], base["settle_time"], "presheared", 1.0))
    for f in scale.get("dt_factors", ()):
        variants += [("dt", s, base["delta_step"], base["settle_time"], "compacted", float(f))
                     for s in seeds[:int(scale.get("dt_seeds", 1))]]
    setup = (base, geometry, cfg, engine, P, workdir)
    seeds_used = list(dict.fromkeys(v[1] for v in variants))
    preps = dict(zip(seeds_used, _map(_prepare, [(setup, s) for s in seeds_used], workers)))
    results = _map(_ramp, [(setup, v, preps[v[1]]) for v in variants], workers)
    base_runs = [r for r in results if r[0] in ("base", "seed")]
    ref = {o: float(np.nanmean([r[5][o][0] for r in base_runs])) if any(
        math.isfinite(r[5][o][0]) for r in base_runs) else math.nan for o in OBSERVABLES}
    table.notes.update(base=base, base_source=base_source, claims_protocol=bool(params.get("thin_base")),
                       reference="mean over the base seeds", seeds=seeds)
    for variant, seed, step, settle, preparation, res, n_int, cost, dt in results:
        cols = dict(variant=variant, seed=seed, delta_step=step, settle_time=settle,
                    preparation=preparation, cost=cost, dt=dt)
        label = f"{variant} s{seed} d{step:g} t{settle:g}" + (f" dt{dt:.4g}" if variant == "dt" else "")
        for obs in OBSERVABLES:
            v, se, units, outcome = res[obs]
            table.add(setting=label, observable=obs, units=units, value=v, stderr=se,
                      reference=ref[obs], outcome=outcome, **cols)
        table.add(setting=label, observable="intermittent_steps", units="1", value=n_int,
                  outcome="intermittent" if n_int else "ok", **cols)
    for obs in OBSERVABLES:
        vals = np.array([r[5][obs][0] for r in base_runs], float)
        vals = vals[np.isfinite(vals)]
        spread = float(np.std(vals, ddof=1)) if vals.size > 1 else math.nan
        table.add(setting="seed spread", observable=obs + "_seed_spread", units=base_runs[0][5][obs][2],
                  value=spread, outcome=f"{vals.size} seeds", variant="seed", seed=-1,
                  delta_step=base["delta_step"], settle_time=base["settle_time"],
                  preparation="compacted", dt=engine["dt"],
                  cost=sum((r[7] for r in base_runs), Cost()))
    return table
