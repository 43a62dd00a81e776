"""Fluid viscosity, kinetic-viscosity collapse, full vs fluid viscosity: ``viscosity.json``.

- mu_f_P{P}: slope of -sigma^f_yx = mu_f gamma_dot through the origin (errors in
  both coordinates) over the flowing steps of that pressure with the smallest
  gamma_dot (the lowest ``small_fraction`` of them, at least 3); mu_f_thin: the
  same points of all pressures together.
- full_stress_intercept_P{P}: intercept a of -sigma_yx = a + b gamma_dot on the
  same points: the full stress stays finite as gamma_dot -> 0 (yield stress).
- kinetic_collapse_slope: slope of -sigma^f_yx / mu_kin vs gamma_dot over all
  flowing steps, mu_kin the kinetic shear viscosity [shear] with Luding's
  G_L(nu; e_thin) and the measured nu, T (1 means the collapse onto
  mu_kin^-1 sigma^f = gamma_dot); kinetic_collapse_spread and unscaled_spread
  are the relative spread (std/mean) over pressures of the per-pressure slopes
  with and without the kinetic scaling; kinetic_collapse_slope_own_g: the slope
  with mu_kin evaluated at the G each step's own p_f, nu, T give (the equation of
  state, as fit gnu measures it) instead of G_L (the error of G not propagated).
- mu_f_deep: as mu_f over the bed bins of all deep runs with a significant
  strain rate (gamma_dot > 3 se); full_over_fluid_near_solid: median of
  mu/mu_f = sigma_yx/sigma^f_yx (the ratio of the full to the fluid viscosity
  at the same strain rate) over the flowing bed bins on the solid side of the
  interface: rho >= SOLID_SIDE_RHO, a measurable strain rate (gamma_dot > 2 se)
  and a measurable fluid stress (sigma^f_yx > 2 se).  The paper's full viscosity
  diverges as nu -> nu_c and rho -> 1 while mu_f stays finite: the ratio is
  1/q(rho), so the approach to the solid is selected by rho; the deep beds sit at
  nu 0.78-0.85 over most of their flowing part, so a cut on nu does not select
  it.  Its se resamples the bins (the ratio grows steeply with rho, so a mean
  would be carried by the few bins nearest rho = 1).  full_over_fluid_dense: the
  same median over the flowing bins with nu >= DENSE_NU, whatever their rho;
  full_over_fluid_dilute: the mean over the most dilute quarter of the
  significant-gamma_dot bins.
"""

import numpy as np

from grainflow.fit.common import fit_through_origin, median_se, pressure_key, skipping, weighted_fit
from grainflow.fit.data import STRESS_UNITS, arr, deep_bins, deep_run, se, thin_steps
from grainflow.fit.driver import Core, Value, finite_range
from grainflow.theory.kinetic import g_luding, g_measured, shear_viscosity
from grainflow.theory.order_parameter import SOLID_SIDE_RHO

__all__ = ["core", "METHOD", "PARAMS", "GROUPS", "small_points"]

METHOD = ("-sigma^f_yx = mu_f gamma_dot through the origin over the smallest-gamma_dot flowing steps "
          "(thin, per P and pooled) or significant-gamma_dot bed bins (deep); kinetic collapse with "
          "mu_kin(nu, T, G_L); full/fluid viscosity ratio in the flowing bed bins on the solid side of the "
          "interface, the dense ones and the most dilute ones")
#: the groups of reduced files this fit reads
GROUPS = ("thin", "deep")
#: it pools bed bins over the deep runs, so only steady runs enter (fit.driver.run_fit)
STEADY_DEEP_ONLY = True
PARAMS = {"e_thin": 0.92, "small_fraction": 0.5}
#: area fraction from which a bed bin counts as dense (random close packing is 0.82)
DENSE_NU = 0.78
VISC_UNITS = "m / (d sqrt(g d)) (stress per strain rate)"
#: the profile fields of a deep bin's viscosities: its bins are those where all have reliable
#: errors (nu and rho only classify a bin and need none)
DEEP_FIELDS = ("gamma_dot", "sigma_yx", "sigma_f_yx")


