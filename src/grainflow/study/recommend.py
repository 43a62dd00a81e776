"""Recommended settings per preset, computed from the study's tables.

For every target preset an error budget (:data:`BUDGETS`) says how large an
error it tolerates; a setting is *supported* when every observable measured
for it is within that budget:

- deterministic observables (collision e and t_c, energy drift): rel_error <= budget;
- statistical observables (thin probe, thresholds, mu_f, q, deep profiles):
  |error| <= budget * |reference| + SE_FACTOR * sqrt(se^2 + se_ref^2), i.e. the
  bias is not resolved beyond the budget; the precision se / |reference| is
  reported beside it (and whether it meets the budget);
- same-realisation comparisons (window: sub-windows of one run; deep_length:
  prefixes of one production window) share their noise with the reference,
  so their bias must be within the budget outright: |error| <= budget |reference|;
- a row with no value (refused by the engine, fit impossible) never supports,
  nor does a dt the engine warns about (outcome ``warned``), nor a dt whose
  thin-layer probe was not run (the two-disk collision and the gas do not see
  the polydisperse layer's lightest pair).

Among supported settings the cheapest is recommended: the largest dt (per
integrator, the integrator with the lower CPU time per unit simulated time
wins), the shortest settle + window, the skin with the lowest CPU time per
particle-step whose trajectories agree, the smallest L_x, the shortest deep
window.  The data come from one preset's run of the study (``measured_at``);
budgets tighter than that run can resolve are flagged, not hidden.
"""

import json
import math
import os

import numpy as np

from grainflow.study.common import sidecar_path, to_jsonable, write_atomic

SE_FACTOR = 2.0
#: tolerated errors per target preset (relative unless stated)
BUDGETS = {
    "smoke": {"collision": 0.05, "drift": 1e-2, "thin": 0.5, "thresholds": 0.5, "mu_f_q": 0.5,
              "deep_u": 0.5, "deep_rho": 0.2, "size": 0.5, "skin_position": 1e-9},
    "quick": {"collision": 0.01, "drift": 1e-3, "thin": 0.2, "thresholds": 0.1, "mu_f_q": 0.2,
              "deep_u": 0.2, "deep_rho": 0.1, "size": 0.1, "skin_position": 1e-9},
    "paper": {"collision": 0.002, "drift": 1e-4, "thin": 0.05, "thresholds": 0.03, "mu_f_q": 0.1,
              "deep_u": 0.05, "deep_rho": 0.03, "size": 0.03, "skin_position": 1e-9},
}
BUDGET_MEANING = {
    "collision": "relative error of e and t_c of the two-disk collision",
    "drift": "|relative total-energy drift| and largest excursion of the elastic gas",
    "thin": "relative bias of the thin probe (rho, gamma_dot, -sigma^f_yx) vs the finest dt",
    "thresholds": "relative bias of sigma_1, sigma_2 vs the longest window",
    "mu_f_q": "relative bias of mu_f and the q exponent vs the longest window",
    "deep_u": "rms deviation of u(y) from the full window, relative to rms u",
    "deep_rho": "rms deviation of rho(y) from the full window (absolute)",
    "size": "relative shift of sigma_1, sigma_2 vs the largest L_x",
    "skin_position": "largest grain position difference from the reference skin (d)",
}


def _stat_ok(r, budget):
    """Statistical criterion of one row (see module docstring)."""
    v, ref = r["value"], r["reference"]
    if not (np.isfinite(v) and np.isfinite(ref)):
        return False
    se = r["stderr"] if np.isfinite(r["stderr"]) else 0.0
    return abs(v - ref) <= budget * abs(ref) + SE_FACTOR * math.sqrt(2.0) * se


def _bias_ok(r, budget):
    """Same-realisation criterion: |value - reference| <= budget |reference|."""
    v, ref = r["value"], r["reference"]
    return bool(np.isfinite(v) and np.isfinite(ref) and abs(v - ref) <= budget * abs(ref))


def _det_ok(r, budget):
    return bool(np.isfinite(r["rel_error"]) and r["rel_error"] <= budget)


