"""The continuum model against one deep MD run: the fit of D and the solved profiles.

The model (:mod:`grainflow.theory.continuum`) gives a stationary rho(y) for each
D and, through the constitutive relation, u(y).  The MD run gives rho, u and nu
per bin (a reduced deep file, docs/interfaces.md section 3).  The fit:

1. The MD order parameter saturates below 1 at depth (its plateau rho_inf,
   the median over the lowest ``plateau_fraction`` of the bed), while the
   model's solid is rho = 1.  The model is compared with rho_MD / rho_inf, so
   that the plateau does not weigh on D; rho_inf is reported.
2. D is scanned on a log grid of ``D_grid`` points over ``D_bounds`` before any
   refinement.  Above some D diffusion wipes out the fluid layer (min rho of
   the model > 0.5 everywhere): the smallest such grid D is the cliff,
   ``D_cliff``.  A minimum on the last grid point below the cliff, or at a
   bound, does not determine D ("undetermined", D_fit = NaN).
3. Three objectives: rho only (the mean squared difference of rho), u only
   (that of u / max u_MD) and both (their sum).  D_fit is the rho objective's
   (D sets the interface width, which rho shows directly); its statistical
   error is the curvature error of that objective in log10 D with the larger
   of the residual variance and the data's own mean squared error as the noise
   level (Delta chi2 = 1 for chi2 = n S / noise);
   the spread of the determined objectives' D about it is the systematic
   error ``D_fit_sys``.
4. The run's steadiness (the reduced file's ``steady``) is carried over: the
   claims treat a fit on a run that is not steady as not established.
"""

import json

import numpy as np
from scipy.optimize import minimize_scalar

from grainflow.theory import spectral
from grainflow.theory.continuum import ConvergenceError, bin_width, mass_above, solve_stationary, velocity_profile
from grainflow.theory.order_parameter import A_PAPER, DELTA_STAR, MU_F, Q_EXPONENT, RHO_STAR, check_model

__all__ = ["CONTINUUM_DEFAULTS", "check_continuum_params", "DeepProfile", "deep_profile_from_dataset",
           "scan_diffusion", "solve_deep_run", "OBJECTIVES", "interface_width", "md_interface_width"]

#: the objectives of the D fit, the first the one D_fit reports
OBJECTIVES = ("rho", "u", "both")
#: a model profile with min rho above this has no fluid layer
FLUID_LEVEL = 0.5
#: the interface's edges in rho / rho_inf: fluid side, solid side
INTERFACE_LEVELS = (0.25, 0.75)

#: every key of the continuum params JSON with its default (None: required or from the file)
CONTINUUM_DEFAULTS = {
    "run": None,            # run id; must match the reduced file's `run` attribute
    "sigma_yx": "measured",  # |sigma_yx| [force/length]; "measured": the reduced file's sigma_yx_best
                             # (plate or bed, whichever is better determined); "plate": its plate value
    "D_paper": None,        # the paper's D for this run (null: none; the paper-D solve is skipped)
    "rho_star": RHO_STAR, "A": A_PAPER, "delta_star": DELTA_STAR,
    "q_exponent": Q_EXPONENT, "mu_f": MU_F,
    "modes": 64,            # cosine modes N
    "dt": 0.5,              # ETD1 time step
    "tol": 1e-8,            # stationarity: max|d rho/dt| < tol
    "max_time": 1e5,        # give up (ConvergenceError) after this time
    "D_bounds": [0.01, 1000.0],  # the D scan's range (log scale)
    "D_grid": 31,           # points of the log D scan
    "plateau_fraction": 0.25,  # the lowest fraction of the bed whose median rho is rho_inf
    "P_e": None,            # load on the bed's top, sigma_yy(H) (default: the reduced file's P_e)
    "g": 1.0,               # gravity
    "nu_min": 0.05,         # bed = bins from the first to the last with nu >= nu_min (files without surfaces)
    "convergence_study": True,  # store N/2, N, 2N and dt, dt/4 differences as attributes
}


