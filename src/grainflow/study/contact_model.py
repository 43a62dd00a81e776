"""Knob ``contact_model``: the F_n clamp and the two readings of the deep material.

Variants (docs/physics.md sections 2-3): the thin material (e = 0.92), the deep
material read by its restitution (e = 0.82, gamma_n derived: the project's
default) and by its printed gamma_n = 16.7 (then e = 0.92), each with the
normal-force clamp on and off.  For each variant:

- a head-on collision of two mean disks at the preset's dt and integrator:
  measured e and t_c against the analytic values of that law (the clamped law
  has its own analytic solution, :func:`collision.analytic_collision`);
- a short thin-layer measurement at one delta above yield (layer rho,
  gamma_dot, -sigma^f_yx) against the family's default (thin: clamp on; deep:
  e = 0.82, clamp on), so ``error`` is the effect of the change.
"""

import math

from grainflow.study import collision, pipeline
from grainflow.study.common import Table, contact_material, log
from grainflow.study.timestep import PROBE_OBSERVABLES

PARAM_COLUMNS = {"family": "thin or deep material set", "reading": "e (restitution given) or "
                 "gamma_n (damping given)", "clamp_fn": "normal force clamped at 0",
                 "gamma_n": "damping rate of the variant (1/sqrt(d/g))",
                 "e_mean_pair": "analytic restitution of the unclamped law, mean pair"}


def variants(materials):
    """(family, reading, clamp, contact config) of every variant."""
    thin = contact_material(materials["thin"])
    deep = contact_material(materials["deep"])
    deep_e = {k: v for k, v in deep.items() if k != "gamma_n"}
    if "e" not in deep_e:
        deep_e["e"] = 0.82  # Table 1's printed restitution
    deep_g = {k: v for k, v in deep.items() if k != "e"}
    deep_g.setdefault("gamma_n", 16.7)  # Table 1's printed damping
    out = []
    for family, reading, cfg in (("thin", "e" if "e" in thin else "gamma_n", thin),
                                 ("deep", "e", deep_e), ("deep", "gamma_n", deep_g)):
        for clamp in (True, False):
            out.append((family, reading, clamp, {**cfg, "clamp_fn": clamp}))
    return out


def run(params, scale, workdir):
    """Measure the contact_model knob; returns a :class:`Table`."""
    from grainflow.dem import material_from_config

    table = Table("contact_model", PARAM_COLUMNS)
    engine = pipeline.engine_section(params["engine"])
    probe = scale["probe"]
    poly = params["material"]["thin"]["polydispersity"]
    geometry = pipeline.thin_geometry(probe["n_grains"], probe["Lx"], probe["Ly"], probe["P"], poly)
    # one preparation with the thin material; every variant restarts from it
    prep, _ = pipeline.prepare_thin(workdir, "contact", geometry,
                                    contact_material(params["material"]["thin"]), engine,
                                    probe["prep_time"], params["seed"])
    measured = []
    for family, reading, clamp, cfg in variants(params["material"]):
        mat = material_from_config(cfg)
        t_ref, e_ref = collision.analytic_collision(mat)
        col = collision.collision_errors(mat, engine["dt"], engine["integrator"])
        res, cost = pipeline.run_probe(workdir, f"contact_{family}_{reading}_{int(clamp)}", prep,
                                       probe, cfg, engine, params["seed"], poly)
        measured.append((family, reading, clamp, mat, (t_ref, e_ref), col, res, cost))
        log(f"contact {family}/{reading}/clamp={clamp}: gamma_n = {mat.gamma_n:.4g}, "
            f"e = {col['e']:.4f} (analytic {e_ref:.4f}), rho = {res['rho'][0]:.3g}, "
            f"gamma_dot = {res['gamma_dot'][0]:.3g}")
    defaults = {("thin", True): None, ("deep", True): None}
    for family, reading, clamp, mat, ana, col, res, cost in measured:
        if clamp and (family == "thin" or reading == "e"):
            defaults[(family, True)] = res
    table.notes.update(probe=probe, engine=engine,
                       reference_thin="each family's default: thin clamp on; deep e = 0.82 clamp on")
    for family, reading, clamp, mat, (t_ref, e_ref), col, res, cost in measured:
        label = f"{family} {reading} clamp={'on' if clamp else 'off'}"
        cols = dict(family=family, reading=reading, clamp_fn=clamp, gamma_n=mat.gamma_n,
                    e_mean_pair=mat.restitution())
        nph = math.sqrt(len(collision.PHASES))
        table.add(setting=label, observable="collision_e", units="1", value=col["e"],
                  reference=e_ref, stderr=col["e_spread"] / nph, cost=col["cost"], **cols)
        table.add(setting=label, observable="collision_t_c", units="sqrt(d/g)", value=col["t_c"],
                  reference=t_ref, stderr=col["t_c_spread"] / nph, cost=col["cost"], **cols)
        ref = defaults[(family, True)]
        outcome = "ok" if res["flow_state"] == "flowing" else res["flow_state"]
        for var, obs, units in PROBE_OBSERVABLES:
            v, se = res[var]
            table.add(setting=label, observable=obs, units=units, value=v, stderr=se,
                      reference=ref[var][0], cost=cost, outcome=outcome, **cols)
    return table
