"""Knob ``extremes``: what was tried at the edges of the model, and what happened.

Not a speed-accuracy trade: one row per (case, observable), where ``outcome``
is ``works`` (the numbers are the measurement), ``refused: <message>`` (the
engine, the scene checks or the theory refused the setting; the message is
theirs and says why and what is allowed) or ``blow-up: <message>`` (the engine
stopped a run that had started).  The cases (docs/physics.md, DESIGN.md "Extremes"):

- time step: a thin layer at dt = t_c/10 of the layer's lightest pair (the
  engine's stability limit) against the same layer at the preset's dt, and
  1.2 times that limit (refused by the engine);
- restitution: e = 1 and e = 0.05 (a two-disk collision at the preset's dt,
  against the analytic e and t_c of the law, :mod:`grainflow.study.collision`,
  and the layer), an overdamped gamma_n and e = 0 (refused);
- friction: mu = 0 (the tangential force must vanish) and mu = 100;
- pressure: compacted, unsheared layers at P = 1, 10, 100, 1000 (mean and
  largest overlap F_n / k_n per mean diameter d against the estimate P / k_n)
  and a pressure beyond the soft-contact limit of the scene checks
  (:func:`grainflow.scenes.config.check_soft_contact_pressure`, refused);
- the layer driven far above yield (delta = 3: no steady state exists, the
  plates accelerate, the layer dilates; measured over a short window, then
  driven on until the engine stops it) and far below (delta = 0.05, jammed);
- continuum solver of [GL1] (:mod:`grainflow.theory.continuum`): rho -> 0
  (delta up to 3 at the top), rho -> 1 (delta below delta_* everywhere),
  D -> 0, large D, and D < 0 (refused); the constitutive q(rho) at rho = 0, 1
  and outside [0, 1] (refused);
- G(nu) (:mod:`grainflow.theory.kinetic`) at nu -> 0, near, at and beyond
  nu_c, and Carnahan-Starling beyond nu = 1 (refused).

Every thin layer restarts from one preparation at the scale's P (the pressure
cases prepare their own), through the project's own ``grainflow simulate |
reduce`` steps (:mod:`grainflow.study.pipeline`); layer observables are layer
averages over the bulk, contact observables come from the trajectory's
contacts (F_n, F_t, stuck flags of every recorded frame).
"""

import math
import warnings

import numpy as np

from grainflow.scenes.config import max_stable_dt
from grainflow.study import collision, pipeline
from grainflow.study.common import Cost, Table, contact_material, log, measure

PARAM_COLUMNS = {
    "case": "what was tried, short (the row's setting is the same label)",
    "group": "family of the case: dt, restitution, friction, pressure, layer, continuum, "
             "constitutive, correlation",
    "tried": "what was set up, in words",
    "state": "flow state of the layer where one was run (jammed, flowing, intermittent), else empty",
    "warnings": "the engine's warnings during the case (e.g. dt above t_c/20), else empty",
}
WORKS = "works"
#: the continuum cases: bed height (d), nodes, time step, tolerance, longest time
CONTINUUM = {"H": 40.0, "N": 64, "dt": 0.5, "tol": 1e-8, "max_time": 1e5}

FORCE = "m g / d (force per length)"
RATE = "sqrt(g/d)"
#: (key of the layer result, observable, units) of every layer case
LAYER_OBSERVABLES = (("rho", "rho", "1"), ("gamma_dot", "gamma_dot", RATE), ("nu", "nu", "1"),
                     ("T", "T", "g d"), ("sigma_f_yx", "minus_sigma_f_yx", FORCE))


def _outcome(err):
    """``refused: msg`` for a refusal, ``blow-up: msg`` for an engine stop."""
    from grainflow.dem import BlowUpError

    msg = " ".join(str(err).split())
    return f"blow-up: {msg}" if isinstance(err, BlowUpError) else f"refused: {msg}"


