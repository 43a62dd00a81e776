"""Knob ``timestep``: dt from t_c/10 to t_c/200 for both integrators.

Three measurements per (integrator, dt = t_c / ratio), t_c the collision time
of the mean pair (m_e = 1/2):

- two-disk head-on collision of the thin material with the normal force
  unclamped (so the analytic t_c = pi/omega and e = exp(-gamma_n t_c) hold
  exactly), averaged over four touch phases: errors of e and t_c;
- energy drift of an elastic frictionless gas (gamma_n = 0, mu = 0) between
  fixed rough plates: relative change and largest excursion of the total energy;
- a short thin-layer measurement at one delta above yield (one ramp step from a
  shared preparation, reduced by ``grainflow reduce thin``): layer-averaged rho,
  gamma_dot and -sigma^f_yx against the same integrator at the finest dt.
  A dt the engine refuses (dt > t_c/10 of the layer's lightest pair) is a row
  with outcome ``refused: ...``; one it warns about (dt > t_c/20 of the
  lightest pair: t_c/20 of the mean pair is t_c/18 of the lightest at
  polydispersity 0.2) has outcome ``warned: ...`` and is never recommended.
"""

import math
import warnings

from grainflow.study import collision, pipeline
from grainflow.study.common import Cost, Table, contact_material, log

PARAM_COLUMNS = {
    "integrator": "verlet or gear",
    "dt_ratio": "t_c / dt, t_c of the mean pair of the material of the row",
    "dt": "time step (sqrt(d/g))",
    "part": "collision (two disks), drift (elastic gas), or thin (layer probe)",
}

#: (reduced variable, observable name, units) of the thin-layer probe
PROBE_OBSERVABLES = (("rho", "thin_rho", "1"), ("gamma_dot", "thin_gamma_dot", "sqrt(g/d)"),
                     ("sigma_f_yx", "thin_minus_sigma_f_yx", "m g / d (force per length)"))


def run(params, scale, workdir):
    """Measure the timestep knob; returns a :class:`Table`."""
    from grainflow.dem import Material, material_from_config

    table = Table("timestep", PARAM_COLUMNS)
    thin_cfg = contact_material(params["material"]["thin"])
    mat = material_from_config({**thin_cfg, "clamp_fn": False})
    t_c, e_ref = collision.analytic_collision(mat)
    t_c_engine = mat.collision_time()
    table.notes.update(collision_material=mat.to_dict(), t_c=t_c, e=e_ref,
                       phases=list(collision.PHASES), approach_speed=collision.APPROACH_SPEED)
    for integ in scale["integrators"]:
        for ratio in scale["ratios"]:
            dt = t_c_engine / ratio
            r = collision.collision_errors(mat, dt, integ)
            nph = math.sqrt(len(collision.PHASES))
            common = dict(integrator=integ, dt_ratio=ratio, dt=dt, part="collision", cost=r["cost"])
            table.add(setting=f"{integ} tc/{ratio}", observable="collision_e", units="1",
                      value=r["e"], reference=e_ref, stderr=r["e_spread"] / nph, **common)
            table.add(setting=f"{integ} tc/{ratio}", observable="collision_t_c", units="sqrt(d/g)",
                      value=r["t_c"], reference=t_c, stderr=r["t_c_spread"] / nph, **common)
            log(f"collision {integ} t_c/{ratio}: e = {r['e']:.6f} (analytic {e_ref:.6f}), "
                f"t_c = {r['t_c']:.6g} (analytic {t_c:.6g})")

    drift = scale["drift"]
    elastic = Material(k_n=mat.k_n, gamma_n=0.0, mu=0.0)
    table.notes["drift"] = {**drift, "material": elastic.to_dict()}
    for integ in scale["integrators"]:
        for ratio in scale["ratios"]:
            dt = elastic.collision_time() / ratio
            r = collision.energy_drift(dt, integ, drift["n_grains"], drift["Lx"], drift["Ly"],
                                       drift["time"], drift["v_rms"], params["seed"], k_n=mat.k_n)
            common = dict(integrator=integ, dt_ratio=ratio, dt=dt, part="drift", cost=r["cost"])
            table.add(setting=f"{integ} tc/{ratio}", observable="energy_drift", units="1",
                      value=r["drift"], reference=0.0, rel_error=abs(r["drift"]), **common)
            table.add(setting=f"{integ} tc/{ratio}", observable="energy_max_deviation", units="1",
                      value=r["max_dev"], reference=0.0, rel_error=r["max_dev"], **common)
            log(f"drift {integ} t_c/{ratio}: {r['drift']:.3g} (max {r['max_dev']:.3g})")

    probe_rows(table, params, scale, workdir, material_cfg=thin_cfg)
    return table


def probe_rows(table, params, scale, workdir, material_cfg):
    """Thin-layer probe at every (integrator, ratio in probe_ratios); rows against the finest dt."""
    from grainflow.dem import material_from_config

    probe = scale["probe"]
    poly = params["material"]["thin"]["polydispersity"]
    mat = material_from_config(material_cfg)
    t_c = mat.collision_time()
    geometry = pipeline.thin_geometry(probe["n_grains"], probe["Lx"], probe["Ly"], probe["P"], poly)
    prep_engine = pipeline.engine_section(params["engine"])
    prep, prep_cost = pipeline.prepare_thin(workdir, "timestep", geometry, material_cfg, prep_engine,
                                            probe["prep_time"], params["seed"])
    table.notes["probe"] = {**probe, "preparation_cpu_s": prep_cost.cpu_s,
                            "note": "each dt restarts from the shared preparation (contact history "
                                    "reset), settles, then averages"}
    for integ in scale["integrators"]:
        results = {}
        for ratio in sorted(scale["probe_ratios"]):
            dt = t_c / ratio
            engine = pipeline.engine_section(params["engine"], integrator=integ, dt=dt)
            try:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always", UserWarning)
                    res, cost = pipeline.run_probe(workdir, f"timestep_{integ}_{ratio}", prep, probe,
                                                   material_cfg, engine, params["seed"], poly)
                outcome = "ok" if res["flow_state"] == "flowing" else res["flow_state"]
                warned = [str(w.message) for w in caught if "t_c/20" in str(w.message)]
                if warned:
                    outcome = f"warned: {warned[0]}"
                results[ratio] = (res, cost, outcome)
            except (ValueError, RuntimeError) as err:
                results[ratio] = (None, Cost(), f"refused: {err}")
            log(f"probe {integ} t_c/{ratio}: {results[ratio][2]}")
        measured = [r for r in results if results[r][0] is not None]
        finest = max(measured) if measured else None
        for ratio, (res, cost, outcome) in sorted(results.items()):
            common = dict(integrator=integ, dt_ratio=ratio, dt=t_c / ratio, part="thin", cost=cost,
                          outcome=outcome)
            for var, obs, units in PROBE_OBSERVABLES:
                if res is None:
                    table.add(setting=f"{integ} tc/{ratio}", observable=obs, units=units,
                              value=math.nan, **common)
                    continue
                v, se = res[var]
                ref = results[finest][0][var][0]
                table.add(setting=f"{integ} tc/{ratio}", observable=obs, units=units, value=v,
                          stderr=se, reference=ref, **common)
    return table

