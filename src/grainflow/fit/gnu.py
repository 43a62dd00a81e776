"""Measured correlation function G(nu) against Carnahan-Starling, free volume, Luding: ``gnu.json``.

G = (1+e)^-1 (pi d^2 p_f / (4 nu T) - 1), p_f = (sigma^f_xx + sigma^f_yy)/2, per
thin step that is not jammed (e = e_thin) and per deep bed bin (e = e_deep).
Its standard error is propagated from those of p_f, nu, T; only points with
T > 3 se and p_f > 3 se enter (a barely agitated bin gives no usable G).  Points with
G <= 0 cannot be compared on a log scale; they are counted (n_nonpositive).

Constants, for data set s in thin/deep: rms_log_cs_s = rms of ln(G/G_CS) over
nu < nu_split (0.67, where CS should hold), rms_log_fv_s over nu >= nu_split,
rms_log_luding_s over all points; stderr by the delta method from the se of
ln G.  nu_c_fit_s: the nu_c of G_FV fitted (log scale, errors in nu and G) to
the points with nu >= nu_split, bounded below by the largest such nu;
rms_log_luding_own_pole_s: rms of ln(G/G_L) with G_L's pole at that nu_c instead of
the random close packing nu_c (how much of the Luding residual the pole's position makes).
Params: e_thin, e_deep (restitution coefficients; null is an error), nu_split,
nu_c (the pole of G_FV and G_L in the comparisons, default 0.82).
"""

import numpy as np

from grainflow.fit.common import skipping, weighted_fit
from grainflow.fit.data import arr, deep_bins, se, thin_steps
from grainflow.fit.driver import Core, Value, finite_range
from grainflow.theory.kinetic import g_carnahan_starling, g_free_volume, g_luding, g_measured

__all__ = ["core", "METHOD", "PARAMS", "GROUPS", "measured_points"]

METHOD = ("G from the equation of state with p_f, nu, T; rms of ln(G/G_model) for CS (nu < nu_split), "
          "FV (nu >= nu_split) and Luding (all); nu_c of G_FV fitted in log space at nu >= nu_split")
#: the groups of reduced files this fit reads
GROUPS = ("thin", "deep")
#: it pools bed bins over the deep runs, so only steady runs enter (fit.driver.run_fit)
STEADY_DEEP_ONLY = True
PARAMS = {"e_thin": 0.92, "e_deep": 0.82, "nu_split": 0.67, "nu_c": 0.82}
#: the profile fields of a deep bin's point: its bins are those where all have reliable errors
DEEP_FIELDS = ("nu", "T", "sigma_f_xx", "sigma_f_yy")


def measured_points(ds, mask, e):
    """(nu, nu_se, G, G_se) of the points of ``mask`` from p_f, nu, T of a reduced file."""
    pf = 0.5 * (arr(ds, "sigma_f_xx") + arr(ds, "sigma_f_yy"))
    pf_se = 0.5 * np.hypot(se(ds, "sigma_f_xx"), se(ds, "sigma_f_yy"))
    nu, nu_se = arr(ds, "nu"), se(ds, "nu")
    T, T_se = arr(ds, "T"), se(ds, "T")
    G = g_measured(pf, nu, T, e)
    with np.errstate(all="ignore"):
        core_term = np.pi * pf / (4 * nu * T)
        G_se = core_term / (1 + e) * np.sqrt((pf_se / pf) ** 2 + (nu_se / nu) ** 2 + (T_se / T) ** 2)
    ok = mask & np.isfinite(G) & (T > 3 * T_se) & (pf > 3 * pf_se)
    return nu[ok], nu_se[ok], G[ok], G_se[ok]


def _rms(r, s):
    """rms of r and its delta-method standard error given se s of each r."""
    rms = float(np.sqrt(np.mean(r * r)))
    err = float(np.sqrt(np.sum((r / (r.size * rms)) ** 2 * s * s))) if rms > 0 else float("nan")
    return rms, err


def _models(nu, e, nu_c):
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return {"cs": g_carnahan_starling(np.minimum(nu, 1.0)), "fv": g_free_volume(nu, e, nu_c),
                "luding": g_luding(nu, e, nu_c=nu_c)}