def check_continuum_params(params):
    """Fill defaults and validate the continuum params (dict); unknown keys are an error."""
    unknown = sorted(set(params) - set(CONTINUUM_DEFAULTS))
    if unknown:
        raise ValueError(f"continuum params: unknown key(s) {unknown}; allowed {sorted(CONTINUUM_DEFAULTS)}")
    p = dict(CONTINUUM_DEFAULTS)
    p.update(params)
    if not p["run"] or not isinstance(p["run"], str):
        raise ValueError(f"run = {p['run']!r} out of range: a run id string is required")
    if p["sigma_yx"] not in ("measured", "plate"):
        s = float(p["sigma_yx"])
        if not (np.isfinite(s) and s != 0):
            raise ValueError(f"sigma_yx = {p['sigma_yx']!r} out of range: a finite nonzero stress, "
                             "\"measured\" or \"plate\"")
        p["sigma_yx"] = abs(s)
    if p["D_paper"] is not None:
        p["D_paper"] = float(p["D_paper"])
        if not p["D_paper"] > 0:
            raise ValueError(f"D_paper = {p['D_paper']!r} out of range: must be > 0 or null")
    check_model(p["rho_star"], p["A"], p["delta_star"])
    for key in ("q_exponent", "mu_f", "dt", "tol", "max_time", "g"):
        v = float(p[key])
        if not (np.isfinite(v) and (v > 0 or (key == "g" and v >= 0))):
            raise ValueError(f"{key} = {p[key]!r} out of range: must be finite and > 0")
        p[key] = v
    for key, lo, hi in (("modes", 8, 4096), ("D_grid", 5, 1000)):
        v = p[key]
        if isinstance(v, bool) or int(v) != v or not lo <= int(v) <= hi:
            raise ValueError(f"{key} = {v!r} out of range: an integer in [{lo}, {hi}]")
        p[key] = int(v)
    lo, hi = (float(v) for v in p["D_bounds"])
    if not 0 < lo < hi < np.inf:
        raise ValueError(f"D_bounds = {p['D_bounds']!r} out of range: need 0 < lo < hi < inf")
    p["D_bounds"] = [lo, hi]
    if not 0 < float(p["plateau_fraction"]) <= 0.5:
        raise ValueError(f"plateau_fraction = {p['plateau_fraction']!r} out of range: allowed 0 < f <= 0.5")
    if not 0 <= float(p["nu_min"]) < 1:
        raise ValueError(f"nu_min = {p['nu_min']!r} out of range: allowed 0 <= nu_min < 1")
    if p["P_e"] is not None:
        if not (np.isfinite(float(p["P_e"])) and float(p["P_e"]) >= 0):
            raise ValueError(f"P_e = {p['P_e']!r} out of range: must be finite and >= 0")
        p["P_e"] = float(p["P_e"])
    return p