def contact_stats(traj, k_n):
    """Contact statistics over every recorded frame of a trajectory.

    Returns {mean_overlap, max_overlap (F_n / k_n, d), max_abs_ft,
    sliding_fraction (contacts not stuck), n_contacts}.
    """
    from grainflow.io.trajectory import iter_frames

    fn, ft, stuck = [], [], []
    for block in iter_frames(traj):
        fn.append(np.asarray(block["contact_fn"].values, float))
        ft.append(np.asarray(block["contact_ft"].values, float))
        stuck.append(np.asarray(block["contact_stuck"].values, bool))
    fn, ft, stuck = (np.concatenate(a) if a else np.zeros(0) for a in (fn, ft, stuck))
    if fn.size == 0:
        return {"mean_overlap": math.nan, "max_overlap": math.nan, "max_abs_ft": math.nan,
                "sliding_fraction": math.nan, "n_contacts": 0}
    return {"mean_overlap": float(fn.mean() / k_n), "max_overlap": float(fn.max() / k_n),
            "max_abs_ft": float(np.abs(ft).max()), "sliding_fraction": float(1.0 - stuck.mean()),
            "n_contacts": int(fn.size)}


class _Cases:
    """The table under construction and what the cases share."""

    def __init__(self, params, scale, workdir):
        from grainflow.dem import material_from_config

        self.params, self.scale, self.workdir = params, scale, workdir
        self.table = Table("extremes", PARAM_COLUMNS)
        self.thin = contact_material(params["material"]["thin"])
        self.poly = params["material"]["thin"]["polydispersity"]
        self.material = material_from_config(self.thin)
        self.k_n = self.material.k_n
        self.engine = pipeline.engine_section(params["engine"])
        self.seed = params["seed"]
        self._prep = None
        self.baseline = None

    # ----------------------------------------------------------------- rows
    def add(self, case, group, tried, observable, units, value, reference=math.nan, stderr=math.nan,
            cost=None, outcome=WORKS, state="", warned=""):
        self.table.add(setting=case, observable=observable, units=units, value=value,
                       reference=reference, stderr=stderr, cost=cost, outcome=outcome, case=case,
                       group=group, tried=tried, state=state, warnings=warned)

    def refused(self, case, group, tried, observable, units, err, cost=None):
        outcome = _outcome(err)
        self.add(case, group, tried, observable, units, math.nan, cost=cost, outcome=outcome)
        log(f"extremes {case}: {outcome}")

    # ----------------------------------------------------------- the layer
    def geometry(self, P):
        s = self.scale
        return pipeline.thin_geometry(s["n_grains"], s["Lx"], s["n_grains"] / s["Lx"], P, self.poly)

    def prep(self):
        """The shared preparation at the scale's P (thin material, preset engine)."""
        if self._prep is None:
            s = self.scale
            self._prep = pipeline.prepare_thin(self.workdir, "extremes", self.geometry(s["P"]),
                                               self.thin, self.engine, s["prep_time"], self.seed)
        return self._prep

    def layer(self, name, delta, settle, sample, material=None, engine=None, prep=None, P=None):
        """One ramp step at ``delta`` from a preparation, reduced; returns (result, Cost).

        result: the layer averages of :func:`pipeline.layer_probe` ({name: (value, se)},
        flow_state), u_top and :func:`contact_stats`.  ValueError / BlowUpError propagate.
        """
        import xarray as xr

        s = self.scale
        P = s["P"] if P is None else P
        material = self.thin if material is None else material
        engine = self.engine if engine is None else engine
        if prep is None:
            prep, _ = self.prep()
        probe = {"delta": delta, "settle_time": settle, "sample_time": sample,
                 "sample_interval": s["sample_interval"]}
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", UserWarning)
            traj, cost = pipeline.ramp_thin(self.workdir, f"extremes_{name}", prep,
                                            self.geometry(P), material, engine,
                                            pipeline.probe_protocol(probe), self.seed)
        reduced = pipeline.reduce_thin(traj)
        res = pipeline.layer_probe(reduced)
        with xr.open_dataset(reduced) as ds:
            res["u_top"] = (float(ds["u_top"].isel(step=-1)),
                            float(ds["u_top_se"].isel(step=-1)) if "u_top_se" in ds else math.nan)
        res.update(contact_stats(traj, material_k_n(material)))
        res["warnings"] = "; ".join(dict.fromkeys(" ".join(str(w.message).split()) for w in caught
                                                  if issubclass(w.category, UserWarning)))
        return res, cost

    def layer_rows(self, case, group, tried, res, cost, reference=None, extra=()):
        """Rows of a layer result (against ``reference``, another layer result, if given)."""
        state = res["flow_state"]
        for key, obs, units in LAYER_OBSERVABLES + tuple(extra):
            v, se = res[key]
            ref = reference[key][0] if reference is not None else math.nan
            self.add(case, group, tried, obs, units, v, reference=ref, stderr=se, cost=cost,
                     state=state, warned=res["warnings"])
        log(f"extremes {case}: " + ", ".join(f"{k} = {res[k][0]:.4g}" for k in
                                              ("rho", "gamma_dot", "nu", "T")) + f" ({state})")


