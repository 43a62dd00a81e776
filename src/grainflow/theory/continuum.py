"""Stationary deep-layer profiles of the order-parameter model (the paper's Sec. VI).

PDE ([GL1], SPEC.md 7), for the order parameter rho(y, t) on 0 <= y <= H
(y measured up from the bottom of the granular bed):

    d rho/dt = D d2rho/dy2 + F(rho, delta(y)),
    F = -(rho - 1) (rho^2 - 2 rho_* rho + rho_*^2 exp(-A (delta^2 - delta_*^2))),

boundary conditions: d rho/dy = 0 at y = 0 and y = H (no flux).
Stress: sigma_yx = const (the measured plate value), delta(y) = |sigma_yx|/sigma_yy(y),
sigma_yy(y) = P_top + g int_y^H (4/pi) nu(y') dy' from the measured MD density
(areal mass density of a grain is 4/pi since m = d^2).
Velocity: u(y) = int_0^y q(rho) |sigma_yx| / mu_f dy', q = (1 - rho)^a, u(0) = 0 (no slip).

Discretisation: cosine series on N cell-centred nodes (:mod:`grainflow.theory.spectral`),
which satisfies the no-flux ends exactly; the reaction is evaluated on the nodes
(pseudo-spectral).

Time stepping: stabilised first-order exponential time differencing (ETD1).
With a constant S >= max |dF/drho| (over 0 <= rho <= 1 and the nodes), the
linear part L_k = -(D k^2 + S) is integrated exactly and the rest,
N(rho) = F(rho) + S rho (non-decreasing in rho), explicitly:

    c^{n+1} = exp(L dt) c^n + dt phi_1(L dt) N^n,   phi_1(z) = (e^z - 1)/z.

Pure diffusion is then exact for any dt; the scheme stays bounded for any
dt (stiff steps are stable); a fixed point satisfies D rho'' + F = 0 exactly,
so the stationary state does not depend on dt.

Initial state: the jammed bed sheared from above (:func:`initial_jammed`); the
reaction is bistable, so the stationary state is the one reached from there,
always from there (no warm starts), so that it is a function of D alone.

Stationarity criterion: max_j |D rho'' + F(rho, delta)|(y_j) < tol, i.e. the
sup norm of d rho/dt of the PDE, checked every few steps.  Not reaching it
within ``max_time`` raises :class:`ConvergenceError`.
"""

import json
import math

import numpy as np
from scipy.interpolate import PchipInterpolator
from scipy.optimize import minimize_scalar

from grainflow.theory import spectral
from grainflow.theory.order_parameter import (
    check_model, free_energy_slope, free_energy_slope_drho, fluid_branch, RHO_STAR, A_PAPER,
    DELTA_STAR, Q_EXPONENT, MU_F,
)

__all__ = ["ConvergenceError", "OrderParameterSolver", "initial_jammed", "solve_stationary",
           "velocity_profile", "mass_above", "DeepProfile", "deep_profile_from_dataset",
           "fit_diffusion", "CONTINUUM_DEFAULTS", "check_continuum_params", "solve_deep_run"]


class ConvergenceError(RuntimeError):
    """The time stepping did not reach the stationarity criterion in the allowed time."""


def _phi1(z):
    """(e^z - 1)/z with its limit 1 at z = 0 (z <= 0 here)."""
    z = np.asarray(z, dtype=float)
    out = np.ones_like(z)
    nz = z != 0
    out[nz] = np.expm1(z[nz]) / z[nz]
    return out


