"""Claim metrics that no fit file holds, computed directly from the reduced files.

Each returns (value, standard error or None), or (None, None, reason) when its
data are there but give no value (the claim is then not-run for that reason),
or None when its data are missing; :func:`derived_metrics` collects them as
:class:`Metric`, marked with the runs that are not steady.
"""

from typing import NamedTuple

import numpy as np

from grainflow.fit.continuum import md_interface_width
from grainflow.fit.ramps import ends_flowing, flowing_steps, ramp_directions, relaxation_times
from grainflow.plots.data import var
from grainflow.reduce.steady import is_not_steady
from grainflow.theory.order_parameter import SOLID_SIDE_RHO


class Metric(NamedTuple):
    """A derived claim metric: value and standard error (None: none or unknown), why there is
    no value (""), and the runs behind it marked not steady ("": none)."""

    value: object
    se: object
    why: str = ""
    unsteady: str = ""
    left_out: str = ""


def thin_nu_spread(thin):
    """Largest over P of std(nu)/mean(nu) on the flowing ramp-down steps with rho > 0.1."""
    spreads = []
    for ds in thin.values():
        _, down = ramp_directions(ds)
        nu, _ = var(ds, "nu")
        rho, _ = var(ds, "rho")
        sel = down & flowing_steps(ds) & (rho > 0.1)
        if np.count_nonzero(sel) >= 2:
            spreads.append(float(np.std(nu[sel]) / np.mean(nu[sel])))
    return (max(spreads), None) if spreads else None


def thin_T_over_P_spread(thin, n_grid=20):
    """rms over a common rho grid of the spread (std over P) of ln(T/P) on flowing steps.

    Each pressure's ln(T/P)(rho) is interpolated linearly on the rho range that all
    pressures cover; needs at least two pressures.
    """
    curves = []
    for P, ds in thin.items():
        rho, _ = var(ds, "rho")
        T, _ = var(ds, "T")
        sel = flowing_steps(ds) & (T > 0) & np.isfinite(rho)
        if np.count_nonzero(sel) >= 2:
            order = np.argsort(rho[sel])
            curves.append((rho[sel][order], np.log(T[sel][order] / P)))
    if len(curves) < 2:
        return None
    lo = max(c[0][0] for c in curves)
    hi = min(c[0][-1] for c in curves)
    if not hi > lo:
        return None
    grid = np.linspace(lo, hi, n_grid)
    stack = np.array([np.interp(grid, r, lt) for r, lt in curves])
    return float(np.sqrt(np.mean(np.var(stack, axis=0)))), None


def relaxation_ratio(relax):
    """t_1/2 of the branch that goes to flow over t_1/2 of the branch that jams."""
    times = relaxation_times(relax)
    flows = [ends_flowing(t) for t in times]
    flow = [t for t, f in zip(times, flows) if f is True and t["t_half"]]
    jam = [t for t, f in zip(times, flows) if f is False and t["t_half"]]
    if not flow or not jam:
        ended = ", ".join(f"amplitude {t['kick_amplitude']:g} "
                          f"{'flowing' if f else 'jammed' if f is False else 'unknown'}"
                          f" (gamma_dot {t.get('gamma_dot_final') or float('nan'):.3g})"
                          for t, f in zip(times, flows))
        rate = times[0]["jam_rate"] if times else float("nan")
        return None, None, (f"no pair of one branch that flows and one that jams again to compare: "
                            f"{ended} at the end (flowing above gamma_dot = {rate:g})")
    return flow[0]["t_half"] / jam[0]["t_half"], None


def _normal_anisotropy(datasets, xx, yy, where):
    """Median over ``where(ds)`` of every dataset of |xx/yy - 1| (variables named xx, yy)."""
    vals = []
    for ds in datasets.values():
        sxx, _ = var(ds, xx)
        syy, _ = var(ds, yy)
        if sxx is None or syy is None:
            continue
        sel = where(ds) & (np.abs(syy) > 0)
        vals.extend(np.abs(sxx[sel] / syy[sel] - 1.0))
    return (float(np.median(vals)), None) if vals else None