def small_points(gamma_dot, mask, fraction):
    """Mask of the ``fraction`` of points of ``mask`` with the smallest gamma_dot (at least 3)."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return mask
    n = max(min(3, idx.size), int(np.ceil(fraction * idx.size)))
    keep = idx[np.argsort(gamma_dot[idx])[:n]]
    out = np.zeros_like(mask)
    out[keep] = True
    return out


def _thin(thin, params, values, residuals, ranges, n_points, skipped):
    if params["e_thin"] is None:
        raise ValueError("e_thin is null: give the restitution coefficient of the thin material")
    frac = float(params["small_fraction"])
    if not 0 < frac <= 1:
        raise ValueError(f"small_fraction = {frac!r} out of range: allowed 0 < small_fraction <= 1")
    pool = {k: [] for k in ("x", "sx", "y", "sy")}
    scaled = {k: [] for k in ("x", "sx", "y", "sy", "P")}
    scaled_own_g = {k: [] for k in ("x", "sx", "y", "sy")}
    per_P_scaled, per_P_raw = [], []
    for ds in thin:
        lab = thin_steps(ds)
        key = pressure_key(lab["P"])
        gd, gd_se = arr(ds, "gamma_dot"), se(ds, "gamma_dot")
        sf, sf_se = -arr(ds, "sigma_f_yx"), se(ds, "sigma_f_yx")
        s, s_se = -arr(ds, "sigma_yx"), se(ds, "sigma_yx")
        flowing = (lab["state"] == "flowing") & (gd > 0)
        small = small_points(gd, flowing, frac)
        with skipping(skipped, f"mu_f_P{key}"):
            fit = fit_through_origin(gd[small], sf[small], sf_se[small], gd_se[small])
            values[f"mu_f_P{key}"] = Value(fit.params[0], fit.stderr[0], VISC_UNITS,
                                           f"-sigma^f_yx / gamma_dot at small gamma_dot, P = {key}")
            residuals[f"mu_f_P{key}"] = {"gamma_dot": gd[small].tolist(), "minus_sigma_f_yx": sf[small].tolist(),
                                         "data_minus_fit": (-fit.residuals).tolist(), "birge_ratio": fit.birge}
            ranges[f"mu_f_P{key}"] = {"gamma_dot": finite_range(gd[small])}
            n_points[f"mu_f_P{key}"] = fit.n
            for k, v in (("x", gd), ("sx", gd_se), ("y", sf), ("sy", sf_se)):
                pool[k].append(v[small])
        with skipping(skipped, f"full_stress_intercept_P{key}"):
            lin = weighted_fit(lambda x, a, b: a + b * x, gd[small], s[small], s_se[small],
                               [float(np.median(s[small])) if small.any() else 0.0, 1.0],
                               sx=gd_se[small], min_points=3)
            values[f"full_stress_intercept_P{key}"] = Value(
                lin.params[0], lin.stderr[0], STRESS_UNITS,
                f"-sigma_yx at gamma_dot -> 0 (linear fit on the small-gamma_dot points), P = {key}")
        nu, T, T_se = arr(ds, "nu"), arr(ds, "T"), se(ds, "T")
        with np.errstate(all="ignore"):
            mu_kin = shear_viscosity(np.clip(nu, 0, None), np.clip(T, 0, None),
                                     g_luding(np.clip(nu, 0, None), params["e_thin"]))
            y = sf / mu_kin
            sy = np.abs(y) * np.sqrt((sf_se / sf) ** 2 + (T_se / (2 * T)) ** 2)
        ok = flowing & np.isfinite(y) & np.isfinite(sy) & (mu_kin > 0)
        for k, v in (("x", gd), ("sx", gd_se), ("y", y), ("sy", sy)):
            scaled[k].append(v[ok])
        with np.errstate(all="ignore"):
            p_f = 0.5 * (arr(ds, "sigma_f_xx") + arr(ds, "sigma_f_yy"))
            mu_own = shear_viscosity(np.clip(nu, 0, None), np.clip(T, 0, None),
                                     g_measured(p_f, nu, T, params["e_thin"]))
            y_own = sf / mu_own
            sy_own = np.abs(y_own) * np.abs(sf_se / sf)
        own = flowing & np.isfinite(y_own) & np.isfinite(sy_own) & (mu_own > 0)
        for k, v in (("x", gd), ("sx", gd_se), ("y", y_own), ("sy", sy_own)):
            scaled_own_g[k].append(v[own])
        scaled["P"].append(np.full(int(ok.sum()), lab["P"]))
        with skipping(skipped, f"kinetic_slope_P{key}"):
            a = fit_through_origin(gd[ok], y[ok], sy[ok], gd_se[ok]).params[0]
            b = fit_through_origin(gd[ok], sf[ok], sf_se[ok], gd_se[ok]).params[0]
            per_P_scaled.append(a)
            per_P_raw.append(b)
    with skipping(skipped, "mu_f_thin"):
        x, sx, y, sy = (np.concatenate(pool[k] or [np.array([])]) for k in ("x", "sx", "y", "sy"))
        fit = fit_through_origin(x, y, sy, sx)
        values["mu_f_thin"] = Value(fit.params[0], fit.stderr[0], VISC_UNITS,
                                    "-sigma^f_yx / gamma_dot at small gamma_dot, all pressures")
        n_points["mu_f_thin"] = fit.n
    with skipping(skipped, "kinetic_collapse_slope"):
        x, sx, y, sy, P = (np.concatenate(scaled[k] or [np.array([])]) for k in ("x", "sx", "y", "sy", "P"))
        fit = fit_through_origin(x, y, sy, sx)
        values["kinetic_collapse_slope"] = Value(
            fit.params[0], fit.stderr[0], "1",
            "slope of -sigma^f_yx / mu_kin(nu, T, G_L) vs gamma_dot, all flowing steps (1 = collapse)")
        residuals["kinetic_collapse"] = {"gamma_dot": x[fit.mask].tolist(), "scaled": y[fit.mask].tolist(),
                                         "P": P[fit.mask].tolist(), "birge_ratio": fit.birge}
        ranges["kinetic_collapse"] = {"gamma_dot": finite_range(x)}
        n_points["kinetic_collapse"] = fit.n
    with skipping(skipped, "kinetic_collapse_slope_own_g"):
        x, sx, y, sy = (np.concatenate(scaled_own_g[k] or [np.array([])]) for k in ("x", "sx", "y", "sy"))
        fit = fit_through_origin(x, y, sy, sx)
        values["kinetic_collapse_slope_own_g"] = Value(
            fit.params[0], fit.stderr[0], "1",
            "slope of -sigma^f_yx / mu_kin(nu, T, G measured from the equation of state) vs gamma_dot, "
            "all flowing steps (how much of the kinetic slope is G_L's)")
    if len(per_P_scaled) >= 2:
        a, b = np.asarray(per_P_scaled), np.asarray(per_P_raw)
        values["kinetic_collapse_spread"] = Value(float(np.std(a, ddof=1) / np.mean(a)), None, "1",
                                                  "std/mean over pressures of the scaled slopes")
        values["unscaled_spread"] = Value(float(np.std(b, ddof=1) / np.mean(b)), None, "1",
                                          "std/mean over pressures of -sigma^f_yx/gamma_dot slopes (all flowing)")


def _ratio_value(values, n_points, skipped, key, ratios, what):
    """The median of ``ratios`` (mu/mu_f of the selected bins) as constant ``key``, its se
    from resampling the bins (:func:`median_se`); at least 3 bins, else skipped."""
    ratios = np.concatenate(ratios) if ratios else np.zeros(0)
    ratios = ratios[np.isfinite(ratios)]
    if ratios.size < 3:
        skipped[key] = f"{ratios.size} {what}: need at least 3"
        return
    med, med_se = median_se(ratios)
    values[key] = Value(med, med_se, "1", f"median sigma_yx/sigma^f_yx (= mu/mu_f) over the {what}")
    n_points[key] = int(ratios.size)


def _deep(deep, params, values, residuals, ranges, n_points, skipped):
    cols = {k: [] for k in ("gd", "gd_se", "sf", "sf_se", "s", "nu")}
    near_solid, dense = [], []
    for ds in deep:
        bins = deep_bins(ds, DEEP_FIELDS)
        gd, gd_se = arr(ds, "gamma_dot"), se(ds, "gamma_dot")
        sf, sf_se = -arr(ds, "sigma_f_yx"), se(ds, "sigma_f_yx")
        s, nu, rho = -arr(ds, "sigma_yx"), arr(ds, "nu"), arr(ds, "rho")
        ok = bins & (gd > 3 * gd_se) & (gd > 0)
        for key, v in (("gd", gd), ("gd_se", gd_se), ("sf", sf), ("sf_se", sf_se), ("s", s), ("nu", nu)):
            cols[key].append(v[ok])
        run = deep_run(ds)
        residuals[f"profile_{run}"] = {"nu": nu[ok].tolist(), "rho": rho[ok].tolist(),
                                       "mu_full": (s[ok] / gd[ok]).tolist(), "mu_fluid": (sf[ok] / gd[ok]).tolist()}
        with np.errstate(invalid="ignore", divide="ignore"):
            flowing = bins & (gd > 2 * gd_se) & (sf > 2 * sf_se)
            ratio = s / sf
            solid_side = flowing & (rho >= SOLID_SIDE_RHO)
            dense_sel = flowing & (nu >= DENSE_NU)
        near_solid.append(ratio[solid_side])
        dense.append(ratio[dense_sel])
        y = np.asarray(ds["y"].values)
        residuals[f"near_solid_flowing_{run}"] = {"y": y[solid_side].tolist(), "rho": rho[solid_side].tolist(),
                                                  "ratio": ratio[solid_side].tolist()}
        residuals[f"dense_flowing_{run}"] = {"y": y[dense_sel].tolist()}
    c = {k: np.concatenate(v) for k, v in cols.items()}
    _ratio_value(values, n_points, skipped, "full_over_fluid_near_solid", near_solid,
                 f"flowing bed bins on the solid side of the interface (rho >= {SOLID_SIDE_RHO}, "
                 "gamma_dot and sigma^f_yx > 2 se)")
    _ratio_value(values, n_points, skipped, "full_over_fluid_dense", dense,
                 f"dense flowing bed bins (nu >= {DENSE_NU}, gamma_dot and sigma^f_yx > 2 se)")
    small = small_points(c["gd"], np.ones(c["gd"].size, bool), float(params["small_fraction"]))
    with skipping(skipped, "mu_f_deep"):
        fit = fit_through_origin(c["gd"][small], c["sf"][small], c["sf_se"][small], c["gd_se"][small])
        values["mu_f_deep"] = Value(fit.params[0], fit.stderr[0], VISC_UNITS,
                                    "-sigma^f_yx / gamma_dot at small gamma_dot, bed bins of all deep runs")
        ranges["mu_f_deep"] = {"gamma_dot": finite_range(c["gd"][small]), "nu": finite_range(c["nu"])}
        n_points["mu_f_deep"] = fit.n
    with np.errstate(all="ignore"):
        ratio = c["s"] / c["sf"]
    ok = np.isfinite(ratio) & np.isfinite(c["nu"])
    if ok.sum() >= 8:
        order = np.argsort(c["nu"][ok])
        r = ratio[ok][order]
        part = r[:max(2, r.size // 4)]
        values["full_over_fluid_dilute"] = Value(
            float(np.mean(part)), float(np.std(part, ddof=1) / np.sqrt(part.size)), "1",
            "mean sigma_yx/sigma^f_yx (= mu/mu_f) over the most dilute quarter of bed bins")


def core(thin, deep, params):
    """Viscosity constants that the given data allow."""
    if not thin and not deep:
        raise ValueError("fit viscosity needs --thin and/or --deep files")
    values, residuals, ranges, n_points, skipped = {}, {}, {}, {}, {}
    if thin:
        _thin(thin, params, values, residuals, ranges, n_points, skipped)
    if deep:
        _deep(deep, params, values, residuals, ranges, n_points, skipped)
    return Core(values, ranges, residuals, n_points, extra={"skipped": skipped})
