"""Coarse-grained fields from bin moments (:mod:`grainflow.reduce.moments`).

With bin area A (Lx h, or the summed area of several bins for a layer average)
and time-averaged moments (sums over the frames of a window; every field below
is a ratio of such averages):

    nu    = V / A                               solid (area) fraction
    u     = P_x / M                             mean x velocity (mass-weighted)
    T     = (K~_xx + K~_yy) / (2 M)             granular temperature <v~.v~>/2
    Z     = C / N,  Z_s = Cs / N                contacts per grain, all / solid
    rho   = Cs / C  (= mean Z_s / mean Z)       order parameter
    sigma_k_ab = K~_ab / A                      kinetic (Reynolds) stress
    sigma_s_ab = S_ab / A,  sigma_c_ab = (S_ab + Fl_ab) / A
    sigma_f_ab = (Fl_ab + K~_ab) / A,  sigma_ab = sigma_s_ab + sigma_f_ab

Fluctuations are taken against the bin's mean velocity: v~_i = v_i - u_b for
the part of grain i inside bin b (area-weighted per bin, u_b the window's time
average), so K~_ab = K_ab - u_a P_b - P_a u_b + M u_a u_b (:func:`fluctuate`).
Stresses are compression-positive, sigma_ab = (1/A) [sum_c (w_i + w_j)/2 l_a f_b
+ sum_i w_i m_i v~_ia v~_ib] with l = r_i - r_j and f the force on i from j;
sigma_xy (l_x f_y) and sigma_yx (l_y f_x) are kept apart.
"""

import numpy as np

from grainflow.reduce.moments import IDX

STRESS_UNITS = "m g (force per length; m = mass of a grain of diameter d)"
COMPONENTS = ("xx", "xy", "yx", "yy")
_STRESS_LONG = {
    "sigma": "total stress (contacts + kinetic), compression positive",
    "sigma_c": "contact (virial) stress, all contacts",
    "sigma_s": "solid-contact stress",
    "sigma_f": "fluid stress (fluid contacts + kinetic)",
    "sigma_k": "kinetic (Reynolds) stress",
}

#: name -> (units, long_name) of every field
META = {
    "nu": ("1", "solid (area) fraction"),
    "u": ("sqrt(g d)", "mean x velocity (mass-weighted)"),
    "T": ("g d", "granular temperature <v~.v~>/2, fluctuations against the bin mean velocity"),
    "Z": ("1", "contacts per grain (area-weighted)"),
    "Z_s": ("1", "solid contacts per grain (area-weighted)"),
    "rho": ("1", "order parameter: mean Z_s / mean Z"),
    "gamma_dot": ("sqrt(g/d)", "strain rate du/dy"),
}
for _part, _text in _STRESS_LONG.items():
    for _c in COMPONENTS:
        META[f"{_part}_{_c}"] = (STRESS_UNITS, f"{_text}, {_c} component")
STRESS_NAMES = tuple(f"{p}_{c}" for p in _STRESS_LONG for c in COMPONENTS)
FIELD_NAMES = ("nu", "u", "T", "Z", "Z_s", "rho") + STRESS_NAMES


def mean_velocity(mom):
    """Mass-weighted mean velocity (..., 2) = (P_x, P_y) / M of moments (..., 18)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        M = mom[..., IDX["M"]]
        return np.stack([mom[..., IDX["Px"]] / M, mom[..., IDX["Py"]] / M], axis=-1)


def fluctuate(mom, u):
    """Replace K_ab by K~_ab = K_ab - u_a P_b - P_a u_b + M u_a u_b.

    ``mom`` (..., n_bins, 18), ``u`` (n_bins, 2) the fixed mean velocity per
    bin, or (..., n_bins, 2) one per frame (NaN bins, with no mass, are taken
    as u = 0).  Returns a new array.
    """
    out = np.array(mom, dtype=np.float64, copy=True)
    u = np.nan_to_num(np.asarray(u, dtype=np.float64))
    ux, uy = u[..., 0], u[..., 1]
    M, Px, Py = mom[..., IDX["M"]], mom[..., IDX["Px"]], mom[..., IDX["Py"]]
    out[..., IDX["Kxx"]] = mom[..., IDX["Kxx"]] - 2 * ux * Px + M * ux * ux
    out[..., IDX["Kxy"]] = mom[..., IDX["Kxy"]] - ux * Py - uy * Px + M * ux * uy
    out[..., IDX["Kyy"]] = mom[..., IDX["Kyy"]] - 2 * uy * Py + M * uy * uy
    return out


def fields(mom, area):
    """Every field of :data:`FIELD_NAMES` from fluctuated moments (..., 18) over ``area``.

    Returns a dict name -> array of shape ``mom.shape[:-1]`` (NaN where a ratio
    has a zero denominator).
    """
    g = {name: mom[..., k] for name, k in IDX.items()}
    out = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        out["nu"] = g["V"] / area
        out["u"] = g["Px"] / g["M"]
        out["T"] = (g["Kxx"] + g["Kyy"]) / (2.0 * g["M"])
        out["Z"] = g["C"] / g["N"]
        out["Z_s"] = g["Cs"] / g["N"]
        out["rho"] = g["Cs"] / g["C"]
    kin = {"xx": g["Kxx"], "xy": g["Kxy"], "yx": g["Kxy"], "yy": g["Kyy"]}
    for c in COMPONENTS:
        s, f, k = g["S" + c], g["F" + c], kin[c]
        out[f"sigma_s_{c}"] = s / area
        out[f"sigma_c_{c}"] = (s + f) / area
        out[f"sigma_k_{c}"] = k / area
        out[f"sigma_f_{c}"] = (f + k) / area
        out[f"sigma_{c}"] = (s + f + k) / area
    return out