def thin_fluid_normal_anisotropy(thin):
    """Median over flowing steps (all P) of |sigma^f_xx/sigma^f_yy - 1|."""
    return _normal_anisotropy(thin, "sigma_f_xx", "sigma_f_yy", flowing_steps)


def thin_full_stress_at_stop(thin):
    """|sigma_yx|/P at the slowest flowing step, averaged over P (with the spread over P as se)."""
    vals = []
    for P, ds in thin.items():
        g, _ = var(ds, "gamma_dot")
        s, _ = var(ds, "sigma_yx")
        sel = flowing_steps(ds) & (g > 0)
        if np.any(sel):
            i = np.nonzero(sel)[0][np.argmin(g[sel])]
            vals.append(abs(s[i]) / P)
    if not vals:
        return None
    se = float(np.std(vals) / np.sqrt(len(vals))) if len(vals) > 1 else None
    return float(np.mean(vals)), se


def _lower_half(ds):
    y = np.asarray(ds["y"].values, dtype=float)
    nu, _ = var(ds, "nu")
    return (y < 0.5 * np.nanmax(y)) & (nu > 0.05)


def deep_nu_bulk(deep):
    """Mean over runs of the median nu in the lower half of the bed (se: spread over runs)."""
    vals = [float(np.median(ds["nu"].values[_lower_half(ds)])) for ds in deep.values() if np.any(_lower_half(ds))]
    if not vals:
        return None
    return float(np.mean(vals)), (float(np.std(vals) / np.sqrt(len(vals))) if len(vals) > 1 else None)


def sheared_zone(ds):
    """Bulk bins of a deep run in its sheared zone: rho < SOLID_SIDE_RHO (the fluidised top and
    the interface) with grains present (nu > 0.05).  The static part below, whose normal
    stresses the preparation set, is left out."""
    nu, _ = var(ds, "nu")
    rho, _ = var(ds, "rho")
    bulk = np.asarray(ds["bulk"].values, dtype=bool) if "bulk" in ds else np.ones(nu.shape, bool)
    with np.errstate(invalid="ignore"):
        return bulk & (nu > 0.05) & (rho < SOLID_SIDE_RHO)


def deep_normal_anisotropy(deep):
    """Median over the sheared zone (:func:`sheared_zone`) of every run of |sigma_xx/sigma_yy - 1|."""
    return _normal_anisotropy(deep, "sigma_xx", "sigma_yy", sheared_zone)


def deep_rho_plateau(continuum):
    """Mean over the continuum files of the MD order parameter's deep plateau rho_inf (se:
    the largest flatness spread of a plateau, rho_inf_sd, or the spread over runs)."""
    vals = [(float(ds.attrs["rho_inf"]), float(ds.attrs["rho_inf_sd"])) for ds in continuum.values()
            if "rho_inf" in ds.attrs]
    if not vals:
        return None
    v = np.array(vals)
    spread = float(np.std(v[:, 0], ddof=1)) if len(v) > 1 else 0.0
    return float(np.mean(v[:, 0])), max(float(np.max(v[:, 1])), spread)


def interface_width(ds):
    """Interface width in d of a reduced deep file: rho / rho_inf from 0.75 up to 0.25
    (:func:`grainflow.fit.continuum.md_interface_width`); None if it has none."""
    got = md_interface_width(ds)
    return None if got is None else got[0]


def deep_interface_width_ratio(deep):
    """Mean interface width (rho / rho_inf 0.75 -> 0.25, :func:`interface_width`) of the P_e = 50
    runs over that of the P_e = 10 runs."""
    widths = {10: [], 50: []}
    for run, ds in deep.items():
        P = float(ds.attrs.get("P_e", np.nan))
        w = interface_width(ds)
        if w is not None and int(round(P)) in widths and run.startswith(("P10V", "P50V")):
            widths[int(round(P))].append(w)
    if not widths[10] or not widths[50] or np.mean(widths[10]) <= 0:
        return None
    return float(np.mean(widths[50]) / np.mean(widths[10])), None


