"""Synthetic reduced files (interfaces.md 3) generated from known constants.

Every field is built from the model with the TRUE constants below, then each
time block gets independent noise (relative ``noise`` per block), and the
means and standard errors are computed from the blocks, as the reduction
does: a fit must recover the constants within its stated uncertainty.
"""

import numpy as np
import xarray as xr

from grainflow.theory.kinetic import g_free_volume, g_luding, shear_viscosity
from grainflow.theory.order_parameter import fluid_branch

TRUE = {"rho_star": 0.55, "A": 30.0, "delta_star": 0.24, "alpha": 2.5, "alpha_x": 1.9, "alpha_y": 1.9,
        "beta_y": 1.2, "mu_f": 12.0, "A_T": 0.8, "e_thin": 0.92, "e_deep": 0.82, "bagnold_c": 3.0,
        "delta_1": 0.3125, "delta_2": 0.2125}
STRESSES = [f"sigma{p}_{ab}" for p in ("", "_f", "_s", "_k", "_c") for ab in ("xx", "xy", "yx", "yy")]


def _blocks(rng, truth, nb, noise, floor=1e-6):
    """(nb, ...) block values around ``truth`` with relative noise."""
    truth = np.asarray(truth, dtype=float)
    sd = noise * np.abs(truth) + floor
    return truth[None, ...] + rng.normal(size=(nb,) + truth.shape) * sd[None, ...]


def _fields(rho, gd, delta_P, nu, e, g_model, sign=-1.0, kinetic_slope=None, isotropic=False):
    """Model fields from rho, gamma_dot, |sigma_yx|, nu (arrays of one shape)."""
    q = (1 - rho) ** TRUE["alpha"]
    qx = (1 - rho) ** TRUE["alpha_x"]
    qy = (1 - rho ** TRUE["beta_y"]) ** TRUE["alpha_y"]
    T = (TRUE["A_T"] * gd) ** 2 + 1e-8
    G = g_luding(nu, e) if g_model == "L" else g_free_volume(nu, e)
    pf = 4 * nu * T / np.pi * (1 + (1 + e) * G)
    s_yx = sign * delta_P
    f_yx = q * s_yx
    if kinetic_slope is not None:
        f_yx = sign * kinetic_slope * shear_viscosity(nu, T, G) * gd  # the layer's own G
    out = {"rho": rho, "gamma_dot": gd, "nu": nu, "T": T, "Z": np.full_like(rho, 3.5), "Z_s": 3.5 * rho,
           "sigma_yx": s_yx, "sigma_xy": s_yx, "sigma_f_yx": f_yx, "sigma_f_xy": f_yx,
           "sigma_f_xx": pf, "sigma_f_yy": pf, "sigma_xx": pf / np.maximum(qy if isotropic else qx, 1e-9),
           "sigma_yy": pf / np.maximum(qy, 1e-9),
           "sigma_k_yx": sign * TRUE["bagnold_c"] * gd ** 2, "sigma_k_xy": sign * TRUE["bagnold_c"] * gd ** 2,
           "sigma_k_xx": 0.5 * pf, "sigma_k_yy": 0.5 * pf}
    for ab in ("xx", "xy", "yx", "yy"):
        out[f"sigma_s_{ab}"] = out[f"sigma_{ab}"] - out[f"sigma_f_{ab}"]
        out[f"sigma_c_{ab}"] = out[f"sigma_{ab}"] - out[f"sigma_k_{ab}"]
    return out


