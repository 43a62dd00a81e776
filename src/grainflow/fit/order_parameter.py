"""Collapse of rho vs delta over pressures and the fit of the fluid branch: ``order_parameter.json``.

Data: every "flowing" step of every thin ramp (both branches), x = delta =
applied F/(L_x P) (exact), y = rho with rho_se.  Model: the stable fluid branch
of [FF], rho = rho_* (1 - sqrt(1 - exp(-A (delta^2 - delta_*^2)))), continued at
rho_* below delta_* (the saddle-node value) so that a flowing point below the
fitted delta_* pulls toward the merging point instead of being undefined.
Weighted least squares for (rho_*, A, delta_*), bounds rho_* in (0.05, 1),
A in (0.1, 1000), delta_* in (0.005, 2); the sqrt edge at delta_* makes local
minima, so the fit starts from the paper's values and from a small grid around
the smallest flowing delta and keeps the lowest chi2.  The collapse is quantified by the rms
residual of each pressure against the common fit.
"""

import numpy as np

from grainflow.fit.common import TooFewPoints, pressure_key, weighted_fit
from grainflow.fit.data import arr, se, thin_steps
from grainflow.fit.driver import Core, Value, finite_range
from grainflow.theory.order_parameter import A_PAPER, DELTA_STAR, RHO_STAR, fluid_branch

__all__ = ["core", "METHOD", "PARAMS", "GROUPS", "branch_model"]

METHOD = ("weighted least squares of rho vs applied delta over the flowing steps of all pressures to the "
          "fluid branch rho_*(1 - sqrt(1 - exp(-A(delta^2 - delta_*^2)))) (rho_* below delta_*)")


#: the groups of reduced files this fit reads
GROUPS = ("thin",)
PARAMS = {"p0": None}
#: the constants one thin ramp alone determines: their spread over ramps is an error (fit.driver)
REPLICAS = ("rho_star", "A", "delta_star")


def branch_model(delta, rho_star, A, delta_star):
    """Fluid branch of [FF] continued at rho_* below delta_* (see the module docstring)."""
    return fluid_branch(delta, rho_star, A, delta_star, clip=True)


def core(thin, deep, params):
    """Fit rho_*, A, delta_* to the flowing steps of the thin files."""
    if not thin:
        raise ValueError("fit order-parameter needs at least one --thin file")
    xs, ys, ss, ps = [], [], [], []
    for ds in thin:
        lab = thin_steps(ds)
        m = lab["state"] == "flowing"
        xs.append(lab["delta"][m])
        ys.append(arr(ds, "rho")[m])
        ss.append(se(ds, "rho")[m])
        ps.append(np.full(int(m.sum()), lab["P"]))
    x, y, s, P = (np.concatenate(a) for a in (xs, ys, ss, ps))
    if params.get("p0"):
        starts = [list(params["p0"])]
    else:
        dmin = float(np.min(x)) if x.size else DELTA_STAR
        starts = [[RHO_STAR, A_PAPER, DELTA_STAR]] + [[r, A_PAPER, d] for r in (0.45, 0.7)
                                                       for d in (0.8 * dmin, dmin, 1.1 * dmin)]
    fit = None
    data_range = {"delta": finite_range(x), "rho": finite_range(y), "P": finite_range(P)}
    try:
        for p0 in starts:
            trial = weighted_fit(branch_model, x, y, s, p0, bounds=([0.05, 0.1, 0.005], [1.0, 1000.0, 2.0]))
            if fit is None or trial.chi2 < fit.chi2:
                fit = trial
    except TooFewPoints as err:
        return Core({}, data_range, {}, int(np.isfinite(y).sum()), extra={"skipped": {"rho_star": str(err)}})
    rho_star, A, delta_star = fit.params
    e_rs, e_A, e_ds = fit.stderr
    values = {
        "rho_star": Value(rho_star, e_rs, "1", "rho_* of the fluid branch of [FF]"),
        "A": Value(A, e_A, "1", "A of the fluid branch of [FF]"),
        "delta_star": Value(delta_star, e_ds, "1", "delta_* (saddle-node of the fluid branch)"),
    }
    res = fit.residuals
    Pm = P[fit.mask]
    per_P = {}
    for p in np.unique(Pm):
        r = res[Pm == p]
        per_P[f"P{pressure_key(p)}"] = float(np.sqrt(np.mean(r * r)))
        values[f"rms_residual_P{pressure_key(p)}"] = Value(per_P[f"P{pressure_key(p)}"], None, "1",
                                                           "rms of rho - fit at this pressure (collapse)")
    residuals = {"delta": x[fit.mask].tolist(), "P": Pm.tolist(), "rho": y[fit.mask].tolist(),
                 "rho_minus_fit": (-res).tolist(), "chi2": fit.chi2, "dof": fit.dof, "birge_ratio": fit.birge,
                 "rms_per_pressure": per_P}
    # bootstrap replicates start from this optimum (no multistart needed there)
    return Core(values, data_range, residuals, fit.n, extra={"_boot_params": {"p0": fit.params.tolist()}})