def material_k_n(cfg):
    """k_n of a contact config (the project default 2e5 when not given)."""
    return float(cfg.get("k_n", 2e5))


def _with(cfg, **changes):
    """A contact config with ``changes``; giving e or gamma_n drops the other."""
    out = dict(cfg)
    if "e" in changes or "gamma_n" in changes:
        out.pop("e", None)
        out.pop("gamma_n", None)
    out.update(changes)
    return out


# ==================================================================== the cases

def timestep_cases(c):
    """Baseline at the preset's dt, dt at the stability limit, and past it."""
    s = c.scale
    delta = s["delta_flow"]
    base, cost = c.layer("baseline", delta, s["settle_time"], s["sample_time"])
    c.baseline = base
    tried = (f"thin layer of {s['n_grains']} grains, L_x = {s['Lx']:g}, P = {s['P']:g}, delta = "
             f"{delta:g} (above yield) for {s['settle_time']:g} + {s['sample_time']:g} sqrt(d/g), "
             f"preset {c.engine['integrator']} dt = {c.engine['dt']:g}: the reference of the layer cases")
    c.layer_rows("baseline (preset dt and material)", "dt", tried, base, cost)
    dt = max_stable_dt(c.material, c.poly)
    for tag, case, factor, tried in (
            ("dt_limit", "dt = t_c/10", 1.0,
             f"the baseline layer at dt = {dt:.4g} = t_c/10 of the lightest pair (d = "
             f"{1 - c.poly / 2:g}), the largest dt the engine accepts"),
            ("dt_past", "dt = 1.2 t_c/10", 1.2,
             f"the baseline layer at dt = {1.2 * dt:.4g} = 1.2 t_c/10 of the lightest pair")):
        try:
            res, cost = c.layer(tag, delta, s["settle_time"], s["sample_time"],
                                engine=pipeline.engine_section(c.engine, dt=factor * dt))
            c.layer_rows(case, "dt", tried, res, cost, reference=base)
        except (ValueError, RuntimeError) as err:
            c.refused(case, "dt", tried, "rho", "1", err)


def restitution_cases(c):
    """e -> 1, strong damping, an overdamped gamma_n and e = 0."""
    from grainflow.dem import material_from_config

    s = c.scale
    dt, integ = c.engine["dt"], c.engine["integrator"]
    nph = math.sqrt(len(collision.PHASES))
    for e, case in ((1.0, "e = 1"), (0.05, "e = 0.05 (strong damping)")):
        cfg = _with(c.thin, e=e)
        mat = material_from_config(cfg)
        t_ref, e_ref = collision.analytic_collision(mat)
        col = collision.collision_errors(mat, dt, integ)
        tried = (f"e = {e:g} (gamma_n = {mat.gamma_n:.4g}, F_n clamp "
                 f"{'on' if mat.clamp_fn else 'off'}): two-disk head-on collision at {integ} dt = "
                 f"{dt:g} (contact duration / {t_ref / dt:.0f}) against the analytic law, and the "
                 f"baseline layer with these contacts")
        c.add(case, "restitution", tried, "collision_e", "1", col["e"], reference=e_ref,
              stderr=col["e_spread"] / nph, cost=col["cost"])
        c.add(case, "restitution", tried, "collision_t_c", "sqrt(d/g)", col["t_c"], reference=t_ref,
              stderr=col["t_c_spread"] / nph, cost=col["cost"])
        log(f"extremes {case}: collision e = {col['e']:.5f} (analytic {e_ref:.5f}), "
            f"t_c = {col['t_c']:.5g} (analytic {t_ref:.5g})")
        try:
            res, cost = c.layer(f"e{e:g}", s["delta_flow"], s["settle_time"], s["sample_time"],
                                material=cfg)
            c.layer_rows(case, "restitution", tried, res, cost, reference=c.baseline)
        except (ValueError, RuntimeError) as err:
            c.refused(case, "restitution", tried, "rho", "1", err)
    limit = math.sqrt(c.k_n / 0.5)
    gamma = 1.05 * limit
    tried = (f"gamma_n = {gamma:.4g} = 1.05 sqrt(k_n/m_e) of the mean pair (m_e = 1/2): no "
             "collision time")
    try:
        material_from_config(_with(c.thin, gamma_n=gamma))
        c.add("overdamped gamma_n", "restitution", tried, "gamma_n", "sqrt(g/d)", gamma)
    except ValueError as err:
        c.refused("overdamped gamma_n", "restitution", tried, "collision_e", "1", err)
    tried = "e = 0 (perfectly inelastic: gamma_n infinite)"
    try:
        material_from_config(_with(c.thin, e=0.0))
        c.add("e = 0", "restitution", tried, "collision_e", "1", 0.0)
    except ValueError as err:
        c.refused("e = 0", "restitution", tried, "collision_e", "1", err)