def make_thin(P=40.0, seed=0, nb=8, noise=0.02, g_model="L", kinetic_slope=None, intermittent=False):
    """Synthetic reduced thin ramp: up from delta 0.1 to 0.45 by 0.025, then back down."""
    rng = np.random.default_rng(seed)
    up = np.round(np.arange(0.1, 0.4501, 0.025), 6)
    delta = np.concatenate([up, up[::-1][1:]])
    direction = np.array(["up"] * up.size + ["down"] * (up.size - 1), dtype=object)
    flowing = np.where(direction == "up", delta > TRUE["delta_1"], delta > TRUE["delta_2"])
    state = np.where(flowing, "flowing", "jammed").astype(object)
    if intermittent:
        state[np.flatnonzero(direction == "up")[np.flatnonzero(~flowing[: up.size])[-1]]] = "intermittent"
    rho_fl = fluid_branch(delta, TRUE["rho_star"], TRUE["A"], TRUE["delta_star"], clip=True)
    rho = np.where(flowing, rho_fl, 0.97)
    q = (1 - rho) ** TRUE["alpha"]
    gd = np.where(flowing, q * delta * P / TRUE["mu_f"], 0.0)
    nu = 0.80 - 0.25 * (1 - rho)
    f = _fields(rho, gd, delta * P, nu, TRUE["e_thin"], g_model, kinetic_slope=kinetic_slope)
    ds = xr.Dataset(coords={"step": ("step", np.arange(delta.size)), "direction": ("step", direction),
                            "applied_delta": ("step", delta)}, attrs={"P": P})
    for name, truth in f.items():
        b = _blocks(rng, truth, nb, noise).T            # (step, block)
        b[::3, -1] = np.nan                             # ragged: some steps have one block fewer
        n = np.sum(np.isfinite(b), axis=1)
        ds[name] = ("step", np.nanmean(b, axis=1), {"units": "x", "long_name": name})
        ds[f"{name}_se"] = ("step", np.nanstd(b, axis=1, ddof=1) / np.sqrt(n), {"units": "x", "long_name": name})
        ds[f"{name}_blocks"] = (("step", "block"), b, {"units": "x", "long_name": name})
    for name in STRESSES:
        assert name in ds, name
    ds["flow_state"] = ("step", state)
    return ds


def make_deep(run="P10V5", seed=0, nb=10, noise=0.02, sigma_yx=5.0, P_e=10.0, g_model="L"):
    """Synthetic reduced deep profile: a tanh front of rho, nu < nu_c, bed = bins 2..53 of 60."""
    rng = np.random.default_rng(seed)
    y = np.arange(60) + 0.5
    rho = 0.02 + 0.96 * 0.5 * (1 + np.tanh((40 - y) / 6.0))
    q = (1 - rho) ** TRUE["alpha"]
    gd = q * sigma_yx / TRUE["mu_f"]
    nu = 0.80 - 0.25 * (1 - rho)
    f = _fields(rho, gd, np.full(y.size, sigma_yx), nu, TRUE["e_deep"], g_model, isotropic=True)
    f["u"] = np.cumsum(gd)
    ds = xr.Dataset(coords={"y": ("y", y)},
                    attrs={"run": run, "P_e": P_e, "V": 5.0, "F": np.nan, "sigma_yx_plate": -sigma_yx * 1.02,
                           "sigma_yx_plate_se": 0.05, "sigma_yx_bed": -sigma_yx, "sigma_yx_bed_se": 0.08,
                           "sigma_yx_balance_z": 0.02 * sigma_yx / np.hypot(0.05, 0.08),
                           "sigma_yx_best": -sigma_yx * 1.02, "sigma_yx_best_se": 0.05,
                           "sigma_yx_best_source": "plate", "steady": 1, "runaway": 0,
                           "steady_stress": 1, "unsteady_observables": ""})
    for name, truth in f.items():
        b = _blocks(rng, truth, nb, noise)              # (block, y)
        ds[name] = ("y", b.mean(axis=0), {"units": "x", "long_name": name})
        ds[f"{name}_se"] = ("y", b.std(axis=0, ddof=1) / np.sqrt(nb), {"units": "x", "long_name": name})
        ds[f"{name}_blocks"] = (("block", "y"), b, {"units": "x", "long_name": name})
    ds["bulk"] = ("y", ((y > 2) & (y < 54)).astype(np.int8))
    ds["sigma_yx_plate_blocks"] = ("block", -sigma_yx * 1.02 + rng.normal(size=nb) * 0.05 * np.sqrt(nb))
    return ds
