"""Kinetic theory of 2D inelastic disks (Jenkins & Richman 1985), as used by the paper.

Units: grain diameter d (default 1), areal mass density 4/pi (m = d^2), so
that the paper's formulas hold as printed; T = <v~ . v~>/2 (energy per unit
mass), stresses are forces per length.  ``nu`` is the area fraction.

Correlation functions G(nu) = nu g_0(nu):

- Carnahan-Starling  G_CS = nu (1 - 7 nu/16) / (1 - nu)^2                [gCS]
- free volume        G_FV = 1 / ((1+e) ((nu_c/nu)^(1/2) - 1)), nu_c = 0.82 [gFV]
- Luding             G_L = G_CS + s(nu) (G_FV - G_CS),
                     s = 1/(1 + exp(-(nu - nu_0)/m_0)), nu_0 = 0.7, m_0 = 0.01 [gL]

Edges (one rule everywhere, tested):

- nu < 0 is an error (ValueError); nu = 0 gives G = 0 for every model.
- G_FV, and therefore G_L, has a pole at nu = nu_c: the value there is +inf.
  Beyond nu_c the free-volume formula has no meaning (it turns negative); the
  result is NaN and a :class:`RuntimeWarning` says how many values were beyond.
  MD densities of polydisperse packings can exceed 0.82, so this is a warning
  and a NaN rather than an exception: a fit masks those points, it never sees
  a wrong finite number.
- G_CS alone has its pole at nu = 1 (inf there, ValueError beyond 1).
- s(nu) is evaluated with :func:`scipy.special.expit`, which never overflows.

The transport coefficients take G as an argument so that any model (or a
measured G) can be used.  They are written with nu/G, whose nu -> 0 limit is
the dilute one (g_0 -> 1, nu/G -> 1), so the coefficients stay finite in the
dilute limit; G = inf (nu = nu_c) gives inf.
"""

import warnings

import numpy as np
from scipy.special import expit

# the paper's nu_c (random close packing, the pole of G_FV) and the centre and width of
# Luding's sigmoid
from grainflow.paper import M_0, NU_0, NU_C

__all__ = [
    "NU_C", "NU_0", "M_0", "g_carnahan_starling", "g_free_volume", "g_luding",
    "luding_weight", "correlation", "g_measured", "pressure", "shear_viscosity",
    "bulk_viscosity", "conductivity", "dissipation", "G_MODELS",
]


def _as_nu(nu):
    nu = np.asarray(nu, dtype=float)
    bad = nu < 0
    if np.any(bad):
        raise ValueError(f"nu = {nu[bad].flat[0]:.6g} out of range: the area fraction must be >= 0")
    return nu


def _check_e(e):
    e = float(e)
    if not 0.0 <= e <= 1.0:
        raise ValueError(f"e = {e!r} out of range: the restitution coefficient must be in [0, 1]")
    return e


def _check_positive(name, value):
    value = float(value)
    if not value > 0 or not np.isfinite(value):
        raise ValueError(f"{name} = {value!r} out of range: must be finite and > 0")
    return value


