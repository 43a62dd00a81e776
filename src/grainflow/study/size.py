"""Knob ``size``: finite-size shift of the yield thresholds with L_x.

The thin layer at P = 40 with the paper's density (one grain per unit area,
height ~ 10 d) at several L_x (24, 50, 100 for quick/paper: L_x must be a
multiple of the plate grain diameter 2, so the paper-like 25 becomes 24), each
prepared and ramped with the same protocol; sigma_1, sigma_2 and the jumps at
yield against the largest L_x.  Cost = preparation + ramp.
"""

from grainflow.study import pipeline, thin_fits
from grainflow.study.common import Table, contact_material, log

PARAM_COLUMNS = {"Lx": "periodic length of the layer (d)", "n_grains": "free grains"}
OBSERVABLES = ("sigma_1", "sigma_2", "gamma_dot_jump", "rho_jump")


def run(params, scale, workdir):
    """Measure the size knob; returns a :class:`Table`."""
    table = Table("size", PARAM_COLUMNS)
    thin = scale["thin"]
    height = thin["Ly"]
    cfg = contact_material(params["material"]["thin"])
    poly = params["material"]["thin"]["polydispersity"]
    engine = pipeline.engine_section(params["engine"])
    results = {}
    for Lx in sorted(scale["Lxs"]):
        n = int(round(Lx * height))
        geometry = pipeline.thin_geometry(n, Lx, height, thin["P"], poly)
        tag = f"size_L{Lx:g}"
        prep, cost = pipeline.prepare_thin(workdir, tag, geometry, cfg, engine, thin["prep_time"],
                                           params["seed"])
        traj, ramp_cost = pipeline.ramp_thin(workdir, tag, prep, geometry, cfg, engine,
                                             pipeline.ramp_protocol(thin), params["seed"])
        reduced = pipeline.reduce_thin(traj)
        results[Lx] = (n, thin_fits.thin_constants(reduced, thin["P"], workdir, tag, OBSERVABLES),
                       cost + ramp_cost)
        log(f"size Lx = {Lx:g}: " + ", ".join(f"{o} = {results[Lx][1][o][0]:.4g}" for o in OBSERVABLES))
    ref_L = max(results)
    ref = results[ref_L][1]
    table.notes.update(reference_Lx=ref_L, thin=thin, height=height)
    for Lx, (n, res, cost) in results.items():
        for obs in OBSERVABLES:
            v, se, units, outcome = res[obs]
            table.add(setting=f"Lx {Lx:g}", observable=obs, units=units, value=v, stderr=se,
                      reference=ref[obs][0], outcome=outcome, cost=cost, Lx=float(Lx), n_grains=n)
    return table
