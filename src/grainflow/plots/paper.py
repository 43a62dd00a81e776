"""The paper's fitted curves, drawn beside our data.

The numbers are in :mod:`grainflow.paper` and the formulas in ``grainflow.theory``
(docs/physics.md section 7); this module adapts the formulas for plotting (NaN
outside a curve's domain instead of an error or a warning, so an axis range
never stops a figure).  They are *the paper's*
curves, not our fits (ours come from ``fits/*.json``).
"""

import warnings

import numpy as np

from grainflow import paper
from grainflow.theory import kinetic, order_parameter as op


def _rho(rho):
    return np.clip(np.asarray(rho, dtype=float), 0.0, 1.0)


def q_shear(rho):
    """q(rho) = (1 - rho)^2.5, fluid fraction of the shear stress; rho clipped to [0, 1]."""
    return op.q_shear(_rho(rho))


def q_x(rho):
    """q_x(rho) = (1 - rho)^1.9, fluid fraction of sigma_xx in the thin layer."""
    return op.q_x(_rho(rho))


def q_y(rho):
    """q_y(rho) = (1 - rho^1.2)^1.9, fluid fraction of sigma_yy."""
    return op.q_y(_rho(rho))


def rho_branches(delta, rho_star=paper.RHO_STAR, A=paper.A, delta_star=paper.DELTA_STAR):
    """Uniform stationary fluid branches of [GL1] (stable, unstable); NaN for delta < delta_*."""
    return (op.fluid_branch(delta, rho_star, A, delta_star),
            op.unstable_branch(delta, rho_star, A, delta_star))


def _nan_beyond_pole(g):
    return np.where(np.isfinite(g), g, np.nan)


def g_cs(nu):
    """Carnahan-Starling G_CS; nu: area fraction, NaN at and beyond 1."""
    nu = np.asarray(nu, dtype=float)
    return _nan_beyond_pole(kinetic.g_carnahan_starling(np.where(nu < 1.0, nu, 1.0)))


def g_fv(nu, e):
    """Free-volume G_FV; NaN at and above nu_c (the pole)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return _nan_beyond_pole(kinetic.g_free_volume(nu, e))


def g_luding(nu, e):
    """Luding's G_L = G_CS + s(nu)(G_FV - G_CS); NaN at and above nu_c."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return _nan_beyond_pole(kinetic.g_luding(nu, e))


def kinetic_viscosity(nu, T, G):
    """Kinetic shear viscosity [shear], d = 1: mu = nu T^(1/2)/(2 pi^(1/2) G) (1 + 2G + (1 + 8/pi) G^2)."""
    return kinetic.shear_viscosity(nu, np.maximum(np.asarray(T, dtype=float), 0.0), G)


def measured_g(p_f, nu, T, e):
    """Measured correlation function G = (1+e)^-1 (pi p_f/(4 nu T) - 1), d = 1; NaN where nu T <= 0."""
    return kinetic.g_measured(p_f, nu, T, e)