def _precision(rows):
    vals = [r["stderr"] / abs(r["reference"]) for r in rows
            if np.isfinite(r["stderr"]) and np.isfinite(r["reference"]) and r["reference"] != 0]
    return max(vals) if vals else math.nan


def recommend_timestep(frame, budget):
    """Largest supported dt per integrator and the cheaper integrator."""
    out = {"candidates": []}
    best = {}
    for (integ, ratio), sub in frame.groupby(["integrator", "dt_ratio"]):
        rows = sub.to_dict("records")
        failing = []
        for r in rows:
            part = r["part"]
            ok = (_det_ok(r, budget["collision"]) if part == "collision" else
                  _det_ok(r, budget["drift"]) if part == "drift" else _stat_ok(r, budget["thin"]))
            if str(r["outcome"]).startswith("warned"):
                ok = False  # the engine warns at this dt on the polydisperse layer
            if not ok:
                failing.append(f"{r['observable']} ({r['outcome']})" if r["outcome"] != "ok"
                               else r["observable"])
        if not (sub["part"] == "thin").any():
            failing.append("thin probe (not run at this dt)")
        thin = sub[(sub["part"] == "thin") & (sub["particle_steps"] > 0)]
        basis = thin if len(thin) else sub[sub["part"] == "drift"]
        steps = float(basis["particle_steps"].sum()) if len(basis) else 0.0
        per = float(basis["cpu_s"].sum()) / steps if steps > 0 else math.nan
        cand = {"integrator": integ, "dt_ratio": int(ratio), "dt": float(sub["dt"].iloc[0]),
                "supported": not failing, "failing": failing, "cpu_s_per_particle_step": per,
                "thin_probe_measured": bool(len(thin))}
        out["candidates"].append(cand)
        if not failing and (integ not in best or ratio < best[integ]["dt_ratio"]):
            best[integ] = cand
    for integ, cand in best.items():
        # cost per unit simulated time ~ (CPU per particle-step) / dt
        cand["cpu_s_per_particle_time"] = cand["cpu_s_per_particle_step"] / cand["dt"]
    out["per_integrator"] = best
    ranked = sorted(best.values(), key=lambda c: (not np.isfinite(c["cpu_s_per_particle_time"]),
                                                  c["cpu_s_per_particle_time"]))
    out["recommended"] = ({k: ranked[0][k] for k in ("integrator", "dt", "dt_ratio")}
                          if ranked else None)
    if not ranked:
        out["note"] = "no measured dt meets this budget"
    return out


def recommend_window(frame, budget):
    """Shortest (settle + window) whose sigma_1, sigma_2, mu_f and q biases are within budget."""
    out = {"candidates": []}
    for (S, W), sub in frame.groupby(["settle", "window"]):
        rows = sub.to_dict("records")
        failing = [r["observable"] for r in rows if not _bias_ok(
            r, budget["thresholds"] if r["observable"] in ("sigma_1", "sigma_2") else budget["mu_f_q"])]
        out["candidates"].append({"settle": float(S), "window": float(W), "supported": not failing,
                                  "failing": failing, "precision": _precision(rows),
                                  "cpu_s": float(sub["cpu_s"].max())})
    ok = sorted((c for c in out["candidates"] if c["supported"]), key=lambda c: c["settle"] + c["window"])
    out["recommended"] = {"settle_time": ok[0]["settle"], "sample_time": ok[0]["window"],
                          "precision_within_budget": bool(ok[0]["precision"] <= budget["thresholds"])
                          } if ok else None
    if not ok:
        out["note"] = "no measured window meets this budget"
    return out


def recommend_skin(frame, budget):
    """Cheapest skin whose trajectories agree with the reference skin."""
    out = {"candidates": []}
    for skin, sub in frame.groupby("skin"):
        d = sub[sub["observable"] == "max_position_difference"]["value"]
        per = sub[sub["observable"] == "cpu_s_per_particle_step"]["value"]
        out["candidates"].append({"skin": float(skin), "agrees": bool(len(d) and d.max()
                                                                      <= budget["skin_position"]),
                                  "cpu_s_per_particle_step": float(per.iloc[0]) if len(per) else math.nan})
    ok = sorted((c for c in out["candidates"] if c["agrees"]), key=lambda c: c["cpu_s_per_particle_step"])
    out["recommended"] = {"skin": ok[0]["skin"]} if ok else None
    return out


