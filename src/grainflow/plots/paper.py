"""The paper's published constants and fitted curves, drawn beside our data.

Reference values of Volfson, Tsimring & Aranson (PRE 68, 021301, 2003),
SPEC.md section 7.  The formulas live once, in ``grainflow.theory``; this module
adapts them for plotting (NaN outside a curve's domain instead of an error or a
warning, so an axis range never stops a figure).  They are *the paper's*
curves, not our fits (ours come from ``fits/*.json``).
"""

import warnings

import numpy as np

from grainflow.theory import kinetic, order_parameter as op

RHO_STAR = op.RHO_STAR  #: rho_* of [GL1]
A_EXP = op.A_PAPER  #: A of [GL1]
DELTA_STAR = op.DELTA_STAR  #: delta_* of [GL1]
Q_EXP = op.Q_EXPONENT  #: q = (1 - rho)^2.5
QX_EXP = op.QX_EXPONENT  #: q_x = (1 - rho)^1.9
QY_EXP = op.QY_EXPONENT  #: q_y = (1 - rho^1.2)^1.9
QY_BETA = op.QY_BETA
MU_F = op.MU_F  #: fluid viscosity mu_f
NU_C = kinetic.NU_C  #: random close packing of [gFV]
NU_0 = kinetic.NU_0  #: Luding's nu_0
M_0 = kinetic.M_0  #: Luding's m_0
D_PAPER = {"P10V5": 1.0, "P10V50": 1.0, "P50V5": 5.0, "P50V50": 10.0}  #: the paper's fitted D (Sec. VI)
SIGMA_YX_TABLE1 = {
    "P10V5": 5.0, "P10V50": 6.0, "P50V5": 17.0, "P50V50": 25.0,
    "P50V5L": 18.5, "P50V50L": 26.5, "P20F10": 20.0, "P20F20XL": 20.0,
}  #: Table 1, -sigma_yx (the same numbers as config/table1.tsv, which the runs use)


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


def rho_branches(delta, rho_star=RHO_STAR, A=A_EXP, delta_star=DELTA_STAR):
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
