"""The paper's claims (SPEC.md section 8) as data, and their pass/fail/not-run verdicts.

Each claim names where our number comes from: a constant of a fit JSON
(interfaces.md sections 4 and 4a), an attribute of a continuum file, or a
metric derived from the reduced files (:mod:`grainflow.report.derived`).

Verdict (stated in the report): with our value x, its standard error s (0 if
unknown), the paper's value p and the tolerance t,
- kind "equal":    pass iff |x - p| <= t + 2 s and 2 s <= t (a number too
  uncertain to tell the paper's value from one a tolerance away is no pass);
- kind "at_least": pass iff x - 2 s >= p (the paper states a lower bound);
- kind "at_most":  pass iff x + 2 s <= p;
- otherwise fail; no finite x, or kind "qualitative" (the paper gives no
  number): not-run.  A claim is never a pass without a number behind it.

A threshold read off a ramp depends on the protocol (preparation, step, settle
and averaging time, size) and on the realisation: those claims carry the
protocol and the spread over seeds measured by the study's protocol knob
(:func:`threshold_context`), and their uncertainty is that of one
realisation, sqrt(se^2 + sd_seeds^2).
"""

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from grainflow.io.atomic import atomic_path
from grainflow.plots import paper

COLUMNS = ("id", "section", "quantity", "paper", "reproduced", "uncertainty", "tolerance", "status",
           "protocol", "seed_spread")
#: thresholds read off a ramp: observable of the study's protocol knob -> claim id pattern
THRESHOLD_CLAIMS = {"sigma_1": "thin.sigma_1_P{P}", "sigma_2": "thin.sigma_2_P{P}",
                    "gamma_dot_jump": "thin.gamma_dot_jump_P{P}", "rho_jump": "thin.rho_jump_P{P}"}
