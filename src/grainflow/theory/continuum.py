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

import math

import numpy as np
from scipy.interpolate import PchipInterpolator

from grainflow.theory import spectral
from grainflow.theory.order_parameter import (
    check_model, free_energy_slope, free_energy_slope_drho, fluid_branch, RHO_STAR, A_PAPER,
    DELTA_STAR, Q_EXPONENT, MU_F,
)

__all__ = ["ConvergenceError", "OrderParameterSolver", "initial_jammed", "solve_stationary",
           "velocity_profile", "mass_above", "bin_width"]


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
    h = bin_width(y_bins)
    edges = np.concatenate([y_bins - h / 2, [y_bins[-1] + h / 2]])
    below = np.concatenate([[0.0], np.cumsum(4.0 / np.pi * nu * h)])
    interp = PchipInterpolator(edges, below, extrapolate=True)
    return float(interp(float(y_top))) - interp(np.asarray(y_eval, dtype=float))


def bin_width(y):
    """The uniform spacing of ascending bin centres ``y`` [d]; an error if they are not."""
    if y.size < 2:
        raise ValueError(f"y has {y.size} bin(s): a profile needs at least 2")
    dy = np.diff(y)
    if np.any(dy <= 0) or np.ptp(dy) > 1e-6 * abs(dy.mean()):
        raise ValueError("y bin centres must be ascending and uniformly spaced")
    return float(dy.mean())
