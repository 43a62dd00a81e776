"""Scaling functions q(rho) of the constitutive relation: ``q_exponents.json``.

Ratios r_ab = sigma^f_ab / sigma_ab against rho, fitted by weighted least squares
with errors in both coordinates (rho_se, and the ratio's se from those of
sigma^f and sigma):

- thin (down-branch steps of all pressures, the paper's ramp-down data):
  alpha_thin from yx and alpha_xy_thin from xy with q = (1 - rho)^alpha;
  alpha_x_thin from xx with (1 - rho)^alpha; alpha_y_thin, beta_y_thin from yy
  with (1 - rho^beta)^alpha.
- deep (bed bins of every run): alpha_deep from yx; alpha_y_deep, beta_y_deep
  from xx and yy together with (1 - rho^beta)^alpha (the paper: both follow q_y).

A point enters when |sigma_ab| > 2 se and 0 <= rho <= 1.
"""

import numpy as np

from grainflow.fit.common import skipping, weighted_fit
from grainflow.fit.data import arr, deep_bins, se, thin_steps
from grainflow.fit.driver import Core, Value, finite_range

__all__ = ["core", "METHOD", "PARAMS", "GROUPS", "q_power", "q_beta", "ratio_points"]

METHOD = ("weighted least squares (effective variance, errors in rho and in the ratio) of "
          "sigma^f_ab/sigma_ab vs rho to (1 - rho)^alpha or (1 - rho^beta)^alpha; thin: down-branch steps; "
          "deep: bed bins")
#: the groups of reduced files this fit reads
GROUPS = ("thin", "deep")
#: it pools bed bins over the deep runs, so only steady runs enter (fit.driver.run_fit)
STEADY_DEEP_ONLY = True
PARAMS = {"thin_branch": "down"}
#: the constants one thin ramp alone determines: their spread over ramps is an error (fit.driver)
REPLICAS = ("alpha_thin", "alpha_xy_thin", "alpha_x_thin", "alpha_y_thin", "beta_y_thin")


def q_power(rho, alpha):
    """(1 - rho)^alpha."""
    return np.clip(1.0 - rho, 0.0, None) ** alpha


def q_beta(rho, alpha, beta):
    """(1 - rho^beta)^alpha."""
    return np.clip(1.0 - np.clip(rho, 0.0, None) ** beta, 0.0, None) ** alpha


def ratio_points(ds, ab, mask):
    """(rho, rho_se, ratio, ratio_se) of sigma^f_ab/sigma_ab at the points of ``mask``."""
    s, s_se = arr(ds, f"sigma_{ab}"), se(ds, f"sigma_{ab}")
    f, f_se = arr(ds, f"sigma_f_{ab}"), se(ds, f"sigma_f_{ab}")
    rho, rho_se = arr(ds, "rho"), se(ds, "rho")
    with np.errstate(divide="ignore", invalid="ignore"):
        r = f / s
        r_se = np.sqrt(f_se ** 2 + (r * s_se) ** 2) / np.abs(s)
    ok = mask & np.isfinite(r) & (np.abs(s) > 2 * s_se) & (rho >= 0) & (rho <= 1)
    return rho[ok], rho_se[ok], r[ok], r_se[ok]


#: the profile fields each deep fit reads: its bins are those where all have reliable errors
DEEP_FIELDS = {"yx": ("rho", "sigma_yx", "sigma_f_yx"),
               ("xx", "yy"): ("rho", "sigma_xx", "sigma_yy", "sigma_f_xx", "sigma_f_yy")}


def _collect(group, ab_list, mask_of):
    parts = [ratio_points(ds, ab, mask_of(ds)) for ds in group for ab in ab_list]
    if not parts:
        return [np.array([])] * 4
    return [np.concatenate([p[i] for p in parts]) for i in range(4)]


def _fit(values, residuals, ranges, key_alpha, key_beta, data, where, comps, n_points, skipped):
    with skipping(skipped, key_alpha):
        _fit_one(values, residuals, ranges, key_alpha, key_beta, data, where, comps, n_points)


def _fit_one(values, residuals, ranges, key_alpha, key_beta, data, where, comps, n_points):
    x, sx, y, sy = data
    if key_beta is None:
        fit = weighted_fit(q_power, x, y, sy, [2.0], bounds=([0.01], [20.0]), sx=sx)
        values[key_alpha] = Value(fit.params[0], fit.stderr[0], "1",
                                  f"alpha of (1 - rho)^alpha, {comps}, {where}")
    else:
        fit = weighted_fit(q_beta, x, y, sy, [2.0, 1.2], bounds=([0.01, 0.05], [20.0, 20.0]), sx=sx)
        values[key_alpha] = Value(fit.params[0], fit.stderr[0], "1",
                                  f"alpha of (1 - rho^beta)^alpha, {comps}, {where}")
        values[key_beta] = Value(fit.params[1], fit.stderr[1], "1",
                                 f"beta of (1 - rho^beta)^alpha, {comps}, {where}")
    residuals[key_alpha] = {"rho": x[fit.mask].tolist(), "ratio": y[fit.mask].tolist(),
                            "ratio_minus_fit": (-fit.residuals).tolist(), "chi2": fit.chi2, "dof": fit.dof,
                            "birge_ratio": fit.birge}
    ranges[key_alpha] = {"rho": finite_range(x), "ratio": finite_range(y)}
    n_points[key_alpha] = fit.n


def core(thin, deep, params):
    """All q fits that the given data allow (thin and/or deep)."""
    if not thin and not deep:
        raise ValueError("fit q-exponents needs --thin and/or --deep files")
    values, residuals, ranges, n_points, skipped = {}, {}, {}, {}, {}
    branch = params.get("thin_branch", "down")
    if branch not in ("down", "up", "both"):
        raise ValueError(f"thin_branch = {branch!r} out of range: allowed down, up, both")

    def thin_mask(ds):
        d = thin_steps(ds)["direction"]
        return np.ones(d.size, bool) if branch == "both" else d == branch

    if thin:
        for key, comps in (("alpha_thin", ["yx"]), ("alpha_xy_thin", ["xy"]), ("alpha_x_thin", ["xx"])):
            _fit(values, residuals, ranges, key, None, _collect(thin, comps, thin_mask), "thin",
                 comps[0], n_points, skipped)
        _fit(values, residuals, ranges, "alpha_y_thin", "beta_y_thin", _collect(thin, ["yy"], thin_mask),
             "thin", "yy", n_points, skipped)
    if deep:
        _fit(values, residuals, ranges, "alpha_deep", None,
             _collect(deep, ["yx"], lambda ds: deep_bins(ds, DEEP_FIELDS["yx"])), "deep", "yx", n_points, skipped)
        _fit(values, residuals, ranges, "alpha_y_deep", "beta_y_deep",
             _collect(deep, ["xx", "yy"], lambda ds: deep_bins(ds, DEEP_FIELDS["xx", "yy"])),
             "deep", "xx and yy", n_points, skipped)
    return Core(values, ranges, residuals, n_points, extra={"skipped": skipped})