class DeepProfile:
    """The MD profile of one deep run restricted to the granular bed.

    Attributes: y (bin centres in the bed, measured from the bed bottom y_lo [d]),
    H (bed height), nu, rho, rho_se, u, u_se (arrays over y), sigma_yy_md (or None),
    P_e, sigma_yx_plate, sigma_yx_best (+ source), steady, run, y_lo.
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)


def _var(ds, name, index):
    if name not in ds:
        return None
    return np.asarray(ds[name].values, dtype=float)[index]


def _attr(ds, name):
    if name not in ds.attrs:
        raise ValueError(f"reduced deep file lacks the attribute {name!r}")
    return ds.attrs[name]


def bed_bins(ds, nu_min=0.05):
    """The MD bins of a reduced deep dataset inside the granular bed: (indices, y_lo, y_hi).

    The bed is [y_bottom_surface, y_top_surface] (the plate surfaces, attributes of
    the reduced file) when they are given and finite, else the bins from the first
    to the last with nu >= nu_min; a bin is in it when its centre is.  Raises
    ValueError when fewer than 4 bins remain.
    """
    if "nu" not in ds:
        raise ValueError("reduced deep file lacks the variable 'nu'")
    y = np.asarray(ds["y"].values, dtype=float)
    h = bin_width(y)
    nu = np.nan_to_num(np.asarray(ds["nu"].values, dtype=float), nan=0.0)
    lo_s = float(ds.attrs.get("y_bottom_surface", np.nan))
    hi_s = float(ds.attrs.get("y_top_surface", np.nan))
    if np.isfinite(lo_s) and np.isfinite(hi_s) and hi_s > lo_s:
        y_lo, y_hi = lo_s, hi_s
    else:
        dense = np.flatnonzero(nu >= nu_min)
        if dense.size < 4:
            raise ValueError(f"only {dense.size} bin(s) have nu >= nu_min = {nu_min}: no bed to solve on")
        y_lo, y_hi = y[dense[0]] - h / 2, y[dense[-1]] + h / 2
    idx = np.flatnonzero((y > y_lo) & (y < y_hi))
    if idx.size < 4:
        raise ValueError(f"only {idx.size} bin(s) between y = {y_lo:.4g} and {y_hi:.4g}: no bed to solve on")
    return idx, y_lo, y_hi


def deep_profile_from_dataset(ds, nu_min=0.05):
    """Cut a reduced deep dataset (interfaces.md 3) to the granular bed (:func:`bed_bins`).
    Raises ValueError naming what is missing."""
    for name in ("nu", "rho", "u"):
        if name not in ds:
            raise ValueError(f"reduced deep file lacks the variable {name!r}")
    for name in ("y_bottom_surface", "y_top_surface"):
        _attr(ds, name)
    y = np.asarray(ds["y"].values, dtype=float)
    nu = np.nan_to_num(np.asarray(ds["nu"].values, dtype=float), nan=0.0)
    idx, y_lo, y_hi = bed_bins(ds, nu_min)
    zeros = np.zeros(idx.size)
    rho_se = _var(ds, "rho_se", idx)
    u_se = _var(ds, "u_se", idx)
    return DeepProfile(
        run=str(_attr(ds, "run")), y_lo=y_lo, H=y_hi - y_lo, y=y[idx] - y_lo,
        nu=nu[idx], rho=_var(ds, "rho", idx), rho_se=zeros if rho_se is None else rho_se,
        u=_var(ds, "u", idx), u_se=zeros if u_se is None else u_se,
        sigma_yy_md=_var(ds, "sigma_yy", idx), P_e=float(_attr(ds, "P_e")),
        sigma_yx_plate=float(_attr(ds, "sigma_yx_plate")), sigma_yx_best=float(_attr(ds, "sigma_yx_best")),
        sigma_yx_best_source=str(_attr(ds, "sigma_yx_best_source")), steady=int(_attr(ds, "steady")),
    )


def plateau(prof, fraction):
    """rho_inf: the median MD rho over the lowest ``fraction`` of the bed, and the
    standard deviation of those bins (a measure of how flat the plateau is)."""
    low = np.isfinite(prof.rho) & (prof.y <= fraction * prof.H)
    if low.sum() < 2:
        raise ValueError(f"fewer than 2 finite rho bins in the lowest {fraction:g} of the bed: no plateau")
    vals = prof.rho[low]
    return float(np.median(vals)), float(np.std(vals, ddof=1))


def interface_width(y, rho, rho_se=None, lo=INTERFACE_LEVELS[0], hi=INTERFACE_LEVELS[1]):
    """Width [d] of the solid-fluid interface of a profile rho(y) with the fluid on top
    (rho over its deep plateau, so that the solid is 1: rho_MD / rho_inf, or a model's rho).

    From the height where rho, going up, falls through ``hi`` for the last time to the
    first height above it where it falls through ``lo``, each crossing interpolated
    linearly between the bins.  Returns (width, se) with se from ``rho_se`` (per bin,
    in rho's units) through the local slope at each crossing, the two crossings in
    quadrature (NaN without rho_se); None when rho never reaches ``hi`` or never falls
    to ``lo`` above it.
    """
    y, rho = np.asarray(y, dtype=float), np.asarray(rho, dtype=float)
    se = np.full(y.shape, np.nan) if rho_se is None else np.asarray(rho_se, dtype=float)
    ok = np.isfinite(y) & np.isfinite(rho)
    order = np.argsort(y[ok])
    y, rho, se = y[ok][order], rho[ok][order], se[ok][order]
    solid = np.flatnonzero(rho >= hi)
    if not solid.size or solid[-1] == y.size - 1:
        return None
    k = solid[-1]
    fluid = np.flatnonzero(rho[k + 1:] <= lo)
    if not fluid.size:
        return None
    j = k + 1 + int(fluid[0])

    def crossing(a, level):  # rho[a] >= level >= rho[a + 1], not both equal
        f = (rho[a] - level) / (rho[a] - rho[a + 1])
        slope = abs(rho[a + 1] - rho[a]) / (y[a + 1] - y[a])
        return y[a] + f * (y[a + 1] - y[a]), ((1.0 - f) * se[a] + f * se[a + 1]) / slope

    y_hi, se_hi = crossing(k, hi)
    y_lo, se_lo = crossing(j - 1, lo)
    return float(y_lo - y_hi), float(np.hypot(se_hi, se_lo))


def md_interface_width(ds, plateau_fraction=CONTINUUM_DEFAULTS["plateau_fraction"], nu_min=0.05):
    """Interface width of a reduced deep file's MD profile (:func:`interface_width` of
    rho / rho_inf over the bed of :func:`bed_bins`, rho_inf its :func:`plateau`, as the
    D fit takes them).  Returns (width, se, rho_inf) [d, d, 1], or None when the file has
    no rho, no bed, no plateau or no interface."""
    if "rho" not in ds:
        return None
    try:
        idx, y_lo, y_hi = bed_bins(ds, nu_min)
    except ValueError:
        return None
    y = np.asarray(ds["y"].values, dtype=float)[idx] - y_lo
    rho = np.asarray(ds["rho"].values, dtype=float)[idx]
    rho_se = np.asarray(ds["rho_se"].values, dtype=float)[idx] if "rho_se" in ds else None
    try:
        rho_inf, _ = plateau(DeepProfile(y=y, rho=rho, H=y_hi - y_lo), plateau_fraction)
    except ValueError:
        return None
    if not rho_inf > 0:
        return None
    got = interface_width(y, rho / rho_inf, None if rho_se is None else rho_se / rho_inf)
    return None if got is None else (got[0], got[1], rho_inf)


def _curvature_error(S, x0, lo, hi, n, noise_var=0.0):
    """Statistical error of the minimum x0 of the mean squared residual S(x) (x = log10 D):
    chi2 = n S / s2 with s2 the larger of S_min and the data's own mean squared
    error ``noise_var``, Delta chi2 = 1 -> dx = sqrt(2 s2 / (n S''))."""
    h = 0.02
    xm, xp = max(lo, x0 - h), min(hi, x0 + h)
    xs = np.array([xm, 0.5 * (xm + xp), xp])
    cs = np.array([S(x) for x in xs])
    curv = 2.0 * np.polyfit(xs, cs, 2)[0]
    s2 = max(min(S(x0), cs.min()), float(noise_var), 1e-300)
    if not curv > 0 or n < 2:
        return np.nan
    return float(np.sqrt(2.0 * s2 / (n * curv)))


def scan_diffusion(objective, fluid, bounds, n_grid, n_points, noise_var=0.0):
    """Grid scan then bounded refinement of D for one objective.

    objective: D -> mean squared residual; fluid: D -> True when the model
    keeps a fluid layer; bounds: (D_lo, D_hi); n_points: residuals per
    objective value; noise_var: the data's own mean squared error in the
    objective's units (a floor for the noise level of the error estimate).
    Returns dict(D, D_se, S, status, D_cliff, grid) with
    status "determined", "at bound", "at cliff" or "no fluid layer" (D and
    D_se NaN unless determined); grid: [[D, S or None, fluid], ...].
    """
    lo, hi = np.log10(bounds[0]), np.log10(bounds[1])
    xs = np.linspace(lo, hi, n_grid)
    has = np.array([bool(fluid(10.0 ** x)) for x in xs])
    S = np.array([objective(10.0 ** x) if f else np.inf for x, f in zip(xs, has)])
    cliff = next((10.0 ** x for x, f in zip(xs, has) if not f), None)
    grid = [[float(10.0 ** x), (float(s) if np.isfinite(s) else None), bool(f)] for x, s, f in zip(xs, S, has)]
    out = {"D": float("nan"), "D_se": float("nan"), "S": float("nan"), "D_cliff": cliff, "grid": grid}
    if not np.isfinite(S).any():
        return {**out, "status": "no fluid layer"}
    k = int(np.argmin(S))
    if k in (0, n_grid - 1):
        return {**out, "S": float(S[k]), "status": "at bound"}
    if not has[k + 1]:
        return {**out, "S": float(S[k]), "status": "at cliff"}
    res = minimize_scalar(lambda x: objective(10.0 ** x), bounds=(xs[k - 1], xs[k + 1]), method="bounded",
                          options={"xatol": 1e-3})
    x0 = float(res.x)
    se_x = _curvature_error(lambda x: objective(10.0 ** x), x0, xs[k - 1], xs[k + 1], n_points, noise_var)
    D = 10.0 ** x0
    return {**out, "D": D, "D_se": float(D * np.log(10.0) * se_x), "S": float(res.fun), "status": "determined"}


def solve_deep_run(ds, params, log=None):
    """Solve the continuum model for one reduced deep run and compare it with MD.

    ds: reduced deep dataset (interfaces.md 3); params: continuum params (see
    :data:`CONTINUUM_DEFAULTS`).  Returns an xarray.Dataset with, along ``y`` (the
    MD bins of the bed, height above the bed bottom), rho and u at the fitted D
    (at the cliff's last fluid D when undetermined: see D_fit_status), rho_paper
    and u_paper at the paper's D (if given), rho_md, rho_md_norm (over rho_inf),
    u_md (+ _se), sigma_yy and delta; along ``y_grid`` the nodal solution;
    attributes D_fit, D_fit_se, D_fit_sys, D_fit_status, D_cliff, D_by_objective,
    rho_inf, steady, the rms differences and the convergence study.
    """
    import xarray as xr

    p = check_continuum_params(params)
    say = log or (lambda msg: None)
    prof = deep_profile_from_dataset(ds, p["nu_min"])
    if prof.run != p["run"]:
        raise ValueError(f"run = {p['run']!r} does not match the reduced file's run {prof.run!r}")
    if p["sigma_yx"] == "measured":
        sigma_yx, sigma_source = abs(prof.sigma_yx_best), prof.sigma_yx_best_source
    elif p["sigma_yx"] == "plate":
        sigma_yx, sigma_source = abs(prof.sigma_yx_plate), "plate"
    else:
        sigma_yx, sigma_source = p["sigma_yx"], "params"
    top = float(p["P_e"] if p["P_e"] is not None else prof.P_e)
    model = (p["rho_star"], p["A"], p["delta_star"])
    H = prof.H
    rho_inf, rho_inf_sd = plateau(prof, p["plateau_fraction"])
    rho_norm = prof.rho / rho_inf
    ok_r = np.isfinite(rho_norm)
    ok_u = np.isfinite(prof.u)
    if ok_r.sum() < 3:
        raise ValueError(f"run {p['run']}: fewer than 3 finite rho_md values in the bed")
    u_scale = float(np.nanmax(np.abs(prof.u))) or 1.0

    def stress(N):
        y_nodes = spectral.cosine_grid(H, N)
        syy = top + p["g"] * mass_above(prof.y, prof.nu, y_nodes, H)
        return y_nodes, syy, sigma_yx / syy

    def solve(D, N=None, dt=None):
        # always from the jammed initial state: with bistable reaction terms a warm
        # start could pin the front elsewhere and make the fit depend on the search path
        _, _, delta = stress(N or p["modes"])
        return solve_stationary(delta, H, D, dt=dt or p["dt"], tol=p["tol"], max_time=p["max_time"],
                                rho_star=model[0], A=model[1], delta_star=model[2])

    def at_md(rho_nodes):
        return spectral.evaluate(spectral.coefficients(rho_nodes), prof.y, H)

    def profiles(rho_nodes):
        return at_md(rho_nodes), velocity_profile(rho_nodes, prof.y, H, sigma_yx, p["mu_f"], p["q_exponent"])

    cache, failed = {}, []

    def model_at(D):
        key = round(float(np.log10(D)), 10)
        if key not in cache:
            try:
                cache[key] = profiles(solve(D)[0])
            except ConvergenceError:
                failed.append(float(D))
                cache[key] = None
        return cache[key]

    def fluid(D):
        m = model_at(D)
        return m is not None and float(np.min(m[0])) < FLUID_LEVEL

    def objective(name):
        def S(D):
            m = model_at(D)
            if m is None:
                return 1e300
            sr = float(np.mean((m[0][ok_r] - rho_norm[ok_r]) ** 2))
            su = float(np.mean(((m[1][ok_u] - prof.u[ok_u]) / u_scale) ** 2)) if ok_u.any() else np.nan
            return {"rho": sr, "u": su, "both": sr + su}[name]
        return S

    n_points = {"rho": int(ok_r.sum()), "u": int(ok_u.sum()), "both": int(ok_r.sum() + ok_u.sum())}
    var_r = float(np.nanmean((prof.rho_se[ok_r] / rho_inf) ** 2))
    var_u = float(np.nanmean((prof.u_se[ok_u] / u_scale) ** 2)) if ok_u.any() else 0.0
    noise = {"rho": var_r, "u": var_u, "both": var_r + var_u}
    fits = {name: scan_diffusion(objective(name), fluid, p["D_bounds"], p["D_grid"], n_points[name], noise[name])
            for name in OBJECTIVES}
    main = fits["rho"]
    logs = [np.log10(f["D"]) for f in fits.values() if f["status"] == "determined"]
    D_sys = (float(main["D"] * np.log(10.0) * np.max(np.abs(np.array(logs) - np.log10(main["D"]))))
             if main["status"] == "determined" and len(logs) > 1 else float("nan"))
    say(f"continuum {p['run']}: D_fit = {main['D']:.4g} +- {main['D_se']:.2g} (stat) +- {D_sys:.2g} (sys), "
        f"{main['status']}; cliff at D = {main['D_cliff']}; rho_inf = {rho_inf:.3f}")
    # the profiles shown: at D_fit, or at the last fluid grid point below the cliff when undetermined
    if main["status"] == "determined":
        D_show = main["D"]
    else:
        fluid_grid = [g[0] for g in main["grid"] if g[2]]
        D_show = fluid_grid[-1] if fluid_grid else p["D_bounds"][0]
    rho_fit, info_fit = solve(D_show)
    y_nodes, syy_nodes, delta_nodes = stress(p["modes"])

    def rms(a, b):
        m = np.isfinite(a) & np.isfinite(b)
        return float(np.sqrt(np.mean((a[m] - b[m]) ** 2))) if m.any() else float("nan")

    rho_y, u_y = profiles(rho_fit)
    u_grid = velocity_profile(rho_fit, y_nodes, H, sigma_yx, p["mu_f"], p["q_exponent"])
    attrs = {
        "run": p["run"], "D_fit": main["D"], "D_fit_se": main["D_se"], "D_fit_sys": D_sys,
        "D_fit_status": main["status"], "D_fit_objective": "rho",
        "D_fit_at_bound": int(main["status"] != "determined"),
        "D_cliff": float("nan") if main["D_cliff"] is None else float(main["D_cliff"]),
        "D_shown": float(D_show),
        "D_by_objective": json.dumps({k: {"D": (v["D"] if np.isfinite(v["D"]) else None),
                                          "D_se": (v["D_se"] if np.isfinite(v["D_se"]) else None),
                                          "status": v["status"], "S": v["S"] if np.isfinite(v["S"]) else None}
                                      for k, v in fits.items()}),
        "D_scan": json.dumps({k: v["grid"] for k, v in fits.items()}),
        "rho_inf": rho_inf, "rho_inf_sd": rho_inf_sd, "steady": int(prof.steady),
        "rho_rms_fit": rms(rho_y, rho_norm), "u_rms_fit": rms(u_y, prof.u),
        "D_fit_failed_solves": json.dumps(sorted(set(failed))),
        "sigma_yx_used": sigma_yx, "sigma_yx_source": sigma_source, "P_e_used": top, "H": H,
        "y_bottom": prof.y_lo,
        "stationary_residual": info_fit["residual"], "stationary_time": info_fit["t"],
        "stabilisation_S": info_fit["S"],
        "rho_overshoot": float(max(0.0, np.max(rho_fit) - 1.0, -np.min(rho_fit))),
        "criterion": "max|D rho'' + F(rho, delta)| < tol at the nodes",
        "params": json.dumps(p),
    }
    data = {
        "rho": ("y", rho_y), "u": ("y", u_y), "rho_md": ("y", prof.rho), "rho_md_se": ("y", prof.rho_se),
        "rho_md_norm": ("y", rho_norm),
        "u_md": ("y", prof.u), "u_md_se": ("y", prof.u_se), "nu_md": ("y", prof.nu),
        "sigma_yy": ("y", top + p["g"] * mass_above(prof.y, prof.nu, prof.y, H)),
        "rho_grid": ("y_grid", rho_fit), "u_grid": ("y_grid", u_grid),
        "delta_grid": ("y_grid", delta_nodes), "sigma_yy_grid": ("y_grid", syy_nodes),
    }
    data["delta"] = ("y", sigma_yx / data["sigma_yy"][1])
    if prof.sigma_yy_md is not None:
        data["sigma_yy_md"] = ("y", prof.sigma_yy_md)
        attrs["sigma_yy_rms_vs_md"] = rms(data["sigma_yy"][1], prof.sigma_yy_md)
    if p["D_paper"] is not None:
        r_p, u_p = profiles(solve(p["D_paper"])[0])
        data["rho_paper"] = ("y", r_p)
        data["u_paper"] = ("y", u_p)
        attrs.update(D_paper=p["D_paper"], rho_rms_paper=rms(r_p, rho_norm), u_rms_paper=rms(u_p, prof.u))
    else:
        attrs.update(D_paper=float("nan"), rho_rms_paper=float("nan"), u_rms_paper=float("nan"))
    if p["convergence_study"]:
        attrs.update(convergence_study(solve, D_show, p["modes"], p["dt"]))
    units = {"rho": ("1", "order parameter, continuum solve at D_fit (D_shown when undetermined)"),
             "u": ("sqrt(d g)", "horizontal velocity, continuum solve at D_fit (D_shown when undetermined)"),
             "rho_md": ("1", "order parameter, MD"), "rho_md_se": ("1", "standard error of rho_md"),
             "rho_md_norm": ("1", "order parameter, MD, over its deep plateau rho_inf (what the fit compares)"),
             "u_md": ("sqrt(d g)", "horizontal velocity, MD"), "u_md_se": ("sqrt(d g)", "standard error of u_md"),
             "nu_md": ("1", "area fraction, MD"),
             "sigma_yy": ("m g/d", "normal stress P_top + g * mass above y"),
             "delta": ("1", "stress ratio |sigma_yx|/sigma_yy"),
             "rho_paper": ("1", "order parameter, continuum solve at D_paper"),
             "u_paper": ("sqrt(d g)", "horizontal velocity, continuum solve at D_paper"),
             "rho_grid": ("1", "order parameter at the cosine nodes (D_shown)"),
             "u_grid": ("sqrt(d g)", "velocity at the cosine nodes (D_shown)"),
             "delta_grid": ("1", "stress ratio at the cosine nodes"),
             "sigma_yy_grid": ("m g/d", "normal stress at the cosine nodes"),
             "sigma_yy_md": ("m g/d", "normal stress, MD")}
    out = xr.Dataset({k: xr.Variable(*v) for k, v in data.items()},
                     coords={"y": ("y", prof.y), "y_grid": ("y_grid", y_nodes)}, attrs=attrs)
    for name, (unit, long_name) in units.items():
        if name in out:
            out[name].attrs.update(units=unit, long_name=long_name)
    out["y"].attrs.update(units="d", long_name="height above the bottom of the bed")
    out["y_grid"].attrs.update(units="d", long_name="cosine collocation nodes (height above the bed bottom)")
    return out


def convergence_study(solve, D, modes, dt):
    """Resolution study of the stationary rho, returned as JSON attributes.

    solve(D, N, dt) -> (nodal rho, info).  Modes: max |rho_N - rho_2N| for N/2 and
    N against 2N, each cosine series evaluated on 4N points of the domain (a
    series depends on y/H only, so H = 1 is used).  Time step: max nodal
    |rho(dt/4) - rho(dt)| (zero up to the tolerance by construction of ETD1).
    """
    ref = spectral.coefficients(solve(D, 2 * modes, dt)[0])
    ys = (np.arange(4 * modes) + 0.5) / (4 * modes)
    diffs = []
    for N in (modes // 2, modes):
        a = spectral.coefficients(solve(D, N, dt)[0])
        diffs.append([N, float(np.max(np.abs(spectral.evaluate(a, ys, 1.0) - spectral.evaluate(ref, ys, 1.0))))])
    rho_dt = solve(D, modes, dt / 4)[0]
    rho_base = solve(D, modes, dt)[0]
    return {"convergence_modes": json.dumps({"reference_modes": 2 * modes, "max_abs_diff": diffs}),
            "convergence_dt": json.dumps({"dt": dt, "dt_fine": dt / 4,
                                          "max_abs_diff": float(np.max(np.abs(rho_dt - rho_base)))})}