class OrderParameterSolver:
    """ETD1 time stepper for [GL1] on a cosine grid (see the module docstring).

    delta: stress ratio at the N nodes, shape (N,); H: domain height [d];
    D: diffusion coefficient [d^2 per unit time], >= 0; dt: time step (> 0);
    rho_star, A, delta_star: constants of [FF]; reaction: False drops F
    (pure diffusion, for tests); stabilisation: S (default max |dF/drho|).
    """

    def __init__(self, delta, H, D, dt, rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR,
                 reaction=True, stabilisation=None):
        self.delta = np.asarray(delta, dtype=float)
        if self.delta.ndim != 1 or not np.all(np.isfinite(self.delta)):
            raise ValueError("delta must be a finite 1D array of nodal stress ratios")
        self.N = self.delta.size
        self.H = float(H)
        self.D = float(D)
        if not (self.D >= 0 and np.isfinite(self.D)):
            raise ValueError(f"D = {D!r} out of range: the diffusion coefficient must be finite and >= 0")
        self.dt = float(dt)
        if not (self.dt > 0 and np.isfinite(self.dt)):
            raise ValueError(f"dt = {dt!r} out of range: the time step must be finite and > 0")
        self.model = check_model(rho_star, A, delta_star)
        self.reaction = bool(reaction)
        if stabilisation is None:
            if self.reaction:
                grid = np.linspace(0.0, 1.0, 101)
                stabilisation = float(np.max(np.abs(
                    free_energy_slope_drho(grid[:, None], self.delta[None, :], *self.model))))
            else:
                stabilisation = 0.0
        self.S = float(stabilisation)
        if not self.S >= 0:
            raise ValueError(f"stabilisation = {stabilisation!r} out of range: must be >= 0")
        k = spectral.wavenumbers(self.H, self.N)
        self.k2 = k * k
        z = -(self.D * self.k2 + self.S) * self.dt
        self.expz = np.exp(z)
        self.phidt = self.dt * _phi1(z)

    def local_rate(self, rho):
        """F(rho, delta) at the nodes (zero when the reaction is off)."""
        if not self.reaction:
            return np.zeros_like(rho)
        return free_energy_slope(rho, self.delta, *self.model)

    def residual(self, rho):
        """d rho/dt of the PDE at the nodes: D rho'' + F(rho, delta)."""
        c = spectral.forward(rho)
        return spectral.inverse(-self.D * self.k2 * c) + self.local_rate(rho)

    def step(self, rho):
        """One ETD1 step: rho at t + dt from rho at t (nodal values, shape (N,))."""
        c = spectral.forward(rho)
        n = spectral.forward(self.local_rate(rho) + self.S * rho)
        return spectral.inverse(self.expz * c + self.phidt * n)

    def advance(self, rho, t_end):
        """Integrate from t = 0 to t_end (a whole number of steps, rounded up)."""
        rho = np.array(rho, dtype=float)
        nsteps = int(math.ceil(float(t_end) / self.dt - 1e-9))
        for _ in range(nsteps):
            rho = self.step(rho)
        return rho, nsteps * self.dt

    def to_stationary(self, rho, tol=1e-8, max_time=1e5, check_every=20):
        """Step until max|D rho'' + F| < tol; returns (rho, t, steps, residual).

        Raises ConvergenceError (naming the residual reached) past ``max_time``, and
        FloatingPointError if the state stops being finite.
        """
        tol = float(tol)
        if not tol > 0:
            raise ValueError(f"tol = {tol!r} out of range: must be > 0")
        rho = np.array(rho, dtype=float)
        steps = 0
        max_steps = int(math.ceil(float(max_time) / self.dt))
        res = float(np.max(np.abs(self.residual(rho))))
        while res >= tol:
            if steps >= max_steps:
                raise ConvergenceError(
                    f"[GL1] not stationary after t = {steps * self.dt:.4g} (max_time = {max_time}): "
                    f"max|d rho/dt| = {res:.3e} >= tol = {tol:.1e} (D = {self.D}, dt = {self.dt})")
            for _ in range(check_every):
                rho = self.step(rho)
            steps += check_every
            if not np.all(np.isfinite(rho)):
                raise FloatingPointError(f"[GL1] solution not finite at step {steps} (dt = {self.dt})")
            res = float(np.max(np.abs(self.residual(rho))))
        return rho, steps * self.dt, steps, res


def initial_jammed(delta, rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR):
    """Initial state of a jammed bed sheared from above: rho = 1 where the solid is
    linearly stable, the fluid branch where it is not (dF/drho(1) > 0)."""
    delta = np.asarray(delta, dtype=float)
    unstable = free_energy_slope_drho(1.0, delta, rho_star, A, delta_star) > 0
    fluid = fluid_branch(delta, rho_star, A, delta_star, clip=True)
    return np.where(unstable, fluid, 1.0)


