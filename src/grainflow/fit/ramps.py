"""Reading the reduced thin ramps and relaxation records: which steps flow, the
ramp's direction, and how fast a kicked layer relaxes.

Shared by the report's derived claims (:mod:`grainflow.report.derived`) and the
figures (:mod:`grainflow.plots.thin`).  Reduced files as in docs/interfaces.md
section 3: a ramp has dim ``step`` with coords ``direction`` ("up"/"down") and
``flow_state``; a relaxation record has dims ``branch``, ``time``.
"""

import numpy as np

from grainflow.io.jsonarg import json_attr
from grainflow.reduce.params import ReduceParams

__all__ = ["ends_flowing", "flowing_steps", "jam_rate", "ramp_directions", "relaxation_times"]


def ramp_directions(ds):
    """Boolean masks (up, down) over the ramp steps."""
    d = np.asarray(ds["direction"].values).astype(str)
    return d == "up", d == "down"


def flowing_steps(ds):
    """Steps in which the layer flows (flow_state not 'jammed', or gamma_dot > 0)."""
    if "flow_state" in ds:
        return np.asarray(ds["flow_state"].values).astype(str) != "jammed"
    return np.asarray(ds["gamma_dot"].values, dtype=float) > 0


def jam_rate(ds):
    """The strain rate below which the reduction counted a layer as jammed: the file's own
    ``params`` attribute, else the reductions' default (:class:`grainflow.reduce.params.ReduceParams`)."""
    params = json_attr(ds.attrs, "params")
    if params is not None and params.get("jam_rate") is not None:
        return float(params["jam_rate"])
    return ReduceParams().jam_rate


def ends_flowing(info):
    """True if a kicked branch (a relaxation_times entry) ends flowing, False if it re-jams,
    None if unknown: by its final strain rate (above its ``jam_rate``), else by rho_final < 0.5."""
    g = info.get("gamma_dot_final")
    if g is not None and np.isfinite(g):
        return g > info.get("jam_rate", ReduceParams().jam_rate)
    if info.get("rho_final") is None:
        return None
    return info["rho_final"] < 0.5


def relaxation_times(relax, window=5):
    """Half-relaxation time of rho per kick branch.

    rho is smoothed by a running mean over ``window`` samples (single-frame values
    are noisy).  A kick knocks contacts loose, so rho just after the kick
    (rho_kicked, the first sample after it) is the start of the relaxation toward
    the final value (mean of the last 10 % of the record): back to ~1 when the
    layer re-jams, to the fluid branch when it flows.  t_1/2 is the time from the
    kick until rho has covered half of the way from rho_kicked to the final value.
    gamma_dot_final (mean |strain rate| over the last 10 %, when the file has
    gamma_dot) tells the two outcomes apart (:func:`ends_flowing`).
    relax: reduced relaxation dataset (rho(branch, time)).  Returns a list of dicts
    {kick_amplitude, rho_start (before the kick), rho_kicked, rho_final,
    gamma_dot_final, t_half, jam_rate} (None where undefined).
    """
    t = np.asarray(relax["time"].values, dtype=float)
    rate = jam_rate(relax)
    out = []
    amps = relax["kick_amplitude"].values if "kick_amplitude" in relax.coords else np.arange(relax.sizes["branch"])
    for b in range(relax.sizes["branch"]):
        r = np.asarray(relax["rho"].isel(branch=b).values, dtype=float)
        ok = np.isfinite(r)
        info = {"kick_amplitude": float(amps[b]), "rho_start": None, "rho_kicked": None, "rho_final": None,
                "gamma_dot_final": None, "t_half": None, "jam_rate": rate}
        out.append(info)
        if np.count_nonzero(ok) < 3:
            continue
        tt, rr = t[ok], r[ok]
        w = max(1, min(window, rr.size // 3))
        rs = np.convolve(rr, np.ones(w) / w, mode="same")
        edge = w // 2
        rs[:edge], rs[rs.size - edge:] = rr[:edge], rr[rr.size - edge:]  # no zero padding at the ends
        before = np.nonzero(tt <= 0)[0]
        i0 = before[-1] if before.size else 0
        tail = max(1, (rr.size - i0) // 10)
        final = float(np.mean(rr[-tail:]))
        info.update(rho_start=float(rr[i0]), rho_final=final)
        if "gamma_dot" in relax:
            g = np.asarray(relax["gamma_dot"].isel(branch=b).values, dtype=float)[ok]
            info["gamma_dot_final"] = float(np.nanmean(np.abs(g[-tail:])))
        if i0 + 1 >= rr.size:
            continue
        j = i0 + 1
        kicked = float(rr[j])
        info["rho_kicked"] = kicked
        if final == kicked:
            continue
        half = 0.5 * (kicked + final)
        crossed = np.nonzero((np.arange(rr.size) > j) & ((rs - half) * np.sign(final - kicked) >= 0))[0]
        if crossed.size:
            info["t_half"] = float(tt[crossed[0]] - tt[j])
    return out