def seed_spread(protocol):
    """{observable: standard deviation over seeds} from the protocol knob's table
    (its ``seed spread`` rows), or {} when it is absent."""
    if protocol is None:
        return {}
    rows = protocol[protocol["setting"] == "seed spread"]
    return {str(r["observable"]).removesuffix("_seed_spread"): float(r["value"])
            for _, r in rows.iterrows() if np.isfinite(r["value"])}


def recommend_size(frame, budget, spread=None):
    """Smallest L_x whose sigma_1, sigma_2 shift from the largest is within budget.

    Each size is one realisation, so a shift must also exceed the thresholds'
    spread over seeds (``spread``: {observable: sd}, from the protocol knob),
    added in quadrature to the ramp resolution se.
    """
    spread = spread or {}
    out = {"candidates": [], "seed_spread": spread}
    for Lx, sub in frame.groupby("Lx"):
        rows = sub[sub["observable"].isin(["sigma_1", "sigma_2"])].to_dict("records")
        for r in rows:
            se = r["stderr"] if np.isfinite(r["stderr"]) else 0.0
            r["stderr"] = math.hypot(se, spread.get(r["observable"], 0.0))
        failing = [r["observable"] for r in rows if not _stat_ok(r, budget["size"])]
        out["candidates"].append({"Lx": float(Lx), "supported": not failing, "failing": failing})
    ok = sorted((c for c in out["candidates"] if c["supported"]), key=lambda c: c["Lx"])
    out["recommended"] = {"Lx": ok[0]["Lx"]} if ok else None
    return out


def recommend_deep(frame, budget):
    """Shortest deep production window whose u and rho profiles are within budget."""
    out = {"candidates": []}
    for w, sub in frame.groupby("window"):
        u = sub[sub["observable"] == "u_profile_rms_dev"]["value"]
        rho = sub[sub["observable"] == "rho_profile_rms_dev"]["value"]
        ok = bool(len(u) and len(rho) and u.iloc[0] <= budget["deep_u"] and rho.iloc[0] <= budget["deep_rho"])
        out["candidates"].append({"window": float(w), "supported": ok,
                                  "u_dev": float(u.iloc[0]) if len(u) else math.nan,
                                  "rho_dev": float(rho.iloc[0]) if len(rho) else math.nan})
    ok = sorted((c for c in out["candidates"] if c["supported"]), key=lambda c: c["window"])
    out["recommended"] = {"window": ok[0]["window"]} if ok else None
    return out


RECOMMENDERS = {"timestep": recommend_timestep, "window": recommend_window, "skin": recommend_skin,
                "size": recommend_size, "deep_length": recommend_deep}
#: knobs whose tables are read (and must be valid) but recommend nothing, and why
NOT_RECOMMENDING = {
    "extremes": "what was tried at the extremes and what happened: outcomes, not a cost-error trade",
}


def recommend(tables, measured_at):
    """Recommendation dict from {knob: DataFrame}; see the module docstring."""
    out = {"measured_at": measured_at, "se_factor": SE_FACTOR,
           "criterion": {"deterministic": "rel_error <= budget",
                         "statistical": "|error| <= budget |reference| + se_factor sqrt(2) se",
                         "same_realisation": "|error| <= budget |reference| (window, deep_length)"},
           "budgets": BUDGETS, "budget_meaning": BUDGET_MEANING,
           "knobs_measured": sorted(tables), "per_preset": {},
           "not_recommending": {k: v for k, v in NOT_RECOMMENDING.items() if k in tables}}
    for preset, budget in BUDGETS.items():
        rec = {}
        for knob, fn in RECOMMENDERS.items():
            if knob not in tables:
                rec[knob] = {"recommended": None, "note": "not measured"}
            elif knob == "size":
                rec[knob] = fn(tables[knob], budget, seed_spread(tables.get("protocol")))
            else:
                rec[knob] = fn(tables[knob], budget)
        out["per_preset"][preset] = rec
    return out