def solve_stationary(delta, H, D, dt=0.5, tol=1e-8, max_time=1e5, rho0=None,
                     rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR):
    """Stationary rho at the nodes for nodal stress ratios ``delta`` (see the module docstring).

    rho0: initial nodal state (default :func:`initial_jammed`).  Returns
    (rho, info) with info = {"t", "steps", "residual", "S"}.
    """
    solver = OrderParameterSolver(delta, H, D, dt, rho_star, A, delta_star)
    if rho0 is None:
        rho0 = initial_jammed(delta, rho_star, A, delta_star)
    rho, t, steps, res = solver.to_stationary(rho0, tol=tol, max_time=max_time)
    return rho, {"t": t, "steps": steps, "residual": res, "S": solver.S}


def velocity_profile(rho_nodes, y, H, sigma_yx, mu_f=MU_F, q_exponent=Q_EXPONENT):
    """u(y) = int_0^y q(rho) |sigma_yx|/mu_f dy' from nodal rho (cosine series, exact integral).

    rho_nodes: stationary rho at the N nodes; y: where to evaluate [d from the bottom];
    sigma_yx: shear stress [force/length]; mu_f: fluid viscosity; q = (1 - rho)^q_exponent.
    rho is clipped to [0, 1] first (a spectral overshoot of a sharp front is not physical).
    """
    rho = np.clip(np.asarray(rho_nodes, dtype=float), 0.0, 1.0)
    rate = (1.0 - rho) ** float(q_exponent) * abs(float(sigma_yx)) / float(mu_f)
    return spectral.integrate(spectral.coefficients(rate), y, H)


def mass_above(y_bins, nu, y_eval, y_top):
    """Mass per length of grains above each y_eval: int_y^y_top (4/pi) nu dy' [d^2 per d].

    y_bins: bin centres (uniform spacing, ascending); nu: area fraction per bin (NaN -> 0);
    y_eval: evaluation heights; y_top: top of the bed (need not be a bin edge).  The
    piecewise-constant density is integrated exactly at bin edges and
    interpolated monotonically (PCHIP) between them, so sigma_yy is C^1.
    """
    y_bins = np.asarray(y_bins, dtype=float)
    nu = np.nan_to_num(np.asarray(nu, dtype=float), nan=0.0)
    h = _bin_width(y_bins)
    edges = np.concatenate([y_bins - h / 2, [y_bins[-1] + h / 2]])
    below = np.concatenate([[0.0], np.cumsum(4.0 / np.pi * nu * h)])
    interp = PchipInterpolator(edges, below, extrapolate=True)
    return float(interp(float(y_top))) - interp(np.asarray(y_eval, dtype=float))


def _bin_width(y):
    if y.size < 2:
        raise ValueError(f"y has {y.size} bin(s): a profile needs at least 2")
    dy = np.diff(y)
    if np.any(dy <= 0) or np.ptp(dy) > 1e-6 * abs(dy.mean()):
        raise ValueError("y bin centres must be ascending and uniformly spaced")
    return float(dy.mean())


# ---------------------------------------------------------------------------
# the deep-layer run: parameters, MD profile, D fit, output