def g_carnahan_starling(nu):
    """Carnahan-Starling correlation G_CS = nu (1 - 7nu/16)/(1 - nu)^2 [gCS].

    nu: area fraction, array-like, 0 <= nu <= 1 (ValueError beyond 1); inf at nu = 1.
    """
    nu = _as_nu(nu)
    if np.any(nu > 1):
        raise ValueError(f"nu = {nu[nu > 1].flat[0]:.6g} out of range for G_CS: must be <= 1")
    with np.errstate(divide="ignore", invalid="ignore"):
        g = nu * (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2
    return np.where(nu == 1.0, np.inf, g)


def g_free_volume(nu, e, nu_c=NU_C):
    """Free-volume correlation G_FV = 1/((1+e)((nu_c/nu)^(1/2) - 1)) [gFV].

    nu: area fraction (array-like, >= 0); e: restitution coefficient in [0, 1];
    nu_c: close packing density.  Written as sqrt(nu)/((1+e)(sqrt(nu_c) - sqrt(nu)))
    so nu = 0 gives 0; nu = nu_c gives +inf; nu > nu_c gives NaN with a RuntimeWarning.
    """
    nu = _as_nu(nu)
    e = _check_e(e)
    nu_c = _check_positive("nu_c", nu_c)
    root = np.sqrt(nu)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = root / ((1.0 + e) * (np.sqrt(nu_c) - root))
    beyond = nu > nu_c
    if np.any(beyond):
        warnings.warn(f"G_FV: {int(np.sum(beyond))} value(s) of nu beyond nu_c = {nu_c} "
                      "(largest {:.4g}) have no free-volume G; returned NaN".format(float(nu.max())),
                      RuntimeWarning, stacklevel=2)
    g = np.where(beyond, np.nan, g)
    return np.where(nu == nu_c, np.inf, g)


def luding_weight(nu, nu_0=NU_0, m_0=M_0):
    """Luding's sigmoid s = 1/(1 + exp(-(nu - nu_0)/m_0)), overflow-free (scipy expit)."""
    nu = _as_nu(nu)
    m_0 = _check_positive("m_0", m_0)
    return expit((nu - float(nu_0)) / m_0)


def g_luding(nu, e, nu_0=NU_0, m_0=M_0, nu_c=NU_C):
    """Luding's global correlation G_L = G_CS + s(nu)(G_FV - G_CS) [gL].

    nu: area fraction (>= 0); e: restitution; nu_0, m_0: sigmoid centre and width;
    nu_c: free-volume pole.  +inf at nu = nu_c, NaN (RuntimeWarning) beyond.
    """
    nu = _as_nu(nu)
    s = luding_weight(nu, nu_0, m_0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        g_fv = g_free_volume(nu, e, nu_c)
    beyond = nu > nu_c
    if np.any(beyond):
        warnings.warn(f"G_L: {int(np.sum(beyond))} value(s) of nu beyond nu_c = {nu_c} "
                      "have no free-volume G; returned NaN", RuntimeWarning, stacklevel=2)
    g_cs = g_carnahan_starling(np.minimum(nu, 1.0))
    with np.errstate(invalid="ignore"):
        g = (1.0 - s) * g_cs + s * g_fv
    g = np.where(beyond, np.nan, g)
    return np.where(nu == nu_c, np.inf, g)


#: model name -> function(nu, e) for the comparisons of the fits
G_MODELS = {
    "CS": lambda nu, e: g_carnahan_starling(nu),
    "FV": g_free_volume,
    "L": g_luding,
}


def correlation(nu, model, e):
    """G(nu) of a named model: "CS", "FV" or "L" (e: restitution coefficient)."""
    if model not in G_MODELS:
        raise ValueError(f"model = {model!r} unknown: allowed {sorted(G_MODELS)}")
    return G_MODELS[model](nu, e)


def g_measured(p_f, nu, T, e, d=1.0):
    """Correlation function from the equation of state: G = (pi d^2 p_f/(4 nu T) - 1)/(1+e).

    p_f: fluid pressure (sigma^f_xx + sigma^f_yy)/2 [force/length]; nu: area
    fraction; T: granular temperature [d g]; e: restitution.  NaN where nu T <= 0
    (no gas there), never an infinite or negative-T number.
    """
    e = _check_e(e)
    d = _check_positive("d", d)
    p_f, nu, T = (np.asarray(a, dtype=float) for a in (p_f, nu, T))
    ok = (nu > 0) & (T > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = (np.pi * d * d * p_f / (4.0 * nu * T) - 1.0) / (1.0 + e)
    return np.where(ok, g, np.nan)


def _nu_over_g(nu, G):
    """nu/G with its dilute limit 1 where nu = G = 0, and 0 where G = inf."""
    nu, G = np.broadcast_arrays(np.asarray(nu, dtype=float), np.asarray(G, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = nu / G
    r = np.where((nu == 0) & (G == 0), 1.0, r)
    return np.where(np.isinf(G), 0.0, r)


def _check_T(T):
    T = np.asarray(T, dtype=float)
    if np.any(T < 0):
        raise ValueError(f"T = {T[T < 0].flat[0]:.6g} out of range: the granular temperature must be >= 0")
    return T


def pressure(nu, T, G, e, d=1.0):
    """Kinetic pressure p = 4 nu T/(pi d^2) [1 + (1+e) G] [state] (force/length)."""
    nu, T, e, d = _as_nu(nu), _check_T(T), _check_e(e), _check_positive("d", d)
    return 4.0 * nu * T / (np.pi * d * d) * (1.0 + (1.0 + e) * np.asarray(G, dtype=float))


def shear_viscosity(nu, T, G, d=1.0):
    """Shear viscosity mu = nu T^(1/2)/(2 pi^(1/2) d G) [1 + 2G + (1 + 8/pi) G^2] [shear].

    Evaluated as T^(1/2)/(2 sqrt(pi) d) [nu/G + 2 nu + (1 + 8/pi) nu G] so that the
    dilute limit (nu/G -> 1) is finite and G = inf gives inf.
    """
    nu, T, d = _as_nu(nu), _check_T(T), _check_positive("d", d)
    G = np.asarray(G, dtype=float)
    with np.errstate(invalid="ignore"):
        bracket = _nu_over_g(nu, G) + 2.0 * nu + (1.0 + 8.0 / np.pi) * nu * G
    return np.sqrt(T) / (2.0 * np.sqrt(np.pi) * d) * bracket


def bulk_viscosity(nu, T, G, d=1.0):
    """Bulk viscosity lambda = 8 nu G T^(1/2)/(pi^(3/2) d) [bulk]."""
    nu, T, d = _as_nu(nu), _check_T(T), _check_positive("d", d)
    return 8.0 * nu * np.asarray(G, dtype=float) * np.sqrt(T) / (np.pi ** 1.5 * d)


def conductivity(nu, T, G, d=1.0):
    """Thermal conductivity kappa = 2 nu T^(1/2)/(pi^(1/2) d G) [1 + 3G + (9/4 + 4/pi) G^2] [kappa]."""
    nu, T, d = _as_nu(nu), _check_T(T), _check_positive("d", d)
    G = np.asarray(G, dtype=float)
    with np.errstate(invalid="ignore"):
        bracket = _nu_over_g(nu, G) + 3.0 * nu + (9.0 / 4.0 + 4.0 / np.pi) * nu * G
    return 2.0 * np.sqrt(T) / (np.sqrt(np.pi) * d) * bracket


def dissipation(nu, T, G, e, d=1.0):
    """Collisional dissipation rate eps = 16 nu G T^(3/2)/(pi^(3/2) d^3) (1 - e^2) [eps]."""
    nu, T, e, d = _as_nu(nu), _check_T(T), _check_e(e), _check_positive("d", d)
    return 16.0 * nu * np.asarray(G, dtype=float) * T ** 1.5 / (np.pi ** 1.5 * d ** 3) * (1.0 - e * e)