def friction_cases(c):
    """mu = 0 (no tangential force) and mu = 100 (contacts practically never slide)."""
    s = c.scale
    extra = (("max_abs_ft", "max_abs_F_t", FORCE), ("sliding_fraction", "sliding_fraction", "1"))
    for mu, case in ((0.0, "mu = 0"), (100.0, "mu = 100")):
        tried = f"the baseline layer with mu = {mu:g} (delta = {s['delta_flow']:g})"
        try:
            res, cost = c.layer(f"mu{mu:g}", s["delta_flow"], s["settle_time"], s["sample_time"],
                                material=_with(c.thin, mu=mu))
        except (ValueError, RuntimeError) as err:
            c.refused(case, "friction", tried, "rho", "1", err)
            continue
        res = dict(res, max_abs_ft=(res["max_abs_ft"], math.nan),
                   sliding_fraction=(res["sliding_fraction"], math.nan))
        ref = dict(c.baseline, max_abs_ft=(0.0 if mu == 0 else math.nan, math.nan),
                   sliding_fraction=(math.nan, math.nan))
        c.layer_rows(case, "friction", tried, res, cost, reference=ref, extra=extra)


def pressure_cases(c):
    """Overlaps of unsheared layers at P = 1 ... 1000, and a P beyond the soft-contact limit.

    A pressure up to the scale's P is compacted from the loose layer at that P
    (for prep_time * sqrt(P_scale / P): the plate falls slower at low P); a higher
    one restarts from the shared preparation loaded with its P, since
    compacting the loose layer directly at P = 1000 slams the plate into it
    (overlaps past max_overlap = 0.1 at the tiny scale), which says nothing
    about the static overlaps.  Then each settles and is recorded at delta = 0.
    """
    from grainflow.scenes.config import MAX_MEAN_OVERLAP

    s = c.scale
    for P in s["pressures"]:
        case = f"P = {P:g}"
        slow = math.sqrt(max(1.0, s["P"] / P))
        if P <= s["P"]:
            how = f"compacted at P = {P:g} for {s['prep_time'] * slow:.3g} sqrt(d/g)"
        else:
            how = f"the shared preparation (compacted at P = {s['P']:g}) loaded with P = {P:g}"
        tried = (f"layer {how} (k_n = {c.k_n:g}), settled {s['pressure_settle'] * slow:.3g}, then "
                 f"recorded for {s['sample_time']:g} at delta = 0; overlap = F_n/k_n over all "
                 "contacts of the recorded frames, per mean diameter d")
        cost = Cost()
        try:
            prep = None
            if P < s["P"]:
                prep, cost = pipeline.prepare_thin(c.workdir, f"extremes_P{P:g}", c.geometry(P),
                                                   c.thin, c.engine, s["prep_time"] * slow, c.seed)
            res, run_cost = c.layer(f"P{P:g}", 0.0, s["pressure_settle"] * slow, s["sample_time"],
                                    P=P, prep=prep)
            cost = cost + run_cost
        except (ValueError, RuntimeError) as err:
            c.refused(case, "pressure", tried, "mean_overlap", "d", err, cost=cost)
            continue
        state = res["flow_state"]
        common = {"cost": cost, "state": state, "warned": res["warnings"]}
        c.add(case, "pressure", tried, "mean_overlap", "d", res["mean_overlap"], reference=P / c.k_n,
              **common)
        c.add(case, "pressure", tried, "max_overlap", "d", res["max_overlap"], **common)
        for key in ("nu", "rho", "gamma_dot"):
            c.add(case, "pressure", tried, key, "1" if key != "gamma_dot" else RATE, res[key][0],
                  stderr=res[key][1], **common)
        log(f"extremes {case}: mean overlap {res['mean_overlap']:.3g} d (P/k_n = {P / c.k_n:.3g}), "
            f"max {res['max_overlap']:.3g} d, nu = {res['nu'][0]:.4g}")
    P = 2.0 * MAX_MEAN_OVERLAP * c.k_n
    case = "P above the soft-contact limit"
    tried = (f"the shared preparation loaded with P = {P:g} = 2 x the limit P/k_n <= "
             f"{MAX_MEAN_OVERLAP:g} of the scene checks")
    try:
        res, cost = c.layer("Phigh", 0.0, s["pressure_settle"], s["sample_time"], P=P)
        c.add(case, "pressure", tried, "mean_overlap", "d", res["mean_overlap"],
              reference=P / c.k_n, cost=cost, state=res["flow_state"])
    except (ValueError, RuntimeError) as err:
        c.refused(case, "pressure", tried, "mean_overlap", "d", err)