def recommend_files(csvs, out, params=None):
    """Read the knobs' CSVs (+ their JSON descriptions), write the recommendation JSON."""
    import pandas as pd

    if not csvs:
        raise ValueError("grainflow study recommend needs --inputs: the knobs' CSV files")
    tables, presets = {}, set()
    for path in csvs:
        if not os.path.exists(path):
            raise FileNotFoundError(f"study table {path} does not exist")
        side = sidecar_path(path)
        if not os.path.exists(side):
            raise FileNotFoundError(f"study table {path} has no column description {side}")
        with open(side) as fh:
            meta = json.load(fh)
        tables[meta["knob"]] = pd.read_csv(path)
        presets.add(meta["preset"])
    if params:
        wanted = json.loads(params).get("preset") if isinstance(params, str) else params.get("preset")
        if wanted and presets != {wanted}:
            raise ValueError(f"study tables were measured at presets {sorted(presets)}, "
                             f"expected {wanted!r}")
    rec = recommend(tables, ",".join(sorted(presets)))
    write_atomic(out, json.dumps(to_jsonable(rec), indent=1) + "\n")
    return rec


#: knob -> [(label, path of the preset value, key of the recommendation, "safer" direction)]
#: "safer": +1 if a larger preset value than recommended only costs more (windows, L_x),
#: -1 if a smaller one does (dt), 0 if any value gives the same results (skin)
PRESET_SETTINGS = {
    "timestep": [("engine.integrator", ("engine", "integrator"), "integrator", None),
                 ("engine.dt", ("engine", "dt"), "dt", -1)],
    "window": [("thin.ramp.settle_time", ("thin", "ramp", "settle_time"), "settle_time", +1),
               ("thin.ramp.sample_time", ("thin", "ramp", "sample_time"), "sample_time", +1)],
    "skin": [("engine.skin", ("engine", "skin"), "skin", 0)],
    "size": [("thin.geometry.Lx", ("thin", "geometry", "Lx"), "Lx", +1)],
    "deep_length": [("deep.run.window", ("deep", "run", "window"), "window", +1)],
}


def _get(tree, path):
    for key in path:
        if not isinstance(tree, dict) or key not in tree:
            return None
        tree = tree[key]
    return tree


def compare_preset(recommendation, preset):
    """How a preset's settings stand against the study's recommendation for it.

    recommendation: the record of :func:`recommend`; preset: the preset dict
    (``name`` picks ``per_preset[name]``; its optional ``basis`` maps a setting's
    label to the measurement it cites).  One dict per setting: ``knob``,
    ``setting``, ``preset`` and ``recommended`` values, ``status`` and ``basis``.
    status: "follows" (equal within 1 %), "safer" (costs more than needed: a
    smaller dt, longer windows, a larger L_x), "cost only" (skin: results do
    not depend on it), "outside" (less than the study supports), or
    "not measured".
    """
    per = recommendation.get("per_preset", {}).get(preset.get("name"), {})
    basis = preset.get("basis") or {}
    rows = []
    for knob, settings in PRESET_SETTINGS.items():
        rec = (per.get(knob) or {}).get("recommended") or {}
        for label, path, key, safer in settings:
            ours, theirs = _get(preset, path), rec.get(key)
            if theirs is None or ours is None:
                status = "not measured"
            elif safer is None or isinstance(ours, str):
                status = "follows" if ours == theirs else "outside"
            elif math.isclose(float(ours), float(theirs), rel_tol=0.01):
                status = "follows"
            elif safer == 0:
                status = "cost only"
            else:
                status = "safer" if (float(ours) - float(theirs)) * safer > 0 else "outside"
            rows.append({"knob": knob, "setting": label, "preset": ours, "recommended": theirs,
                         "status": status, "basis": basis.get(label, "")})
    return rows
