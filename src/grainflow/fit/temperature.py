"""Savage's scaling T^(1/2) = A_T gamma_dot: ``temperature.json``.

- A_T_P{P}: slope of sqrt(T) = A_T gamma_dot through the origin (errors in both)
  over the flowing steps of that pressure; A_T: all pressures together.
- savage_exponent: slope of ln sqrt(T) vs ln gamma_dot (thin, all flowing steps); 1
  is Savage's scaling.
- A_T_deep: as A_T over the deep bed bins with gamma_dot > 3 se.
"""

import numpy as np

from grainflow.fit.common import fit_through_origin, pressure_key, skipping, weighted_fit
from grainflow.fit.data import arr, deep_bins, se, thin_steps
from grainflow.fit.driver import Core, Value, finite_range

__all__ = ["core", "METHOD", "PARAMS", "GROUPS", "sqrt_T"]

#: the groups of reduced files this fit reads
GROUPS = ("thin", "deep")
#: it pools bed bins over the deep runs, so only steady runs enter (fit.driver.run_fit)
STEADY_DEEP_ONLY = True
PARAMS = {}
#: the profile fields of a deep bin's point: its bins are those where all have reliable errors
DEEP_FIELDS = ("T", "gamma_dot")

METHOD = ("sqrt(T) = A_T gamma_dot through the origin (errors in both coordinates) over the flowing thin "
          "steps (per P and pooled) and significant-gamma_dot deep bed bins; log-log slope for the exponent")
A_UNITS = "d (sqrt(T) per strain rate)"


def sqrt_T(ds):
    """(sqrt(T), its se) of a reduced file; NaN where T < 0."""
    T, T_se = arr(ds, "T"), se(ds, "T")
    with np.errstate(all="ignore"):
        r = np.sqrt(np.where(T >= 0, T, np.nan))
        return r, T_se / (2 * r)


def core(thin, deep, params):
    """A_T fits for the given data."""
    if not thin and not deep:
        raise ValueError("fit temperature needs --thin and/or --deep files")
    values, residuals, ranges, n_points, skipped = {}, {}, {}, {}, {}
    pool = []
    for ds in thin:
        lab = thin_steps(ds)
        key = pressure_key(lab["P"])
        gd, gd_se = arr(ds, "gamma_dot"), se(ds, "gamma_dot")
        y, sy = sqrt_T(ds)
        m = (lab["state"] == "flowing") & (gd > 0) & np.isfinite(y)
        with skipping(skipped, f"A_T_P{key}"):
            fit = fit_through_origin(gd[m], y[m], sy[m], gd_se[m])
            values[f"A_T_P{key}"] = Value(fit.params[0], fit.stderr[0], A_UNITS, f"A_T at P = {key}")
            n_points[f"A_T_P{key}"] = fit.n
            residuals[f"A_T_P{key}"] = {"gamma_dot": gd[m].tolist(), "sqrt_T": y[m].tolist(),
                                        "data_minus_fit": (-fit.residuals).tolist(), "birge_ratio": fit.birge}
        pool.append((gd[m], gd_se[m], y[m], sy[m]))
    if thin:
        x, sx, y, sy = (np.concatenate([p[i] for p in pool]) for i in range(4))
        with skipping(skipped, "A_T"):
            fit = fit_through_origin(x, y, sy, sx)
            values["A_T"] = Value(fit.params[0], fit.stderr[0], A_UNITS, "A_T, flowing steps of all pressures")
            n_points["A_T"] = fit.n
            ranges["A_T"] = {"gamma_dot": finite_range(x), "sqrt_T": finite_range(y)}
        with skipping(skipped, "savage_exponent"), np.errstate(all="ignore"):
            lin = weighted_fit(lambda v, a, b: a + b * v, np.log(x), np.log(y), sy / y, [0.0, 1.0],
                               sx=sx / x, min_points=3)
            values["savage_exponent"] = Value(lin.params[1], lin.stderr[1], "1",
                                              "slope of ln sqrt(T) vs ln gamma_dot (thin, all flowing steps)")
            n_points["savage_exponent"] = lin.n
    if deep:
        parts = []
        for ds in deep:
            gd, gd_se = arr(ds, "gamma_dot"), se(ds, "gamma_dot")
            y, sy = sqrt_T(ds)
            m = deep_bins(ds, DEEP_FIELDS) & (gd > 3 * gd_se) & (gd > 0) & np.isfinite(y)
            parts.append((gd[m], gd_se[m], y[m], sy[m]))
        x, sx, y, sy = (np.concatenate([p[i] for p in parts]) for i in range(4))
        with skipping(skipped, "A_T_deep"):
            fit = fit_through_origin(x, y, sy, sx)
            values["A_T_deep"] = Value(fit.params[0], fit.stderr[0], A_UNITS, "A_T, deep bed bins")
            n_points["A_T_deep"] = fit.n
            ranges["A_T_deep"] = {"gamma_dot": finite_range(x)}
    return Core(values, ranges, residuals, n_points, extra={"skipped": skipped})