def layer_cases(c):
    """The layer far above yield (short window, then driven on) and far below."""
    s = c.scale
    d_hi = s["delta_far_above"]
    extra = (("u_top", "u_top", "sqrt(g d)"),)
    case = f"delta = {d_hi:g} (far above yield)"
    tried = (f"the baseline preparation driven at delta = {d_hi:g}: no steady state (the plates "
             f"accelerate, the layer dilates); averaged over t = {s['far_above_settle']:g} to "
             f"{s['far_above_settle'] + s['far_above_sample']:g} after the drive starts")
    try:
        res, cost = c.layer("far_above", d_hi, s["far_above_settle"], s["far_above_sample"])
        c.layer_rows(case, "layer", tried, res, cost, reference=c.baseline, extra=extra)
    except (ValueError, RuntimeError) as err:
        c.refused(case, "layer", tried, "nu", "1", err)
    case = f"delta = {d_hi:g}, driven on"
    tried = (f"the same drive kept on for {s['far_above_run_on']:g} sqrt(d/g): with no steady state "
             f"the plates keep accelerating and the collisions grow harder (engine max_overlap = "
             f"{c.engine['max_overlap']:g} of R_i + R_j)")
    try:
        res, cost = c.layer("far_above_on", d_hi, 0.0, s["far_above_run_on"])
        c.layer_rows(case, "layer", tried, res, cost, reference=c.baseline, extra=extra)
    except (ValueError, RuntimeError) as err:
        c.refused(case, "layer", tried, "u_top", "sqrt(g d)", err)
    d_lo = s["delta_far_below"]
    case = f"delta = {d_lo:g} (far below yield)"
    tried = (f"the baseline preparation at delta = {d_lo:g} for {s['far_below_settle']:g} + "
             f"{s['sample_time']:g} sqrt(d/g)")
    try:
        res, cost = c.layer("far_below", d_lo, s["far_below_settle"], s["sample_time"])
        c.layer_rows(case, "layer", tried, res, cost, reference=c.baseline, extra=extra)
    except (ValueError, RuntimeError) as err:
        c.refused(case, "layer", tried, "rho", "1", err)


def _profile(top, bottom):
    """Stress ratio at the nodes, smooth from ``bottom`` (y = 0) to ``top`` (y = H)."""
    from grainflow.theory import spectral

    y = spectral.cosine_grid(CONTINUUM["H"], CONTINUUM["N"])
    return bottom + (top - bottom) * 0.5 * (1.0 - np.cos(np.pi * y / CONTINUUM["H"]))