def deep_velocity_exponential(deep):
    """Median over runs of r^2 of ln u linear in y, over bins with 1e-3 < u/u_max < 0.9."""
    r2 = []
    for ds in deep.values():
        y = np.asarray(ds["y"].values, dtype=float)
        u, _ = var(ds, "u")
        if u is None:
            continue
        umax = np.nanmax(u)
        sel = np.isfinite(u) & (u > 1e-3 * umax) & (u < 0.9 * umax) & _lower_or_all(ds)
        if np.count_nonzero(sel) < 4:
            continue
        r = np.corrcoef(y[sel], np.log(u[sel]))[0, 1]
        r2.append(r * r)
    return (float(np.median(r2)), None) if r2 else None


def _lower_or_all(ds):
    return np.asarray(ds["nu"].values, dtype=float) > 0.05


def deep_top_layer_P10V50(deep, nu_dilute=0.75):
    """Thickness of the dilute top layer (nu < 0.75) of P10V50 over the largest of the other runs."""
    def thickness(ds):
        nu = np.asarray(ds["nu"].values, dtype=float)
        y = np.asarray(ds["y"].values, dtype=float)
        h = float(np.median(np.diff(y))) if y.size > 1 else 1.0
        return h * np.count_nonzero((nu > 0.05) & (nu < nu_dilute))

    if "P10V50" not in deep or len(deep) < 2:
        return None
    others = [thickness(ds) for run, ds in deep.items() if run != "P10V50"]
    if max(others) <= 0:
        return None
    return thickness(deep["P10V50"]) / max(others), None


def not_steady(datasets):
    """Comma-separated names of the datasets (name -> Dataset) whose ``steady`` attribute
    says not steady; "" if none does."""
    return ", ".join(str(name) for name, ds in datasets.items() if is_not_steady(ds.attrs.get("steady")))


def derived_metrics(inp):
    """name -> :class:`Metric` for every metric whose data exist in the FigureInputs ``inp``."""
    out = {}
    candidates = {
        "thin_nu_spread": (thin_nu_spread, inp.thin),
        "thin_T_over_P_spread": (thin_T_over_P_spread, inp.thin),
        "thin_fluid_normal_anisotropy": (thin_fluid_normal_anisotropy, inp.thin),
        "thin_full_stress_at_stop": (thin_full_stress_at_stop, inp.thin),
        "relaxation_ratio": (relaxation_ratio, inp.relax),
        "deep_nu_bulk": (deep_nu_bulk, inp.deep),
        "deep_normal_anisotropy": (deep_normal_anisotropy, inp.deep),
        "deep_rho_plateau": (deep_rho_plateau, inp.continuum),
        "deep_interface_width_ratio": (deep_interface_width_ratio, inp.deep),
        "deep_velocity_exponential": (deep_velocity_exponential, inp.deep),
        "deep_top_layer_P10V50": (deep_top_layer_P10V50, inp.deep),
    }
    for name, (fn, data) in candidates.items():
        if data is None or (isinstance(data, dict) and not data):
            continue
        if isinstance(data, dict):
            # a metric over several runs is taken over the steady ones, naming those left out
            runs = not_steady(data)
            steady = {k: ds for k, ds in data.items() if not is_not_steady(ds.attrs.get("steady"))}
            if not steady:
                out[name] = Metric(None, None, why=f"no steady run to measure it on ({runs} not steady)")
                continue
            got = fn(steady)
            if got is None and runs:
                out[name] = Metric(None, None, why=f"the steady runs give no value ({runs} left out: not steady)")
            elif got is not None:
                out[name] = Metric(*got, left_out=runs)
            continue
        got = fn(data)
        if got is not None:
            out[name] = Metric(*got)
    return out
