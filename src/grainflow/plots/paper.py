"""The paper's published constants and fitted curves, drawn beside our data.

These are reference values of Volfson, Tsimring & Aranson (PRE 68, 021301,
2003), SPEC.md section 7, kept here so every figure and the report use one copy.
They are *the paper's* curves, not our fits (ours come from ``fits/*.json``).
"""

import numpy as np

RHO_STAR = 0.6  #: rho_* of [GL1]
A_EXP = 25.0  #: A of [GL1]
DELTA_STAR = 0.26  #: delta_* of [GL1]
Q_EXP = 2.5  #: q = (1 - rho)^2.5
QX_EXP = 1.9  #: q_x = (1 - rho)^1.9
QY_EXP = 1.9  #: q_y = (1 - rho^1.2)^1.9
QY_BETA = 1.2
MU_F = 12.0  #: fluid viscosity mu_f
NU_C = 0.82  #: random close packing of [gFV]
NU_0 = 0.7  #: Luding's nu_0
M_0 = 0.01  #: Luding's m_0
D_PAPER = {"P10V5": 1.0, "P10V50": 1.0, "P50V5": 5.0, "P50V50": 10.0}  #: fitted D
SIGMA_YX_TABLE1 = {
    "P10V5": 5.0, "P10V50": 6.0, "P50V5": 17.0, "P50V50": 25.0,
    "P50V5L": 18.5, "P50V50L": 26.5, "P20F10": 20.0, "P20F20XL": 20.0,
}  #: Table 1, -sigma_yx


def q_shear(rho):
    """q(rho) = (1 - rho)^2.5, fluid fraction of the shear stress; rho in [0, 1]."""
    rho = np.clip(np.asarray(rho, dtype=float), 0.0, 1.0)
    return (1.0 - rho) ** Q_EXP


def q_x(rho):
    """q_x(rho) = (1 - rho)^1.9, fluid fraction of sigma_xx in the thin layer."""
    rho = np.clip(np.asarray(rho, dtype=float), 0.0, 1.0)
    return (1.0 - rho) ** QX_EXP


def q_y(rho):
    """q_y(rho) = (1 - rho^1.2)^1.9, fluid fraction of sigma_yy."""
    rho = np.clip(np.asarray(rho, dtype=float), 0.0, 1.0)
    return (1.0 - rho**QY_BETA) ** QY_EXP


def rho_branches(delta, rho_star=RHO_STAR, A=A_EXP, delta_star=DELTA_STAR):
    """Uniform stationary fluid branches of [GL1], F(rho, delta) = 0 with rho != 1.

    delta: array of |sigma_yx|/sigma_yy.  Returns (stable, unstable) arrays:
    rho = rho_*(1 -+ sqrt(1 - exp(-A(delta^2 - delta_*^2)))), NaN for delta < delta_*.
    """
    delta = np.asarray(delta, dtype=float)
    arg = 1.0 - np.exp(-A * (delta**2 - delta_star**2))
    root = np.sqrt(np.where(arg >= 0.0, arg, np.nan))
    return rho_star * (1.0 - root), rho_star * (1.0 + root)


def g_cs(nu):
    """Carnahan-Starling G_CS = nu(1 - 7nu/16)/(1 - nu)^2; nu: area fraction in [0, 1)."""
    nu = np.asarray(nu, dtype=float)
    return nu * (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2


def g_fv(nu, e):
    """Free-volume G_FV = 1/((1+e)((nu_c/nu)^(1/2) - 1)); NaN at and above nu_c (the pole)."""
    nu = np.asarray(nu, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = 1.0 / ((1.0 + e) * (np.sqrt(NU_C / nu) - 1.0))
    return np.where((nu > 0.0) & (nu < NU_C), g, np.nan)


def g_luding(nu, e):
    """Luding's G_L = G_CS + s(nu)(G_FV - G_CS), s = 1/(1 + exp(-(nu - nu_0)/m_0)).

    The logistic is evaluated as 0.5(1 + tanh(x/2)) so it cannot overflow.
    """
    nu = np.asarray(nu, dtype=float)
    s = 0.5 * (1.0 + np.tanh((nu - NU_0) / (2.0 * M_0)))
    return g_cs(nu) + s * (g_fv(nu, e) - g_cs(nu))


def kinetic_viscosity(nu, T, G):
    """Kinetic shear viscosity [shear], d = 1:
    mu = nu T^(1/2) / (2 pi^(1/2) G) (1 + 2G + (1 + 8/pi) G^2)."""
    nu, T, G = (np.asarray(a, dtype=float) for a in (nu, T, G))
    with np.errstate(divide="ignore", invalid="ignore"):
        return nu * np.sqrt(T) / (2.0 * np.sqrt(np.pi) * G) * (1.0 + 2.0 * G + (1.0 + 8.0 / np.pi) * G**2)


def measured_g(p_f, nu, T, e):
    """Measured correlation function G = (1+e)^-1 (pi p_f/(4 nu T) - 1), d = 1."""
    p_f, nu, T = (np.asarray(a, dtype=float) for a in (p_f, nu, T))
    with np.errstate(divide="ignore", invalid="ignore"):
        return (np.pi * p_f / (4.0 * nu * T) - 1.0) / (1.0 + e)