def continuum_cases(c):
    """The stationary [GL1] solve at rho -> 0, rho -> 1, D -> 0, large D, and D < 0."""
    from grainflow.theory import continuum as ct
    from grainflow.theory.order_parameter import fluid_branch

    H, N = CONTINUUM["H"], CONTINUUM["N"]
    sigma_yx = 1.0
    # (case, delta at the top, at the bottom, D, reference of rho_min, of u_top): "fluid"
    # is the fluid branch at the top node's delta (the top fluidizes, D small), 1: all solid
    cases = (("continuum rho -> 0", 3.0, 0.05, 1.0, "fluid", math.nan),
             ("rho -> 1", 0.2, 0.01, 1.0, 1.0, 0.0),
             ("D -> 0", 0.45, 0.05, 1e-8, "fluid", math.nan),
             ("large D", 0.45, 0.05, 1e4, math.nan, math.nan),
             ("D < 0", 0.45, 0.05, -1.0, math.nan, math.nan))
    for case, top, bottom, D, rho_min_ref, u_ref in cases:
        tried = (f"[GL1] on H = {H:g} with {N} cosine modes, delta from {bottom:g} (bottom) to "
                 f"{top:g} (top), D = {D:g}, from the jammed bed (ETD1, dt = {CONTINUUM['dt']:g}, "
                 f"tol {CONTINUUM['tol']:g}); u(y) for |sigma_yx| = {sigma_yx:g}, mu_f = 12")
        delta = _profile(top, bottom)
        if rho_min_ref == "fluid":
            rho_min_ref = float(fluid_branch(delta.max()))
        cost = Cost()
        try:
            with measure(cost):
                rho, info = ct.solve_stationary(delta, H, D, dt=CONTINUUM["dt"], tol=CONTINUUM["tol"],
                                                max_time=CONTINUUM["max_time"])
                u = ct.velocity_profile(rho, np.array([H]), H, sigma_yx)
        except (ValueError, RuntimeError, FloatingPointError) as err:
            c.refused(case, "continuum", tried, "rho_min", "1", err)
            continue
        rows = (("rho_min", "1", rho.min(), rho_min_ref),
                ("rho_max", "1", rho.max(), 1.0),
                ("largest_jump", "1", np.abs(np.diff(rho)).max(), math.nan),
                ("residual", "1/sqrt(d/g)", info["residual"], 0.0),
                ("steps", "1", info["steps"], math.nan),
                ("u_top", "sqrt(g d)", float(u[0]), u_ref))
        for obs, units, v, ref in rows:
            c.add(case, "continuum", tried, obs, units, v, reference=ref, cost=cost)
        log(f"extremes {case}: rho in [{rho.min():.4g}, {rho.max():.4g}], {info['steps']} steps, "
            f"residual {info['residual']:.2g}")


def constitutive_cases(c):
    """q(rho) at the ends of [0, 1] and outside it."""
    from grainflow.theory.order_parameter import q_shear, q_x, q_y

    tried = "q = (1 - rho)^2.5, q_x = (1 - rho)^1.9, q_y = (1 - rho^1.2)^1.9 at rho = 0 and 1"
    for name, fn in (("q", q_shear), ("q_x", q_x), ("q_y", q_y)):
        for rho, ref in ((0.0, 1.0), (1.0, 0.0)):
            c.add("q(rho) at rho = 0 and 1", "constitutive", tried, f"{name}(rho={rho:g})", "1",
                  float(fn(rho)), reference=ref)
    tried = "q(rho) at rho = 1.01 (above the solid)"
    try:
        c.add("q(rho) outside [0, 1]", "constitutive", tried, "q(rho=1.01)", "1", float(q_shear(1.01)))
    except ValueError as err:
        c.refused("q(rho) outside [0, 1]", "constitutive", tried, "q(rho=1.01)", "1", err)


