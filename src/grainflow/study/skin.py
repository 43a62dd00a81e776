"""Knob ``skin``: the neighbour-list skin changes the cost, never the result.

From one prepared thin layer, sheared at delta above yield (flowing, so the
list is rebuilt often), each skin runs the same steps from the same state.
Rows: CPU time per particle-step and rebuild count (cost), and the largest
difference of grain positions and velocities from the reference skin after
``COMPARE_STEPS`` steps (round-off only: must be ~0), and after the whole run
(``max_position_difference_end``: a chaotic flow amplifies round-off, so this
one grows with the run length and measures chaos, not an error of the list).
"""

import warnings

import numpy as np

from grainflow.study import pipeline
from grainflow.study.common import Cost, Table, contact_material, log, measure

PARAM_COLUMNS = {"skin": "Verlet skin of the neighbour list (d)",
                 "steps": "time steps run for the cost (and compare_steps for the comparison)"}
#: steps after which trajectories of different skins are compared
COMPARE_STEPS = 200
#: shear of the comparison (above yield: delta_1 ~ 0.315 at P = 40)
DELTA = 0.4


def sheared_simulation(state, material, engine, skin, P, delta):
    """A Simulation of a prepared thin layer with the ramp's plate controls at ``delta``.

    state: grainflow.dem.State of the preparation; bottom plate fixed in y and
    pulled by -F, top plate loaded with P Lx and pulled by +F, F = delta P Lx.
    """
    from grainflow.dem import EngineSettings, PlateControl, Simulation

    F = delta * P * state.Lx
    settings = EngineSettings(dt=engine["dt"], integrator=engine["integrator"], skin=skin,
                              threads=1, gravity=0.0, max_overlap=engine.get("max_overlap", 0.1))
    plates = {1: PlateControl("force", -F, y_mode="fixed"),
              2: PlateControl("force", F, y_mode="load", y_value=P * state.Lx)}
    return Simulation(state, material, settings, plates=plates)


def trajectories_for_skins(state, material, engine, skins, steps, P=40.0, delta=DELTA):
    """Run the same sheared layer with each skin; returns {skin: (Sample, Cost, rebuilds)}."""
    out = {}
    for skin in skins:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            sim = sheared_simulation(state.copy(), material, engine, skin, P, delta)
        cost = Cost()
        with measure(cost, float(state.n) * steps):
            sim.run(steps)
        out[skin] = (sim.sample(contacts=False), cost, sim.n_rebuilds)
    return out


def max_difference(a, b, Lx):
    """Largest |position| (minimum image in x) and |velocity| difference of two Samples."""
    dx = a.x - b.x
    dx -= Lx * np.round(dx / Lx)
    dpos = float(np.max(np.hypot(dx, a.y - b.y)))
    dvel = float(np.max(np.hypot(a.vx - b.vx, a.vy - b.vy)))
    return dpos, dvel


def run(params, scale, workdir):
    """Measure the skin knob; returns a :class:`Table`."""
    from grainflow.dem import Simulation, material_from_config

    table = Table("skin", PARAM_COLUMNS)
    cfg = contact_material(params["material"]["thin"])
    poly = params["material"]["thin"]["polydispersity"]
    Ly = scale["n_grains"] / scale["Lx"]
    geometry = pipeline.thin_geometry(scale["n_grains"], scale["Lx"], Ly, 40.0, poly)
    engine = pipeline.engine_section(params["engine"])
    prep, _ = pipeline.prepare_thin(workdir, "skin", geometry, cfg, engine, scale["prep_time"],
                                    params["seed"])
    state = Simulation.from_checkpoint(prep).state
    material = material_from_config(cfg)
    skins = tuple(scale["skins"])
    ref_skin = skins[len(skins) // 2]
    early = trajectories_for_skins(state, material, engine, skins, COMPARE_STEPS)
    full = trajectories_for_skins(state, material, engine, skins, scale["steps"])
    table.notes.update(reference_skin=ref_skin, compare_steps=COMPARE_STEPS, delta=DELTA, P=40.0,
                       engine=engine, n_grains=state.n)
    ref_sample = early[ref_skin][0]
    for skin in skins:
        sample, cost, rebuilds = full[skin]
        per = cost.cpu_s / cost.particle_steps
        dpos, dvel = max_difference(early[skin][0], ref_sample, state.Lx)
        setting = f"skin {skin:g}"
        common = dict(skin=skin, steps=scale["steps"], cost=cost)
        table.add(setting=setting, observable="cpu_s_per_particle_step", units="s", value=per,
                  reference=full[ref_skin][1].cpu_s / full[ref_skin][1].particle_steps, **common)
        table.add(setting=setting, observable="rebuilds_per_1000_steps", units="1",
                  value=1000.0 * rebuilds / scale["steps"], **common)
        early_common = dict(skin=skin, steps=COMPARE_STEPS, cost=early[skin][1])
        table.add(setting=setting, observable="max_position_difference", units="d", value=dpos,
                  reference=0.0, rel_error=dpos, **early_common)
        table.add(setting=setting, observable="max_velocity_difference", units="sqrt(g d)",
                  value=dvel, reference=0.0, rel_error=dvel, **early_common)
        dpos_end, dvel_end = max_difference(sample, full[ref_skin][0], state.Lx)
        table.add(setting=setting, observable="max_position_difference_end", units="d",
                  value=dpos_end, reference=0.0, rel_error=dpos_end, **common)
        log(f"skin {skin}: {per * 1e6:.3f} us per particle-step, {rebuilds} rebuilds, "
            f"max |dx| = {dpos:.3g}, |dv| = {dvel:.3g} after {COMPARE_STEPS} steps, "
            f"|dx| = {dpos_end:.3g} after {scale['steps']}")
    return table