#: every key of the continuum params JSON with its default (None: required or from the file)
CONTINUUM_DEFAULTS = {
    "run": None,            # run id; must match the reduced file's `run` attribute when it has one
    "sigma_yx": "plate",    # |sigma_yx| [force/length], or "plate": -sigma_yx_plate of the file
    "D_paper": None,        # the paper's D for this run (null: none; the paper-D solve is skipped)
    "rho_star": RHO_STAR, "A": A_PAPER, "delta_star": DELTA_STAR,
    "q_exponent": Q_EXPONENT, "mu_f": MU_F,
    "modes": 64,            # cosine modes N
    "dt": 0.5,              # ETD1 time step
    "tol": 1e-8,            # stationarity: max|d rho/dt| < tol
    "max_time": 1e5,        # give up (ConvergenceError) after this time
    "D_bounds": [0.01, 1000.0],  # bounded search of D (log scale)
    "P_e": None,            # load on the bed's top, sigma_yy(H) (default: the reduced file's P_e)
    "g": 1.0,               # gravity
    "nu_min": 0.05,         # bed = bins from the first to the last with nu >= nu_min
    "rho_se_floor": 0.01,   # added in quadrature to rho_se in the D fit (rho_se can be ~0 at depth)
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
    if p["sigma_yx"] != "plate":
        s = float(p["sigma_yx"])
        if not (np.isfinite(s) and s != 0):
            raise ValueError(f"sigma_yx = {p['sigma_yx']!r} out of range: a finite nonzero stress or \"plate\"")
        p["sigma_yx"] = abs(s)
    if p["D_paper"] is not None:
        p["D_paper"] = float(p["D_paper"])
        if not p["D_paper"] > 0:
            raise ValueError(f"D_paper = {p['D_paper']!r} out of range: must be > 0 or null")
    check_model(p["rho_star"], p["A"], p["delta_star"])
    for key in ("q_exponent", "mu_f", "dt", "tol", "max_time", "g", "rho_se_floor"):
        v = float(p[key])
        if not (np.isfinite(v) and (v > 0 or (key in ("g", "rho_se_floor") and v >= 0))):
            raise ValueError(f"{key} = {p[key]!r} out of range: must be finite and > 0")
        p[key] = v
    modes = p["modes"]
    if isinstance(modes, bool) or int(modes) != modes or not 8 <= int(modes) <= 4096:
        raise ValueError(f"modes = {modes!r} out of range: an integer in [8, 4096]")
    p["modes"] = int(modes)
    lo, hi = (float(v) for v in p["D_bounds"])
    if not 0 < lo < hi < np.inf:
        raise ValueError(f"D_bounds = {p['D_bounds']!r} out of range: need 0 < lo < hi < inf")
    p["D_bounds"] = [lo, hi]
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
    P_e, sigma_yx_plate, run, y_lo.
    """

    def __init__(self, **kw):
        self.__dict__.update(kw)


def _var(ds, name, index):
    if name not in ds:
        return None
    return np.asarray(ds[name].values, dtype=float)[index]


def deep_profile_from_dataset(ds, nu_min=0.05):
    """Cut a reduced deep dataset (interfaces.md 3) to the granular bed.

    The bed is [y_bottom_surface, y_top_surface] (the plate surfaces, attributes of
    the reduced file) when the file has them, else the bins from the first to the
    last with nu >= nu_min.  MD bins whose centres lie in the bed are compared.
    Raises ValueError naming what is missing.
    """
    for name in ("nu", "rho", "u"):
        if name not in ds:
            raise ValueError(f"reduced deep file lacks the variable {name!r}")
    y = np.asarray(ds["y"].values, dtype=float)
    h = _bin_width(y)
    nu = np.nan_to_num(np.asarray(ds["nu"].values, dtype=float), nan=0.0)
    attrs = ds.attrs
    lo_s, hi_s = attrs.get("y_bottom_surface"), attrs.get("y_top_surface")
    if lo_s is not None and hi_s is not None and np.isfinite(lo_s) and np.isfinite(hi_s) and hi_s > lo_s:
        y_lo, y_hi = float(lo_s), float(hi_s)
    else:
        dense = np.flatnonzero(nu >= nu_min)
        if dense.size < 4:
            raise ValueError(f"only {dense.size} bin(s) have nu >= nu_min = {nu_min}: no bed to solve on")
        y_lo, y_hi = y[dense[0]] - h / 2, y[dense[-1]] + h / 2
    idx = np.flatnonzero((y > y_lo) & (y < y_hi))
    if idx.size < 4:
        raise ValueError(f"only {idx.size} bin(s) between y = {y_lo:.4g} and {y_hi:.4g}: no bed to solve on")
    zeros = np.zeros(idx.size)
    rho_se = _var(ds, "rho_se", idx)
    u_se = _var(ds, "u_se", idx)
    return DeepProfile(
        run=str(attrs.get("run", "")), y_lo=y_lo, H=y_hi - y_lo, y=y[idx] - y_lo,
        nu=nu[idx], rho=_var(ds, "rho", idx), rho_se=zeros if rho_se is None else rho_se,
        u=_var(ds, "u", idx), u_se=zeros if u_se is None else u_se,
        sigma_yy_md=_var(ds, "sigma_yy", idx),
        P_e=float(attrs["P_e"]) if "P_e" in attrs and np.isfinite(attrs["P_e"]) else None,
        sigma_yx_plate=float(attrs["sigma_yx_plate"]) if "sigma_yx_plate" in attrs else None,
    )


def fit_diffusion(chi2, bounds, n_points, xatol=2e-3):
    """Bounded least-squares search of D on a log scale, with its standard error.

    chi2: function D -> sum of squared weighted residuals; bounds: (D_lo, D_hi);
    n_points: number of residuals.  The error comes from the curvature of chi2 in
    log10 D (Delta chi2 = 1), scaled by sqrt(chi2_min/(n - 1)) when that exceeds 1.
    Returns dict(D, D_se, chi2, at_bound).
    """
    lo, hi = np.log10(bounds[0]), np.log10(bounds[1])
    res = minimize_scalar(lambda x: chi2(10.0 ** x), bounds=(lo, hi), method="bounded",
                          options={"xatol": xatol})
    x0 = float(res.x)
    c0 = float(res.fun)
    h = 0.02
    xm, xp = max(lo, x0 - h), min(hi, x0 + h)
    if xp - xm < 1.5 * h:
        xm, xp = (lo, lo + 2 * h) if x0 - lo < hi - x0 else (hi - 2 * h, hi)
    xs = np.array([xm, 0.5 * (xm + xp), xp])
    cs = np.array([chi2(10.0 ** x) for x in xs])
    curv = np.polyfit(xs, cs, 2)[0]
    se_x = 1.0 / np.sqrt(curv) if curv > 0 else np.nan
    birge = np.sqrt(c0 / max(n_points - 1, 1))
    se_x *= max(1.0, birge)
    D = 10.0 ** x0
    at_bound = bool(x0 - lo < 5 * xatol or hi - x0 < 5 * xatol)
    return {"D": D, "D_se": float(D * np.log(10.0) * se_x), "chi2": c0, "birge": float(birge),
            "at_bound": at_bound}


def solve_deep_run(ds, params, log=None):
    """Solve the continuum model for one reduced deep run and compare it with MD.

    ds: reduced deep dataset (interfaces.md 3); params: continuum params (see
    :data:`CONTINUUM_DEFAULTS`).  Returns an xarray.Dataset with, along ``y`` (the
    MD bins of the bed, height above the bed bottom), rho and u at the fitted D,
    rho_paper and u_paper at the paper's D (if given), rho_md, u_md (+ _se),
    sigma_yy and delta; along ``y_grid`` the nodal solution; attributes
    D_fit, D_fit_se, D_paper, rho_rms_fit, rho_rms_paper, u_rms_fit, u_rms_paper
    and the convergence study.
    """
    import xarray as xr

    p = check_continuum_params(params)
    say = log or (lambda msg: None)
    prof = deep_profile_from_dataset(ds, p["nu_min"])
    if prof.run and prof.run != p["run"]:
        raise ValueError(f"run = {p['run']!r} does not match the reduced file's run {prof.run!r}")
    if p["sigma_yx"] == "plate":
        if prof.sigma_yx_plate is None:
            raise ValueError("sigma_yx = \"plate\" but the reduced file has no sigma_yx_plate attribute")
        sigma_yx = abs(prof.sigma_yx_plate)
    else:
        sigma_yx = p["sigma_yx"]
    top = p["P_e"] if p["P_e"] is not None else prof.P_e
    if top is None:
        raise ValueError("P_e not given and the reduced file has no P_e attribute")
    top = float(top)
    if prof.P_e is not None and abs(top - prof.P_e) > 1e-9 * max(1.0, abs(top)):
        say(f"continuum {p['run']}: P_e = {top} from the params, the reduced file says {prof.P_e}; "
            "using the params")
    model = (p["rho_star"], p["A"], p["delta_star"])
    H = prof.H

    def stress(N):
        y_nodes = spectral.cosine_grid(H, N)
        syy = top + p["g"] * mass_above(prof.y, prof.nu, y_nodes, H)
        return y_nodes, syy, sigma_yx / syy

    ok = np.isfinite(prof.rho)
    if ok.sum() < 3:
        raise ValueError(f"run {p['run']}: fewer than 3 finite rho_md values in the bed")
    weight = 1.0 / np.sqrt(np.nan_to_num(prof.rho_se, nan=0.0) ** 2 + p["rho_se_floor"] ** 2)

    def solve(D, N=None, dt=None):
        # always from the jammed initial state: with bistable reaction terms a warm
        # start could pin the front elsewhere and make chi2(D) depend on the search path
        _, _, delta = stress(N or p["modes"])
        return solve_stationary(delta, H, D, dt=dt or p["dt"], tol=p["tol"], max_time=p["max_time"],
                                rho_star=model[0], A=model[1], delta_star=model[2])

    def at_md(rho_nodes):
        return spectral.evaluate(spectral.coefficients(rho_nodes), prof.y, H)

    failed = []

    def chi2(D):
        try:
            rho, _ = solve(D)
        except ConvergenceError:
            # not stationary within max_time at this D: keep the search away from it
            failed.append(D)
            return 1e300
        r = (at_md(rho) - prof.rho)[ok] * weight[ok]
        return float(r @ r)

    fit = fit_diffusion(chi2, p["D_bounds"], int(ok.sum()))
    say(f"continuum {p['run']}: D_fit = {fit['D']:.4g} +- {fit['D_se']:.2g} (chi2 {fit['chi2']:.3g})")
    rho_fit, info_fit = solve(fit["D"])
    y_nodes, syy_nodes, delta_nodes = stress(p["modes"])

    def profiles(rho_nodes):
        r = at_md(rho_nodes)
        u = velocity_profile(rho_nodes, prof.y, H, sigma_yx, p["mu_f"], p["q_exponent"])
        return r, u

    def rms(a, b):
        m = np.isfinite(a) & np.isfinite(b)
        return float(np.sqrt(np.mean((a[m] - b[m]) ** 2))) if m.any() else float("nan")

    rho_y, u_y = profiles(rho_fit)
    u_grid = velocity_profile(rho_fit, y_nodes, H, sigma_yx, p["mu_f"], p["q_exponent"])
    attrs = {
        "run": p["run"], "D_fit": fit["D"], "D_fit_se": fit["D_se"], "D_fit_chi2": fit["chi2"],
        "D_fit_birge_ratio": fit["birge"], "D_fit_at_bound": int(fit["at_bound"]),
        "rho_rms_fit": rms(rho_y, prof.rho), "u_rms_fit": rms(u_y, prof.u),
        "D_fit_failed_solves": json.dumps(failed),
        "sigma_yx_used": sigma_yx, "P_e_used": top, "H": H, "y_bottom": prof.y_lo,
        "stationary_residual": info_fit["residual"], "stationary_time": info_fit["t"],
        "stabilisation_S": info_fit["S"],
        "rho_overshoot": float(max(0.0, np.max(rho_fit) - 1.0, -np.min(rho_fit))),
        "criterion": "max|D rho'' + F(rho, delta)| < tol at the nodes",
        "params": json.dumps(p),
    }
    data = {
        "rho": ("y", rho_y), "u": ("y", u_y), "rho_md": ("y", prof.rho), "rho_md_se": ("y", prof.rho_se),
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
        rho_pp, _ = solve(p["D_paper"])
        r_p, u_p = profiles(rho_pp)
        data["rho_paper"] = ("y", r_p)
        data["u_paper"] = ("y", u_p)
        attrs.update(D_paper=p["D_paper"], rho_rms_paper=rms(r_p, prof.rho), u_rms_paper=rms(u_p, prof.u))
    else:
        attrs.update(D_paper=float("nan"), rho_rms_paper=float("nan"), u_rms_paper=float("nan"))
    if p["convergence_study"]:
        attrs.update(convergence_study(solve, fit["D"], p["modes"], p["dt"]))
    units = {"rho": ("1", "order parameter, continuum solve at D_fit"),
             "u": ("sqrt(d g)", "horizontal velocity, continuum solve at D_fit"),
             "rho_md": ("1", "order parameter, MD"), "rho_md_se": ("1", "standard error of rho_md"),
             "u_md": ("sqrt(d g)", "horizontal velocity, MD"), "u_md_se": ("sqrt(d g)", "standard error of u_md"),
             "nu_md": ("1", "area fraction, MD"),
             "sigma_yy": ("m g/d", "normal stress P_top + g * mass above y"),
             "delta": ("1", "stress ratio |sigma_yx|/sigma_yy"),
             "rho_paper": ("1", "order parameter, continuum solve at D_paper"),
             "u_paper": ("sqrt(d g)", "horizontal velocity, continuum solve at D_paper"),
             "rho_grid": ("1", "order parameter at the cosine nodes (D_fit)"),
             "u_grid": ("sqrt(d g)", "velocity at the cosine nodes (D_fit)"),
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