def _analyse(tag, nu, nu_se, G, G_se, e, split, nu_c, values, residuals, ranges, n_points, skipped):
    pos = G > 0
    values[f"n_nonpositive_{tag}"] = Value(int((~pos).sum()), None, "1", "points with measured G <= 0", False)
    nu, nu_se, G, G_se = nu[pos], nu_se[pos], G[pos], G_se[pos]
    if nu.size == 0:
        return
    lnG, lnG_se = np.log(G), G_se / G
    models = _models(nu, e, nu_c)
    sel = {"cs": nu < split, "fv": nu >= split, "luding": np.ones(nu.size, bool)}
    residuals[tag] = {"nu": nu.tolist(), "G": G.tolist(), "G_se": G_se.tolist()}
    for name, g in models.items():
        with np.errstate(all="ignore"):
            r = lnG - np.log(g)
        residuals[tag][f"log_G_over_{name}"] = r.tolist()
        m = sel[name] & np.isfinite(r)
        if m.sum() >= 1:
            rms, err = _rms(r[m], lnG_se[m])
            values[f"rms_log_{name}_{tag}"] = Value(rms, err, "1", f"rms of ln(G/G_{name.upper()}) ({tag}, "
                                                    + {"cs": f"nu < {split}", "fv": f"nu >= {split}",
                                                       "luding": "all nu"}[name] + ")")
            n_points[f"rms_log_{name}_{tag}"] = int(m.sum())
    dense = nu >= split
    with skipping(skipped, f"nu_c_fit_{tag}"):
        lo = float(nu[dense].max()) + 1e-6 if dense.any() else nu_c
        fit = weighted_fit(lambda x, nc: np.log(g_free_volume(x, e, nc)), nu[dense], lnG[dense], lnG_se[dense],
                           [max(nu_c, lo + 0.01)], bounds=([lo], [max(1.0, lo + 0.02)]), sx=nu_se[dense],
                           min_points=2)
        values[f"nu_c_fit_{tag}"] = Value(fit.params[0], fit.stderr[0], "1",
                                          f"nu_c of G_FV fitted to the {tag} points with nu >= {split}")
        with np.errstate(all="ignore"):
            r = lnG - np.log(_models(nu, e, fit.params[0])["luding"])
        if np.isfinite(r).any():
            rms, err = _rms(r[np.isfinite(r)], lnG_se[np.isfinite(r)])
            values[f"rms_log_luding_own_pole_{tag}"] = Value(
                rms, err, "1", f"rms of ln(G/G_LUDING) with its pole at nu_c_fit_{tag} ({tag}, all nu)")
    ranges[tag] = {"nu": finite_range(nu), "G": finite_range(G)}


def core(thin, deep, params):
    """G(nu) comparisons for the thin and/or deep data."""
    if not thin and not deep:
        raise ValueError("fit gnu needs --thin and/or --deep files")
    split = float(params["nu_split"])
    if not 0 < split < 1:
        raise ValueError(f"nu_split = {split!r} out of range: allowed 0 < nu_split < 1")
    nu_c = float(params["nu_c"])
    if not 0 < nu_c <= 1:
        raise ValueError(f"nu_c = {nu_c!r} out of range: allowed 0 < nu_c <= 1")
    values, residuals, ranges, n_points, skipped = {}, {}, {}, {}, {}
    for tag, group, e in (("thin", thin, params["e_thin"]), ("deep", deep, params["e_deep"])):
        if not group:
            continue
        if e is None:
            raise ValueError(f"e_{tag} is null: give the restitution coefficient of the {tag} material "
                             "(derive it from gamma_n when the material is configured by gamma_n)")
        e = float(e)
        if not 0 <= e <= 1:
            raise ValueError(f"e_{tag} = {e!r} out of range: allowed [0, 1]")
        parts = []
        for ds in group:
            if tag == "thin":
                mask = thin_steps(ds)["state"] != "jammed"
            else:
                mask = deep_bins(ds, DEEP_FIELDS)
            parts.append(measured_points(ds, mask, e))
        cols = [np.concatenate([p[i] for p in parts]) for i in range(4)]
        _analyse(tag, *cols, e, split, nu_c, values, residuals, ranges, n_points, skipped)
    return Core(values, ranges, residuals, n_points, extra={"skipped": skipped})
