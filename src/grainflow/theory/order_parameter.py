"""Order-parameter model of partially fluidized flows (the paper's Sec. V, "Take 2").

rho in [0, 1] is the order parameter (0 fluid, 1 solid), delta = |sigma_yx|/sigma_yy
the stress ratio.  The local part of [GL1] is

    F(rho, delta) = (1 - rho) (rho^2 - 2 rho_* rho + rho_*^2 E(delta)),
    E(delta)      = exp(-A (delta^2 - delta_*^2)),                       [FF]

so that d rho/dt = D rho'' + F(rho, delta)  (identical to [GL1]'s
-(rho - 1)(...)).  The paper's [GL] with [F1] would put a minus sign before F,
which would make the fluid branch unstable; we follow [GL1] (docs/physics.md section 7).

Uniform stationary states: rho = 1 (solid, always) and, for delta >= delta_*,
rho_-+ = rho_* (1 -+ sqrt(1 - E(delta))): rho_- is the stable fluid branch,
rho_+ the unstable one (they merge at rho_* when delta = delta_*).  Below delta_*
only the solid exists; the fluid branch is returned as NaN there.

Constitutive relation [constit1a]: sigma^f_ab = q_a(rho) sigma_ab with
q = (1 - rho)^2.5 (shear), q_x = (1 - rho)^1.9, q_y = (1 - rho^1.2)^1.9; q -> 1
as rho -> 0 and q -> 0 as rho -> 1.  rho outside [0, 1] is an error.
"""

import numpy as np

# the paper's constants (thin-layer calibration) are the defaults of every function here
from grainflow.paper import (
    A as A_PAPER, DELTA_STAR, MU_F, Q_EXPONENT, QX_EXPONENT, QY_BETA, QY_EXPONENT, RHO_STAR,
)

__all__ = [
    "RHO_STAR", "A_PAPER", "DELTA_STAR", "Q_EXPONENT", "QX_EXPONENT", "QY_EXPONENT", "QY_BETA",
    "MU_F", "check_model", "stress_factor", "free_energy_slope", "free_energy_slope_drho",
    "fluid_branch", "unstable_branch", "solid_unstable_delta", "q_shear", "q_x", "q_y",
    "fluid_stress", "SOLID_SIDE_RHO",
]

#: order parameter from which a bin of a profile is on the solid side of the fluid-solid
#: interface (the sheared zone lies below; q(rho) = (1 - rho)^2.5 < 0.03 above it)
SOLID_SIDE_RHO = 0.75


def check_model(rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR):
    """Validate the constants of [FF]; returns them as floats."""
    rho_star, A, delta_star = float(rho_star), float(A), float(delta_star)
    if not 0.0 < rho_star < 1.0:
        raise ValueError(f"rho_star = {rho_star!r} out of range: allowed 0 < rho_star < 1")
    if not (A > 0 and np.isfinite(A)):
        raise ValueError(f"A = {A!r} out of range: allowed 0 < A < inf")
    if not (delta_star > 0 and np.isfinite(delta_star)):
        raise ValueError(f"delta_star = {delta_star!r} out of range: allowed 0 < delta_star < inf")
    return rho_star, A, delta_star


def stress_factor(delta, A=A_PAPER, delta_star=DELTA_STAR):
    """E(delta) = exp(-A (delta^2 - delta_*^2)); delta = |sigma_yx|/sigma_yy (>= 0)."""
    delta = np.asarray(delta, dtype=float)
    if np.any(delta < 0):
        raise ValueError(f"delta = {delta[delta < 0].flat[0]:.6g} out of range: the stress ratio must be >= 0")
    return np.exp(-float(A) * (delta * delta - float(delta_star) ** 2))


def free_energy_slope(rho, delta, rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR):
    """F(rho, delta) = (1 - rho)(rho^2 - 2 rho_* rho + rho_*^2 E(delta)) [FF], the local rate of [GL1].

    rho, delta: broadcastable arrays (dimensionless).  Defined for any real rho so
    that a solver may evaluate it on a slight overshoot.
    """
    rho_star, A, delta_star = check_model(rho_star, A, delta_star)
    rho = np.asarray(rho, dtype=float)
    E = stress_factor(delta, A, delta_star)
    return (1.0 - rho) * (rho * rho - 2.0 * rho_star * rho + rho_star * rho_star * E)