KINDS = ("equal", "at_least", "at_most", "qualitative")


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    id: stable identifier; section: "thin" or "deep"; quantity: what is compared
    (with units); paper: the paper's value (None for qualitative claims);
    tolerance: allowed |ours - paper| before the uncertainty is added;
    source: ("fit", file key, constant key) | ("continuum", run, attr) |
    ("derived", metric name) | None; kind: one of KINDS; figure: where it is shown.
    """

    id: str
    section: str
    quantity: str
    paper: object
    tolerance: float
    source: tuple
    kind: str = "equal"
    figure: str = ""


def _thin_claims():
    c = [
        Claim("thin.sigma_1_P40", "thin", "flow starts at |sigma_yx| (P = 40) [mg/d]", 12.6, 1.0,
              ("fit", "thresholds", "sigma_1_P40"), figure="hysteresis"),
        Claim("thin.sigma_2_P40", "thin", "flow stops at |sigma_yx| (P = 40) [mg/d]", 9.4, 1.0,
              ("fit", "thresholds", "sigma_2_P40"), figure="hysteresis"),
        Claim("thin.gamma_dot_jump_P40", "thin", "gamma_dot just above yield (P = 40) [sqrt(g/d)]", 0.35, 0.15,
              ("fit", "thresholds", "gamma_dot_jump_P40"), figure="hysteresis"),
        Claim("thin.rho_jump_P40", "thin", "rho just above yield (P = 40)", 0.15, 0.10,
              ("fit", "thresholds", "rho_jump_P40"), figure="hysteresis"),
        Claim("thin.rho_star", "thin", "rho_* of F(rho, delta) = 0 (collapse over P)", paper.RHO_STAR, 0.05,
              ("fit", "order_parameter", "rho_star"), figure="rho_vs_delta"),
        Claim("thin.A", "thin", "A of F(rho, delta) = 0", paper.A_EXP, 5.0,
              ("fit", "order_parameter", "A"), figure="rho_vs_delta"),
        Claim("thin.delta_star", "thin", "delta_* of F(rho, delta) = 0", paper.DELTA_STAR, 0.03,
              ("fit", "order_parameter", "delta_star"), figure="rho_vs_delta"),
        Claim("thin.nu_constant", "thin", "relative spread std(nu)/mean(nu) for rho > 0.1 (ramp down)", 0.0, 0.03,
              ("derived", "thin_nu_spread"), figure="nu_T_vs_rho"),
        Claim("thin.T_over_P_collapse", "thin", "rms spread of ln(T/P) between pressures at equal rho", 0.0, 0.3,
              ("derived", "thin_T_over_P_spread"), figure="nu_T_vs_rho"),
        Claim("thin.relaxation_ratio", "thin", "t_1/2 toward flow / t_1/2 back to jammed (> 1: jamming faster)",
              1.0, 0.0, ("derived", "relaxation_ratio"), kind="at_least", figure="relaxation"),
        Claim("thin.q_alpha", "thin", "exponent of q = (1 - rho)^alpha, sigma_yx", paper.Q_EXP, 0.3,
              ("fit", "q_exponents", "alpha_thin"), figure="q_thin"),
        Claim("thin.q_alpha_xy", "thin", "exponent of q, sigma_xy", paper.Q_EXP, 0.3,
              ("fit", "q_exponents", "alpha_xy_thin"), figure="q_thin"),
        Claim("thin.q_x_alpha", "thin", "exponent of q_x = (1 - rho)^alpha", paper.QX_EXP, 0.3,
              ("fit", "q_exponents", "alpha_x_thin"), figure="q_thin"),
        Claim("thin.q_y_alpha", "thin", "exponent alpha of q_y = (1 - rho^beta)^alpha", paper.QY_EXP, 0.3,
              ("fit", "q_exponents", "alpha_y_thin"), figure="q_thin"),
        Claim("thin.q_y_beta", "thin", "beta of q_y = (1 - rho^beta)^alpha", paper.QY_BETA, 0.2,
              ("fit", "q_exponents", "beta_y_thin"), figure="q_thin"),
        Claim("thin.fluid_normal_equal", "thin", "median |sigma^f_xx/sigma^f_yy - 1| (flowing steps)", 0.0, 0.1,
              ("derived", "thin_fluid_normal_anisotropy"), figure="diagonal_stress"),
    ]
    for P in (20, 30, 40):
        c.append(Claim(f"thin.mu_f_P{P}", "thin", f"mu_f = -sigma^f_yx/gamma_dot at small gamma_dot (P = {P})",
                       paper.MU_F, 2.0, ("fit", "viscosity", f"mu_f_P{P}"), figure="viscosity_thin"))
    c += [
        Claim("thin.full_stress_finite", "thin", "|sigma_yx|/P at the slowest flowing step (finite as gamma_dot -> 0)",
              0.235, 0.05, ("derived", "thin_full_stress_at_stop"), figure="viscosity_thin"),
        Claim("thin.gnu_cs", "thin", "rms of ln(G/G_CS) for nu < 0.67", 0.0, 0.2,
              ("fit", "gnu", "rms_log_cs_thin"), figure="gnu_thin"),
        Claim("thin.gnu_fv", "thin", "rms of ln(G/G_FV) at high nu (free volume)", 0.0, 0.3,
              ("fit", "gnu", "rms_log_fv_thin"), figure="gnu_thin"),
        Claim("thin.gnu_luding", "thin", "rms of ln(G/G_L) (Luding) over all nu", 0.0, 0.3,
              ("fit", "gnu", "rms_log_luding_thin"), figure="gnu_thin"),
        Claim("thin.kinetic_collapse", "thin", "slope of -sigma^f_yx/mu_kin vs gamma_dot", 1.0, 0.2,
              ("fit", "viscosity", "kinetic_collapse_slope"), figure="viscosity_thin"),
        Claim("thin.savage", "thin", "exponent of T^1/2 vs gamma_dot (Savage: 1)", 1.0, 0.2,
              ("fit", "temperature", "savage_exponent"), figure="temperature"),
    ]
    return c


def _deep_claims():
    c = [Claim(f"deep.sigma_yx_{run}", "deep", f"-sigma_yx of run {run} (Table 1) [mg/d]", value,
               round(0.15 * value, 3), ("fit", "deep_stress", f"sigma_yx_{run}"), figure="deep_stress")
         for run, value in paper.SIGMA_YX_TABLE1.items()]
    c += [
        Claim("deep.nu_bulk", "deep", "median nu in the lower half of the bed (near random close packing)",
              paper.NU_C, 0.03, ("derived", "deep_nu_bulk"), figure="deep_profiles"),
        Claim("deep.top_layer_P10V50", "deep", "thickness of the dilute (nu < 0.75) top layer, P10V50 over the "
              "thickest of the other runs (>= 1: strongest for P10V50)", 1.0, 0.0,
              ("derived", "deep_top_layer_P10V50"), kind="at_least", figure="deep_profiles"),
        Claim("deep.velocity_exponential", "deep", "median r^2 of ln u linear in y (roughly exponential decay)",
              0.9, 0.0, ("derived", "deep_velocity_exponential"), kind="at_least", figure="deep_profiles"),
        Claim("deep.rho_saturates", "deep", "rho fluid at the top, solid below, saturating slightly below 1",
              None, 0.0, None, kind="qualitative", figure="deep_profiles"),
        Claim("deep.interface_widens", "deep", "interface width (rho 0.75 -> 0.25), P_e = 50 runs over P_e = 10 "
              "runs (>= 1: widens with P)", 1.0, 0.0, ("derived", "deep_interface_width_ratio"), kind="at_least",
              figure="deep_profiles"),
        Claim("deep.q_alpha", "deep", "exponent of q = (1 - rho)^alpha, sigma_yx profiles", paper.Q_EXP, 0.4,
              ("fit", "q_exponents", "alpha_deep"), figure="q_deep"),
        Claim("deep.q_y_alpha", "deep", "alpha of q_y for sigma_xx and sigma_yy profiles", paper.QY_EXP, 0.4,
              ("fit", "q_exponents", "alpha_y_deep"), figure="q_deep"),
        Claim("deep.q_y_beta", "deep", "beta of q_y for sigma_xx and sigma_yy profiles", paper.QY_BETA, 0.3,
              ("fit", "q_exponents", "beta_y_deep"), figure="q_deep"),
        Claim("deep.normal_isotropic", "deep", "median |sigma_xx/sigma_yy - 1| in the bed", 0.0, 0.1,
              ("derived", "deep_normal_anisotropy"), figure="deep_stress"),
        Claim("deep.mu_f", "deep", "mu_f at small local gamma_dot (deep profiles)", paper.MU_F, 3.0,
              ("fit", "viscosity", "mu_f_deep"), figure="deep_rates"),
        Claim("deep.full_viscosity_diverges", "deep", "mu/mu_f = sigma_yx/sigma^f_yx over the densest quarter of "
              "the bed (full viscosity diverges, mu_f finite: we ask >= 10)", 10.0, 0.0,
              ("fit", "viscosity", "full_over_fluid_dense"), kind="at_least", figure="deep_viscosity"),
        Claim("deep.bagnold", "deep", "exponent of the Reynolds stress vs gamma_dot (Bagnold: 2)", 2.0, 0.3,
              ("fit", "deep_stress", "bagnold_exponent"), figure="deep_rates"),
        Claim("deep.gnu_luding", "deep", "rms of ln(G/G_L) along the profiles", 0.0, 0.3,
              ("fit", "gnu", "rms_log_luding_deep"), figure="gnu_deep"),
    ]
    for run, D in paper.D_PAPER.items():
        c.append(Claim(f"deep.D_{run}", "deep", f"fitted diffusion constant D of [GL1], run {run}", D,
                       0.5 * D, ("continuum", run, "D_fit"), figure="continuum_profiles"))
    for run in paper.D_PAPER:
        c.append(Claim(f"deep.rho_rms_{run}", "deep", f"rms(rho_continuum - rho_MD), run {run}, at our D", 0.0,
                       0.1, ("continuum", run, "rho_rms_fit"), figure="continuum_profiles"))
    return c


#: every claim of SPEC.md section 8, in report order; ids are stable between versions
CLAIMS = tuple(_thin_claims() + _deep_claims())


def _finite(x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def verdict(kind, ours, unc, paper_value, tolerance):
    """'pass', 'fail' or 'not-run' by the rule in the module docstring."""
    return judge(kind, ours, unc, paper_value, tolerance)[0]


def judge(kind, ours, unc, paper_value, tolerance):
    """(status, reason): the verdict of the module docstring and a short why."""
    if kind not in KINDS:
        raise ValueError(f"claim kind {kind!r} is not one of {KINDS}")
    ours = _finite(ours)
    if kind == "qualitative":
        return "not-run", "qualitative in the paper: judged from the figure"
    if ours is None or _finite(paper_value) is None:
        return "not-run", "no value in this preset's files"
    s = math.inf if unc is not None and unc == math.inf else (_finite(unc) or 0.0)
    p, t = float(paper_value), float(tolerance)
    if kind == "equal":
        if 2.0 * s > t:
            return "fail", f"too uncertain: 2 se = {2 * s:.3g} exceeds the tolerance {t:g}"
        ok = abs(ours - p) <= t + 2.0 * s
        return ("pass", "within tolerance + 2 se") if ok else ("fail", f"|ours - paper| = {abs(ours - p):.3g}")
    if kind == "at_least":
        return ("pass", "bound holds beyond 2 se") if ours - 2.0 * s >= p else ("fail", f"not >= {p:g} by 2 se")
    return ("pass", "bound holds beyond 2 se") if ours + 2.0 * s <= p else ("fail", f"not <= {p:g} by 2 se")


def lookup(claim, fits, continuum, derived):
    """(value, uncertainty) for a claim from the loaded files, or None if absent.

    fits: fit key -> JSON dict; continuum: run -> Dataset; derived: name -> (value, unc).
    """
    from grainflow.plots.data import fit_constant

    src = claim.source
    if src is None:
        return None
    if src[0] == "fit":
        return fit_constant(fits, src[1], src[2])
    if src[0] == "continuum":
        ds = continuum.get(src[1])
        if ds is None or _finite(ds.attrs.get(src[2])) is None:
            return None
        unc = _finite(ds.attrs.get(src[2] + "_se"))
        if int(ds.attrs.get(src[2] + "_at_bound", 0) or 0):
            unc = math.inf  # a fit that ran into its bound has not determined the value
        return float(ds.attrs[src[2]]), unc
    if src[0] == "derived":
        got = derived.get(src[1])
        if got is None or _finite(got[0]) is None:
            return None
        return float(got[0]), _finite(got[1])
    raise ValueError(f"claim {claim.id}: source kind {src[0]!r} is not fit, continuum or derived")


def _protocol_text(base, source):
    text = (f"compacted {base['prep_time']:g}, N = {base['n_grains']:g}, L_x = {base['Lx']:g}, "
            f"P = {base['P']:g}; delta {base['delta_start']:g} -> {base['delta_max']:g} -> "
            f"{base['delta_min']:g} in steps of {base['delta_step']:g}, each settled "
            f"{base['settle_time']:g} then averaged {base['sample_time']:g}")
    if not source.startswith("thin_base"):
        text += " (the study's own scale, not the claims' run)"
    return text


def threshold_context(protocol_csv):
    """Protocol and seed spread of the threshold claims from the study's protocol knob.

    protocol_csv: ``results/{fid}/study/protocol.csv`` (its ``protocol.json`` beside
    it gives the base run).  Returns {claim id: {"protocol": text, "seed_sd": float,
    "seeds": int, "seed_mean": float}}; {} if the file is absent.
    """
    import json

    import pandas as pd

    from grainflow.study.common import sidecar_path

    path = Path(protocol_csv)
    side = Path(sidecar_path(str(path)))
    if not path.exists() or not side.exists():
        return {}
    notes = json.loads(side.read_text())["notes"]
    base = notes["base"]
    text = _protocol_text(base, notes.get("base_source", "study scale"))
    frame = pd.read_csv(path)
    runs = frame[frame["variant"].isin(["base", "seed"])]
    others = frame[~frame["variant"].isin(["base", "seed"]) & (frame["setting"] != "seed spread")]
    out = {}
    for obs, pattern in THRESHOLD_CLAIMS.items():
        vals = runs.loc[runs["observable"] == obs, "value"].astype(float)
        vals = vals[vals.map(math.isfinite)]
        sd = float(vals.std(ddof=1)) if len(vals) > 1 else math.nan
        variants = {str(r["setting"]): float(r["value"])
                    for _, r in others[others["observable"] == obs].iterrows()}
        out[pattern.format(P=f"{base['P']:g}")] = {
            "protocol": text, "seed_sd": sd, "seeds": int(len(vals)),
            "seed_mean": float(vals.mean()) if len(vals) else math.nan, "variants": variants}
    return out


def _seed_mean_text(ctx, paper_value):
    """How the mean over the protocol's seeds stands against the paper, and what the
    protocol variants gave (the study's evidence on why a threshold differs)."""
    n, mean, sd = ctx["seeds"], ctx["seed_mean"], ctx["seed_sd"]
    if n < 2 or not (math.isfinite(mean) and math.isfinite(sd)) or _finite(paper_value) is None:
        return ""
    se = sd / math.sqrt(n)
    diff = mean - float(paper_value)
    text = (f"mean over {n} seeds {mean:.4g} +- {se:.2g} is {diff:+.3g} from the paper"
            + (f" ({abs(diff) / se:.1f} se)" if se > 0 else ""))
    if ctx.get("variants"):
        text += "; protocol variants gave " + ", ".join(
            f"{k}: {v:.4g}" for k, v in ctx["variants"].items() if math.isfinite(v))
    return text


def _tolerance_text(claim):
    if claim.kind == "qualitative":
        return ""
    if claim.kind == "at_least":
        return f">= {claim.paper:g}"
    if claim.kind == "at_most":
        return f"<= {claim.paper:g}"
    return f"{claim.tolerance:g}"


def _spread_text(ctx):
    if not math.isfinite(ctx["seed_sd"]):
        return f"{ctx['seeds']} seed(s): no spread"
    return f"sd {ctx['seed_sd']:.3g} over {ctx['seeds']} seeds (mean {ctx['seed_mean']:.4g})"


def evaluate(fits, continuum, derived, claims=CLAIMS, context=None):
    """One row per claim: dict with COLUMNS plus ``reason``, ``kind``, ``figure``, ``source``.

    context: {claim id: {"protocol", "seed_sd", "seeds", "seed_mean"}} from
    :func:`threshold_context`; a claim in it gets the seed spread added to its
    uncertainty in quadrature.
    """
    context = context or {}
    rows = []
    for claim in claims:
        got = lookup(claim, fits, continuum, derived)
        ours, unc = got if got is not None else (None, None)
        ctx = context.get(claim.id)
        if ctx and ours is not None and math.isfinite(ctx["seed_sd"]):
            unc = math.hypot(_finite(unc) or 0.0, ctx["seed_sd"])
        status, reason = judge(claim.kind, ours, unc, claim.paper, claim.tolerance)
        note = derived.get(claim.source[1]) if claim.source and claim.source[0] == "derived" else None
        if ours is None and status == "not-run" and note is not None and len(note) > 2:
            reason = note[2]  # the data are there but give no value, and the metric says why
        seed_text = _seed_mean_text(ctx, claim.paper) if ctx and ours is not None else ""
        if seed_text:
            reason = f"{reason}; {seed_text}"
        rows.append({
            "id": claim.id, "section": claim.section, "quantity": claim.quantity,
            "paper": "" if claim.paper is None else claim.paper,
            "reproduced": "" if ours is None else ours,
            "uncertainty": "" if unc is None else unc,
            "tolerance": _tolerance_text(claim),
            "status": status, "reason": reason,
            "protocol": ctx["protocol"] if ctx else "",
            "seed_spread": _spread_text(ctx) if ctx else "",
            "kind": claim.kind, "figure": claim.figure,
            "source": "" if claim.source is None else ":".join(map(str, claim.source)),
        })
    return rows


def write_claims_csv(rows, path):
    """Write the claims table (COLUMNS) to ``path``, whole or not at all."""
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
            w.writeheader()
            for row in rows:
                w.writerow({k: (f"{row[k]:.6g}" if isinstance(row[k], float) else row[k]) for k in COLUMNS})
    return path
