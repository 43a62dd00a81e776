"""Small synthetic files that follow the contracts of interfaces.md sections 2-4.

For tests and demonstrations of the figures and the report without running a
simulation: the fields obey the paper's model (q(rho) split of the stresses,
the F(rho, delta) = 0 branch, mu_f = 12, T^(1/2) = A_T gamma_dot) plus seeded
noise, so each figure has something meaningful to draw.  Nothing here is ever
used as a result.
"""

import functools
import json
import os
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from grainflow import paper as published
from grainflow.plots import paper

COMPONENTS = ("xx", "xy", "yx", "yy")


@functools.cache
def _table1():
    """Table 1's -sigma_yx per run, from this checkout's config/table1.tsv."""
    return published.table1_sigma_yx()


def _write_nc(ds, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    ds.to_netcdf(tmp)
    os.replace(tmp, path)
    return path


def _with_se(ds, rng, rel=0.03):
    """Add an ``_se`` variable beside every float variable: rel |value| + a floor."""
    for name in list(ds.data_vars):
        if ds[name].dtype.kind == "f":
            se = rel * np.abs(ds[name].values) + 1e-3 * (1 + rng.random(ds[name].shape))
            ds[name + "_se"] = (ds[name].dims, se, {"units": ds[name].attrs.get("units", "1"),
                                                    "long_name": "standard error of " + name})
    return ds


def _stresses(q, qx, qy, sxy, sxx, syy, kinetic_frac=0.1):
    """All stress variables from the q split: total, fluid, solid, kinetic, contact."""
    out = {}
    tot = {"xx": sxx, "yy": syy, "xy": sxy, "yx": sxy}
    frac = {"xx": qx, "yy": qy, "xy": q, "yx": q}
    for c in COMPONENTS:
        f = frac[c] * tot[c]
        k = kinetic_frac * f
        out[f"sigma_{c}"] = tot[c]
        out[f"sigma_f_{c}"] = f
        out[f"sigma_s_{c}"] = tot[c] - f
        out[f"sigma_k_{c}"] = k
        out[f"sigma_c_{c}"] = tot[c] - k
    return out


def thin_ramp(P, seed=0, A_T=1.5):
    """A reduced thin ramp at pressure P: steps up then down in delta (interfaces.md section 3)."""
    rng = np.random.default_rng(seed + int(P))
    up = np.arange(0.15, 0.4501, 0.025)
    deltas = np.concatenate([up, up[-2::-1]])
    direction = np.array(["up"] * up.size + ["down"] * (up.size - 1))
    stable, _ = paper.rho_branches(deltas)
    flowing = np.where(direction == "up", deltas > published.SIGMA_1 / published.THRESHOLD_P, deltas > published.DELTA_STAR + 0.01)
    rho = np.where(flowing, np.nan_to_num(stable, nan=1.0), 1.0)
    rho = np.clip(rho + 0.01 * rng.standard_normal(rho.size) * flowing, 0, 1)
    q = paper.q_shear(rho)
    sxy = -deltas * P
    gamma_dot = np.where(flowing, q * np.abs(sxy) / published.MU_F, 0.0)
    T = (A_T * gamma_dot) ** 2 + 1e-6
    nu = 0.78 - 0.04 * (1 - rho) + 0.003 * rng.standard_normal(rho.size)
    data = {"nu": nu, "T": T, "rho": rho, "Z": 3.5 + rho, "Z_s": (3.5 + rho) * rho, "gamma_dot": gamma_dot,
            "u_top": gamma_dot * 10.0}
    data.update(_stresses(q, paper.q_x(rho), paper.q_y(rho), sxy, 0.9 * P * np.ones_like(rho), P * np.ones_like(rho)))
    ds = xr.Dataset(
        {k: ("step", np.asarray(v, float), {"units": "1", "long_name": k}) for k, v in data.items()},
        coords={"step": np.arange(deltas.size), "direction": ("step", direction),
                "applied_delta": ("step", deltas)},
        attrs={"P": float(P), "material": json.dumps({"mu": 0.5, "e": 0.92}), "seed": seed,
               "code_hash": "synthetic", "source": f"sim/thin/P{P}_ramp.nc"},
    )
    ds = _with_se(ds, rng)
    ds["flow_state"] = ("step", np.where(flowing, "flowing", "jammed"))
    return ds


def relaxation(seed=0):
    """A reduced relaxation experiment: branch 0 jams quickly, branch 1 flows slowly."""
    t = np.round(np.arange(-1.0, 60.0 + 1e-9, 0.05), 9)  # records start before the kick, as the real ones
    tk = np.clip(t, 0.0, None)
    jam = 1.0 - 0.5 * np.exp(-tk / 0.8)
    flow = 0.15 + 0.7 * np.exp(-tk / 12.0)
    return xr.Dataset(
        {"rho": (("branch", "time"), np.stack([jam, flow]), {"units": "1", "long_name": "order parameter"}),
         "gamma_dot": (("branch", "time"), np.stack([0 * t, 0.3 * (1 - np.exp(-tk / 12.0))]),
                       {"units": "sqrt(g/d)", "long_name": "strain rate"})},
        coords={"time": t, "kick_amplitude": ("branch", [0.5, 3.0])},
        attrs={"P": 40.0, "sigma_yx": -12.0, "seed": seed},
    )


def deep_profile(run, seed=0, H=100.0):
    """Reduced deep profiles of one Table 1 run (interfaces.md section 3)."""
    rng = np.random.default_rng(seed + sum(map(ord, run)))
    P_e = float(run[1:3])
    V = float(run.split("V")[1].rstrip("L")) if "V" in run else None
    sig = _table1()[run]
    y = np.arange(0.5, H, 1.0)
    width = 2.0 + P_e / 10.0
    rho = 0.97 - 0.92 / (1 + np.exp(-(y - (H - 10)) / width))
    q, qy = paper.q_shear(rho), paper.q_y(rho)
    gamma_dot = q * sig / published.MU_F
    u = np.cumsum(gamma_dot) * 1.0
    nu = 0.81 - 0.3 / (1 + np.exp(-(y - (H - 3)) / 1.0)) + 0.003 * rng.standard_normal(y.size)
    T = (1.5 * gamma_dot) ** 2 + 1e-7
    syy = P_e + 0.8 * (H - y)
    data = {"nu": nu, "u": u, "T": T, "rho": rho, "Z": 3 + rho, "Z_s": (3 + rho) * rho, "gamma_dot": gamma_dot}
    data.update(_stresses(q, qy, qy, -sig * np.ones_like(y), syy, syy))
    data["sigma_k_yx"] = -0.05 * gamma_dot**2 - 1e-9
    ds = xr.Dataset({k: ("y", np.asarray(v, float), {"units": "1", "long_name": k}) for k, v in data.items()},
                    coords={"y": y},
                    attrs={"run": run, "P_e": P_e, "V": V if V is not None else np.nan,
                           "F": 20.0 * 50 if V is None else np.nan,
                           "sigma_yx_plate": -sig * 1.02, "sigma_yx_plate_se": 0.3, "steady_start": 100.0,
                           "window": 200.0, "material": json.dumps({"mu": 0.3, "e": 0.82}), "seed": seed})
    return _with_se(ds, rng)


def continuum(run, seed=0):
    """A continuum solution beside MD profiles (interfaces.md section 4)."""
    md = deep_profile(run, seed)
    rng = np.random.default_rng(seed)
    D = published.D_FIT.get(run, np.nan)
    D_fit = 1.2 * (D if np.isfinite(D) else 2.0)
    return xr.Dataset(
        {"rho": ("y", md["rho"].values + 0.02), "u": ("y", md["u"].values * 1.05),
         "rho_md": ("y", md["rho"].values + 0.01 * rng.standard_normal(md.sizes["y"])),
         "u_md": ("y", md["u"].values)},
        coords={"y": md["y"].values},
        attrs={"run": run, "D_fit": D_fit, "D_fit_se": 0.15 * D_fit, "D_paper": D, "rho_rms_fit": 0.02,
               "rho_rms_paper": 0.03, "u_rms_fit": 0.1, "u_rms_paper": 0.15},
    )


def _const(value, stderr, units="1", description=""):
    return {"value": value, "stderr": stderr, "bootstrap_stderr": stderr * 1.1, "units": units,
            "description": description}


def fits(pressures=(20, 30, 40), runs=("P10V5", "P10V50", "P50V5", "P50V50", "P20F10")):
    """Fit JSON contents keyed by file stem (interfaces.md section 4)."""
    thr = {}
    for P in pressures:
        thr[f"sigma_1_P{P}"] = _const(0.315 * P, 0.3)
        thr[f"sigma_2_P{P}"] = _const(0.235 * P, 0.3)
        thr[f"gamma_dot_jump_P{P}"] = _const(0.3, 0.05)
        thr[f"rho_jump_P{P}"] = _const(0.2, 0.03)
    out = {
        "thin_thresholds": thr,
        "order_parameter": {"rho_star": _const(0.61, 0.02), "A": _const(24.0, 2.0), "delta_star": _const(0.262, 0.005)},
        "q_exponents": {"alpha_thin": _const(2.4, 0.1), "alpha_xy_thin": _const(2.45, 0.1),
                        "alpha_x_thin": _const(1.8, 0.1), "alpha_y_thin": _const(2.0, 0.1),
                        "beta_y_thin": _const(1.2, 0.05), "alpha_deep": _const(2.6, 0.2),
                        "alpha_y_deep": _const(1.9, 0.2), "beta_y_deep": _const(1.2, 0.1)},
        "viscosity": {"mu_f_thin": _const(11.5, 0.5), "mu_f_deep": _const(12.5, 1.0),
                      **{f"mu_f_P{P}": _const(12.0 + 0.1 * P / 10, 0.6) for P in pressures},
                      "kinetic_collapse_slope": _const(1.05, 0.05), "full_over_fluid_near_solid": _const(40.0, 5.0),
                      "full_over_fluid_dense": _const(4.0, 0.4)},
        "gnu": {"rms_log_cs_thin": _const(0.08, 0.02), "rms_log_luding_thin": _const(0.1, 0.02),
                "rms_log_luding_deep": _const(0.15, 0.03)},
        "temperature": {"A_T": _const(1.5, 0.05, "1"), "savage_exponent": _const(1.02, 0.04)},
        "deep_stress": {**{f"sigma_yx_{r}": _const(_table1()[r] * 1.02, 0.3) for r in runs},
                        "bagnold_exponent": _const(2.0, 0.1)},
    }
    return {name: {"name": name, "inputs": [], "code_hash": "synthetic", "method": "synthetic",
                   "constants": consts, "data_range": {}, "residuals": [], "n_points": 10}
            for name, consts in out.items()}


def trajectory(path, n_free=60, Lx=20.0, frames=2, seed=0, scene=None):
    """A tiny AMBER-convention trajectory with plates and contacts (interfaces.md section 2)."""
    rng = np.random.default_rng(seed)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    nplate = int(Lx / 2)
    xb = np.arange(nplate) * 2.0 + 1.0
    side = int(np.ceil(np.sqrt(n_free * Lx / 10)))
    gx = (np.arange(n_free) % side) * (Lx / side) + 0.5
    gy = (np.arange(n_free) // side) * 1.0 + 2.5
    height = gy.max() + 2.5
    x = np.concatenate([xb, xb, gx])
    y = np.concatenate([np.zeros(nplate), np.full(nplate, height), gy])
    radius = np.concatenate([np.ones(2 * nplate), rng.uniform(0.45, 0.55, n_free)])
    body = np.concatenate([np.ones(nplate), 2 * np.ones(nplate), np.zeros(n_free)]).astype(np.int8)
    n = x.size
    tmp = path.with_name(path.name + ".part")
    with netCDF4.Dataset(tmp, "w") as nc:
        nc.Conventions = "AMBER"
        nc.ConventionVersion = "1.0"
        nc.program = "grainflow"
        nc.programVersion = "synthetic"
        nc.scene = json.dumps(scene or {"kind": "thin", "P": 40})
        nc.material = json.dumps({"mu": 0.5, "e": 0.92})
        nc.engine = json.dumps({"dt": 1e-4, "integrator": "verlet"})
        nc.seed = seed
        nc.code_hash = "synthetic"
        nc.t_c = 4.97e-3
        nc.complete = 1
        for dim, size in (("frame", None), ("atom", n), ("spatial", 3), ("cell_spatial", 3), ("plate", 2),
                          ("contact", None)):
            nc.createDimension(dim, size)
        nc.createVariable("radius", "f8", ("atom",))[:] = radius
        nc.createVariable("mass", "f8", ("atom",))[:] = (2 * radius) ** 2
        nc.createVariable("body", "i1", ("atom",))[:] = body
        t = nc.createVariable("time", "f8", ("frame",))
        coords = nc.createVariable("coordinates", "f4", ("frame", "atom", "spatial"))
        vel = nc.createVariable("velocities", "f4", ("frame", "atom", "spatial"))
        cell = nc.createVariable("cell_lengths", "f8", ("frame", "cell_spatial"))
        delta = nc.createVariable("applied_delta", "f8", ("frame",))
        cc = nc.createVariable("contact_count", "i4", ("frame",))
        cc.sample_dimension = "contact"
        cs = nc.createVariable("contact_start", "i8", ("frame",))
        ci = nc.createVariable("contact_i", "i4", ("contact",))
        cj = nc.createVariable("contact_j", "i4", ("contact",))
        csol = nc.createVariable("contact_solid", "i1", ("contact",))
        start = 0
        for f in range(frames):
            t[f] = 0.5 * f
            coords[f] = np.column_stack([x, y, np.zeros(n)])
            vel[f] = np.column_stack([rng.normal(0, 0.1, n) * (body == 0), rng.normal(0, 0.1, n) * (body == 0),
                                      np.zeros(n)])
            cell[f] = [Lx, 0.0, 0.0]  # y and z not periodic (AMBER: length 0)
            delta[f] = 0.1 * (f + 1)
            pairs = rng.choice(np.arange(2 * nplate, n), size=(20, 2))
            pairs = pairs[pairs[:, 0] != pairs[:, 1]]
            cc[f] = len(pairs)
            cs[f] = start
            ci[start:start + len(pairs)] = pairs[:, 0]
            cj[start:start + len(pairs)] = pairs[:, 1]
            csol[start:start + len(pairs)] = rng.integers(0, 2, len(pairs))
            start += len(pairs)
    os.replace(tmp, path)
    return path


def write_all(root, pressures=(20, 30, 40), runs=("P10V5", "P10V50", "P50V5", "P50V50", "P20F10"), relax=True):
    """Write a synthetic results tree under root in the layout of DESIGN.md.

    Returns a dict of path lists: thin, relax, deep, fits, continuum, thin_traj, deep_traj.
    """
    root = Path(root)
    out = {"thin": [], "relax": [], "deep": [], "fits": [], "continuum": [], "thin_traj": [], "deep_traj": []}
    for P in pressures:
        out["thin"].append(_write_nc(thin_ramp(P), root / f"reduced/thin/P{P}_ramp.nc"))
        out["thin_traj"].append(trajectory(root / f"sim/thin/P{P}_ramp.nc", scene={"kind": "thin", "P": P}))
    if relax:
        out["relax"].append(_write_nc(relaxation(), root / "reduced/thin/P40_relax.nc"))
    for run in runs:
        out["deep"].append(_write_nc(deep_profile(run), root / f"reduced/deep/{run}.nc"))
        out["continuum"].append(_write_nc(continuum(run), root / f"continuum/{run}.nc"))
        out["deep_traj"].append(trajectory(root / f"sim/deep/{run}.nc", n_free=80, Lx=10.0,
                                           scene={"kind": "deep", "run": run}))
    for name, data in fits(pressures, runs).items():
        p = root / f"fits/{name}.json"
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(data))
        out["fits"].append(p)
    return out