def free_energy_slope_drho(rho, delta, rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR):
    """dF/drho = -(rho^2 - 2 rho_* rho + rho_*^2 E) + (1 - rho)(2 rho - 2 rho_*)."""
    rho_star, A, delta_star = check_model(rho_star, A, delta_star)
    rho = np.asarray(rho, dtype=float)
    E = stress_factor(delta, A, delta_star)
    return -(rho * rho - 2.0 * rho_star * rho + rho_star * rho_star * E) + (1.0 - rho) * (2.0 * rho - 2.0 * rho_star)


def _branch(delta, sign, rho_star, A, delta_star, clip):
    rho_star, A, delta_star = check_model(rho_star, A, delta_star)
    arg = 1.0 - stress_factor(delta, A, delta_star)
    if clip:
        arg = np.maximum(arg, 0.0)
    with np.errstate(invalid="ignore"):
        root = np.sqrt(np.where(arg >= 0, arg, np.nan))
    return rho_star * (1.0 + sign * root)


def fluid_branch(delta, rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR, clip=False):
    """Stable fluid branch rho_- = rho_* (1 - sqrt(1 - exp(-A(delta^2 - delta_*^2)))).

    NaN for delta < delta_* (no fluid state there) unless ``clip``: then the
    branch is continued at its saddle-node value rho_* (used by the fit, so a
    flowing point below the fitted delta_* pulls toward the merging point).
    """
    return _branch(delta, -1.0, rho_star, A, delta_star, clip)


def unstable_branch(delta, rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR):
    """Unstable branch rho_+ = rho_* (1 + sqrt(1 - E(delta))); NaN for delta < delta_*."""
    return _branch(delta, +1.0, rho_star, A, delta_star, False)


def solid_unstable_delta(rho_star=RHO_STAR, A=A_PAPER, delta_star=DELTA_STAR):
    """Stress ratio above which rho = 1 is linearly unstable (dF/drho(1) > 0), or inf if never.

    dF/drho at rho = 1 is -(1 - 2 rho_* + rho_*^2 E), so the solid loses
    stability where E < (2 rho_* - 1)/rho_*^2 (possible only for rho_* > 1/2).
    """
    rho_star, A, delta_star = check_model(rho_star, A, delta_star)
    e_crit = (2.0 * rho_star - 1.0) / rho_star ** 2
    if e_crit <= 0:
        return np.inf
    return float(np.sqrt(delta_star ** 2 - np.log(e_crit) / A))


def _check_rho(rho):
    rho = np.asarray(rho, dtype=float)
    bad = (rho < 0) | (rho > 1)
    if np.any(bad):
        raise ValueError(f"rho = {rho[bad].flat[0]:.6g} out of range: the order parameter must be in [0, 1]")
    return rho


def q_shear(rho, exponent=Q_EXPONENT):
    """Shear scaling q(rho) = (1 - rho)^a, a = 2.5: sigma^f_yx = q sigma_yx; q(0) = 1, q(1) = 0."""
    return (1.0 - _check_rho(rho)) ** float(exponent)


def q_x(rho, exponent=QX_EXPONENT):
    """Normal xx scaling q_x(rho) = (1 - rho)^a_x, a_x = 1.9."""
    return (1.0 - _check_rho(rho)) ** float(exponent)


def q_y(rho, exponent=QY_EXPONENT, beta=QY_BETA):
    """Normal yy scaling q_y(rho) = (1 - rho^beta)^a_y, beta = 1.2, a_y = 1.9."""
    return (1.0 - _check_rho(rho) ** float(beta)) ** float(exponent)


def fluid_stress(sigma, rho, component):
    """Fluid part sigma^f = q_component(rho) sigma for component "xy"/"yx" (q), "xx" (q_x), "yy" (q_y)."""
    funcs = {"xy": q_shear, "yx": q_shear, "xx": q_x, "yy": q_y}
    if component not in funcs:
        raise ValueError(f"component = {component!r} unknown: allowed {sorted(funcs)}")
    return funcs[component](rho) * np.asarray(sigma, dtype=float)