def correlation_cases(c):
    """G(nu) at nu -> 0, near nu_c, at nu_c, beyond nu_c; Carnahan-Starling beyond 1."""
    from grainflow.theory import kinetic as kt

    e = c.material.restitution()
    nc = kt.NU_C
    tried = f"Luding's G_L at nu = 1e-9 (e = {e:.3g}): dilute limit G/nu -> 1"
    nu = 1e-9
    c.add("G(nu) at nu -> 0", "correlation", tried, "G_L/nu", "1", float(kt.g_luding(nu, e)) / nu,
          reference=1.0)
    for gap in (1e-3, 1e-6):
        nu = nc - gap
        tried = f"G_L at nu = nu_c - {gap:g} = {nu:.7g} (nu_c = {nc:g}), against G_FV (the sigmoid ~ 1)"
        c.add(f"G(nu) near nu_c (nu_c - {gap:g})", "correlation", tried, "G_L", "1",
              float(kt.g_luding(nu, e)), reference=float(kt.g_free_volume(nu, e)))
    tried = f"G_L at nu = nu_c = {nc:g}: the free-volume pole, defined as +inf"
    c.add("G(nu) at nu_c", "correlation", tried, "G_L", "1", float(kt.g_luding(nc, e)),
          reference=math.inf)
    nu = 0.85
    tried = f"G_L at nu = {nu:g} > nu_c (a polydisperse packing can be denser than nu_c)"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        g = float(kt.g_luding(nu, e))
    msgs = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    if math.isfinite(g):
        c.add("G(nu) beyond nu_c", "correlation", tried, "G_L", "1", g)
    else:
        c.refused("G(nu) beyond nu_c", "correlation", tried, "G_L", "1",
                  ValueError(msgs[0] if msgs else f"G_L({nu}) = {g}"))
    tried = "Carnahan-Starling G_CS at nu = 1.05"
    try:
        c.add("G_CS beyond nu = 1", "correlation", tried, "G_CS", "1",
              float(kt.g_carnahan_starling(1.05)))
    except ValueError as err:
        c.refused("G_CS beyond nu = 1", "correlation", tried, "G_CS", "1", err)


CASES = (timestep_cases, restitution_cases, friction_cases, pressure_cases, layer_cases,
         continuum_cases, constitutive_cases, correlation_cases)


def run(params, scale, workdir):
    """Run every case; returns a :class:`Table` (one row per case and observable)."""
    c = _Cases(params, scale, workdir)
    c.table.notes.update(scale=scale, engine=c.engine, continuum=CONTINUUM,
                         outcome="works | refused: <message> | blow-up: <message>",
                         reference="layer cases: the baseline layer; collisions: the analytic law; "
                                   "overlaps: P/k_n; continuum and G: the analytic limits")
    for cases in CASES:
        cases(c)
    return c.table


# ==================================================================== the figure

def plot(frame, path, preset):
    """Two panels: overlap per diameter against P (with P/k_n and the scene limit), and
    rho, nu of every layer case.  Written whole (:func:`grainflow.study.plot.save_png`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from grainflow.scenes.config import MAX_MEAN_OVERLAP
    from grainflow.study.plot import save_png

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    pres = frame[(frame["group"] == "pressure") & frame["outcome"].eq(WORKS)]
    mean = pres[pres["observable"] == "mean_overlap"]
    peak = pres[pres["observable"] == "max_overlap"]
    P = mean["case"].str.replace("P = ", "", regex=False).astype(float).to_numpy()
    if len(P):
        a.loglog(P, mean["value"], "o-", label="mean F_n/k_n")
        a.loglog(P, peak["value"].to_numpy(), "s--", label="largest F_n/k_n")
        a.loglog(P, mean["reference"], ":", color="0.4", label="estimate P/k_n")
    a.axhline(MAX_MEAN_OVERLAP, color="C3", lw=0.8, label=f"scene limit of the mean ({MAX_MEAN_OVERLAP:g} d)")
    a.set_xlabel("P (m g / d)")
    a.set_ylabel("overlap / d")
    a.set_title("overlap against pressure (unsheared layer, delta = 0)", fontsize=9)
    a.legend(fontsize=7)
    lay = frame[frame["group"].isin(["dt", "restitution", "friction", "layer"])
                & frame["outcome"].eq(WORKS) & frame["observable"].isin(["rho", "nu"])]
    cases = list(dict.fromkeys(lay["case"]))
    x = np.arange(len(cases))
    for k, (obs, marker) in enumerate((("rho", "o"), ("nu", "s"))):
        sub = lay[lay["observable"] == obs].set_index("case").reindex(cases)
        b.plot(x + (k - 0.5) * 0.15, sub["value"], marker, ls="none", label=obs)
    b.set_xticks(x)
    b.set_xticklabels(cases, rotation=35, ha="right", fontsize=6)
    b.set_ylim(-0.05, 1.05)
    b.set_title("layer state per case (cases that ran)", fontsize=9)
    b.legend(fontsize=7)
    refused = frame[~frame["outcome"].eq(WORKS)].drop_duplicates("case")
    fig.suptitle(f"extremes ({preset}): {frame['case'].nunique()} cases, {len(refused)} refused or "
                 "stopped", fontsize=10)
    save_png(fig, path)
