"""The paper's claims (docs/physics.md section 8) as data, and their verdicts.

Each claim names where our number comes from: a constant of a fit JSON
(interfaces.md sections 4 and 4a), an attribute of a continuum file, or a
metric derived from the reduced files (:mod:`grainflow.report.derived`); the
paper's number comes from :mod:`grainflow.paper` (Table 1 from config/table1.tsv).

Verdict, with our value x, its standard error s (0 if unknown), the paper's
value p and the tolerance t (``VERDICTS``):
- kind "equal": ``disagree`` if |x - p| > t + 2 s; else ``agree`` if 2 s <= t;
  else ``inconclusive`` (too uncertain to tell p from a value a tolerance away:
  the ``why`` says how much more averaging would settle it, (2 s / t)^2 times
  the samples);
- kind "at_least" (the paper states x >= p): ``agree`` if x - 2 s >= p,
  ``disagree`` if x + 2 s < p (missed by more than 2 s), else ``inconclusive``;
  "at_most" the mirror image;
- ``not-run``: no finite x, a run not in this preset, an input marked not
  steady (``steady`` false in a reduced file, a fit file or a fit constant: its
  number is shown but never judged), or kind "qualitative" (the paper gives no
  number; judged from the figure).
A claim is never ``agree`` without a number behind it.  ``status`` keeps the
older two-way reading: agree -> pass, disagree and inconclusive -> fail.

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

from grainflow import paper
from grainflow.io.atomic import atomic_path
from grainflow.plots.data import finite_or_none as _finite
from grainflow.report.causes import cause_text
from grainflow.reduce.steady import is_not_steady
from grainflow.theory.order_parameter import SOLID_SIDE_RHO

COLUMNS = ("id", "section", "quantity", "paper", "reproduced", "uncertainty", "tolerance", "verdict", "why",
           "status", "protocol", "seed_spread", "kind", "figure")
VERDICTS = ("agree", "disagree", "inconclusive", "not-run")
#: the older pass/fail reading of each verdict (the ``status`` column)
STATUS_OF = {"agree": "pass", "disagree": "fail", "inconclusive": "fail", "not-run": "not-run"}
#: thresholds read off a ramp: observable of the study's protocol knob -> claim id pattern
THRESHOLD_CLAIMS = {"sigma_1": "thin.sigma_1_P{P}", "sigma_2": "thin.sigma_2_P{P}",
                    "gamma_dot_jump": "thin.gamma_dot_jump_P{P}", "rho_jump": "thin.rho_jump_P{P}"}
KINDS = ("equal", "at_least", "at_most", "qualitative")


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    id: stable identifier; section: "thin" or "deep"; quantity: what is compared
    (with units); paper: the paper's value (None for qualitative claims);
    tolerance: allowed |ours - paper| before the uncertainty is added (> 0 for
    kind "equal"); source: ("fit", file key, constant key) | ("continuum", run,
    attr) | ("derived", metric name) | None; kind: one of KINDS; figure: where
    it is shown; absent: why this preset has no number for it ("" if it may).
    """

    id: str
    section: str
    quantity: str
    paper: object
    tolerance: float
    source: tuple
    kind: str = "equal"
    figure: str = ""
    absent: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"claim {self.id}: kind = {self.kind!r}; allowed: {', '.join(KINDS)}")
        if self.kind == "equal" and not self.tolerance > 0:
            raise ValueError(f"claim {self.id}: tolerance = {self.tolerance!r}; an 'equal' claim needs one > 0")
        if (self.paper is None) != (self.kind == "qualitative"):
            raise ValueError(f"claim {self.id}: paper = {self.paper!r}; only a qualitative claim has none")


def _fmt_p(P):
    """A pressure as in the file names and fit keys (40, 22.5)."""
    P = float(P)
    return f"{int(P)}" if P.is_integer() else f"{P:g}"


def _thin_claims(pressures, relax_pressure):
    P0 = _fmt_p(paper.THRESHOLD_P)
    ran = {float(P) for P in pressures}
    no_P0 = "" if paper.THRESHOLD_P in ran else (
        f"P = {P0} (where the paper states it) is not in thin.pressures = {', '.join(map(_fmt_p, pressures))}")
    c = [
        Claim(f"thin.sigma_1_P{P0}", "thin", f"flow starts at |sigma_yx| (P = {P0}) [mg/d]", paper.SIGMA_1, 1.0,
              ("fit", "thresholds", f"sigma_1_P{P0}"), figure="hysteresis", absent=no_P0),
        Claim(f"thin.sigma_2_P{P0}", "thin", f"flow stops at |sigma_yx| (P = {P0}) [mg/d]", paper.SIGMA_2, 1.0,
              ("fit", "thresholds", f"sigma_2_P{P0}"), figure="hysteresis", absent=no_P0),
        Claim(f"thin.gamma_dot_jump_P{P0}", "thin", f"gamma_dot just above yield (P = {P0}) [sqrt(g/d)]",
              paper.GAMMA_DOT_JUMP, 0.15, ("fit", "thresholds", f"gamma_dot_jump_P{P0}"), figure="hysteresis",
              absent=no_P0),
        Claim(f"thin.rho_jump_P{P0}", "thin", f"rho just above yield (P = {P0})", paper.RHO_JUMP, 0.10,
              ("fit", "thresholds", f"rho_jump_P{P0}"), figure="hysteresis", absent=no_P0),
        Claim("thin.rho_star", "thin", "rho_* of F(rho, delta) = 0 (collapse over P)", paper.RHO_STAR, 0.05,
              ("fit", "order_parameter", "rho_star"), figure="rho_vs_delta"),
        Claim("thin.A", "thin", "A of F(rho, delta) = 0", paper.A, 5.0,
              ("fit", "order_parameter", "A"), figure="rho_vs_delta"),
        Claim("thin.delta_star", "thin", "delta_* of F(rho, delta) = 0", paper.DELTA_STAR, 0.03,
              ("fit", "order_parameter", "delta_star"), figure="rho_vs_delta"),
        Claim("thin.nu_constant", "thin", "relative spread std(nu)/mean(nu) for rho > 0.1 (ramp down)", 0.0, 0.03,
              ("derived", "thin_nu_spread"), figure="nu_T_vs_rho"),
        Claim("thin.T_over_P_collapse", "thin", "rms spread of ln(T/P) between pressures at equal rho", 0.0, 0.3,
              ("derived", "thin_T_over_P_spread"), figure="nu_T_vs_rho"),
        Claim("thin.relaxation_ratio", "thin",
              f"t_1/2 toward flow / t_1/2 back to jammed at P = {_fmt_p(relax_pressure)} (> 1: jamming faster)",
              1.0, 0.0, ("derived", "relaxation_ratio"), kind="at_least", figure="relaxation"),
        Claim("thin.q_alpha", "thin", "exponent of q = (1 - rho)^alpha, sigma_yx", paper.Q_EXPONENT, 0.3,
              ("fit", "q_exponents", "alpha_thin"), figure="q_thin"),
        Claim("thin.q_alpha_xy", "thin", "exponent of q, sigma_xy", paper.Q_EXPONENT, 0.3,
              ("fit", "q_exponents", "alpha_xy_thin"), figure="q_thin"),
        Claim("thin.q_x_alpha", "thin", "exponent of q_x = (1 - rho)^alpha", paper.QX_EXPONENT, 0.3,
              ("fit", "q_exponents", "alpha_x_thin"), figure="q_thin"),
        Claim("thin.q_y_alpha", "thin", "exponent alpha of q_y = (1 - rho^beta)^alpha", paper.QY_EXPONENT, 0.3,
              ("fit", "q_exponents", "alpha_y_thin"), figure="q_thin"),
        Claim("thin.q_y_beta", "thin", "beta of q_y = (1 - rho^beta)^alpha", paper.QY_BETA, 0.2,
              ("fit", "q_exponents", "beta_y_thin"), figure="q_thin"),
        Claim("thin.fluid_normal_equal", "thin", "median |sigma^f_xx/sigma^f_yy - 1| (flowing steps)", 0.0, 0.1,
              ("derived", "thin_fluid_normal_anisotropy"), figure="diagonal_stress"),
    ]
    for P in pressures:
        c.append(Claim(f"thin.mu_f_P{_fmt_p(P)}", "thin",
                       f"mu_f = -sigma^f_yx/gamma_dot at small gamma_dot (P = {_fmt_p(P)})",
                       paper.MU_F, 2.0, ("fit", "viscosity", f"mu_f_P{_fmt_p(P)}"), figure="viscosity_thin"))
    c += [
        Claim("thin.full_stress_finite", "thin", "|sigma_yx|/P at the slowest flowing step (finite as gamma_dot -> 0)",
              paper.FULL_STRESS_AT_STOP, 0.05, ("derived", "thin_full_stress_at_stop"), figure="viscosity_thin"),
        Claim("thin.gnu_cs", "thin", f"rms of ln(G/G_CS) for nu < {paper.NU_CS_MAX:g}", 0.0, 0.2,
              ("fit", "gnu", "rms_log_cs_thin"), figure="gnu_thin"),
        Claim("thin.gnu_fv", "thin", "rms of ln(G/G_FV) at high nu (free volume)", 0.0, 0.3,
              ("fit", "gnu", "rms_log_fv_thin"), figure="gnu_thin"),
        Claim("thin.gnu_luding", "thin", "rms of ln(G/G_L) (Luding) over all nu", 0.0, 0.3,
              ("fit", "gnu", "rms_log_luding_thin"), figure="gnu_thin"),
        Claim("thin.kinetic_collapse", "thin", "slope of -sigma^f_yx/mu_kin vs gamma_dot", 1.0, 0.2,
              ("fit", "viscosity", "kinetic_collapse_slope"), figure="viscosity_thin"),
        Claim("thin.savage", "thin", f"exponent of T^1/2 vs gamma_dot (Savage: {paper.SAVAGE_EXPONENT:g})",
              paper.SAVAGE_EXPONENT, 0.2, ("fit", "temperature", "savage_exponent"), figure="temperature"),
    ]
    return c


def _deep_claims(table1, runs):
    def absent(*needed):
        missing = [r for r in needed if runs is not None and r not in runs]
        return f"run {', '.join(missing)} is not in this preset's deep runs" if missing else ""

    c = [Claim(f"deep.sigma_yx_{run}", "deep", f"-sigma_yx of run {run} (Table 1) [mg/d]", value,
               round(0.15 * value, 3), ("fit", "deep_stress", f"sigma_yx_{run}"), figure="deep_stress",
               absent=absent(run))
         for run, value in table1.items()]
    c += [
        Claim("deep.nu_bulk", "deep", "median nu in the lower half of the bed (near random close packing)",
              paper.NU_C, 0.03, ("derived", "deep_nu_bulk"), figure="deep_profiles"),
        Claim("deep.top_layer_P10V50", "deep", "thickness of the dilute (nu < 0.75) top layer, P10V50 over the "
              "thickest of the other runs (>= 1: strongest for P10V50)", 1.0, 0.0,
              ("derived", "deep_top_layer_P10V50"), kind="at_least", figure="deep_profiles",
              absent=absent("P10V50")),
        Claim("deep.velocity_exponential", "deep", "median r^2 of ln u linear in y (roughly exponential decay)",
              0.9, 0.0, ("derived", "deep_velocity_exponential"), kind="at_least", figure="deep_profiles"),
        Claim("deep.rho_saturates", "deep", "rho_inf, the MD order parameter's plateau at depth, mean over runs "
              "(saturates slightly below 1: we ask < 1 by 2 se)", 1.0, 0.0, ("derived", "deep_rho_plateau"),
              kind="at_most", figure="continuum_profiles"),
        Claim("deep.interface_widens", "deep", "interface width (rho 0.75 -> 0.25), P_e = 50 runs over P_e = 10 "
              "runs (>= 1: widens with P)", 1.0, 0.0, ("derived", "deep_interface_width_ratio"), kind="at_least",
              figure="deep_profiles"),
        Claim("deep.q_alpha", "deep", "exponent of q = (1 - rho)^alpha, sigma_yx profiles", paper.Q_EXPONENT, 0.4,
              ("fit", "q_exponents", "alpha_deep"), figure="q_deep"),
        Claim("deep.q_y_alpha", "deep", "alpha of q_y for sigma_xx and sigma_yy profiles", paper.QY_EXPONENT, 0.4,
              ("fit", "q_exponents", "alpha_y_deep"), figure="q_deep"),
        Claim("deep.q_y_beta", "deep", "beta of q_y for sigma_xx and sigma_yy profiles", paper.QY_BETA, 0.3,
              ("fit", "q_exponents", "beta_y_deep"), figure="q_deep"),
        Claim("deep.normal_isotropic", "deep", "median |sigma_xx/sigma_yy - 1| in the sheared zone (bulk bins "
              "with rho < 0.75)", 0.0, 0.1,
              ("derived", "deep_normal_anisotropy"), figure="deep_stress"),
        Claim("deep.mu_f", "deep", "mu_f at small local gamma_dot (deep profiles)", paper.MU_F, 3.0,
              ("fit", "viscosity", "mu_f_deep"), figure="deep_rates"),
        Claim("deep.full_viscosity_diverges", "deep", "median mu/mu_f = sigma_yx/sigma^f_yx over the flowing bed "
              f"bins on the solid side of the interface (rho >= {SOLID_SIDE_RHO:g}, gamma_dot and sigma^f_yx > 2 se; "
              "the full viscosity diverges as rho -> 1, mu_f stays finite: we ask >= 10)",
              10.0, 0.0,
              ("fit", "viscosity", "full_over_fluid_near_solid"), kind="at_least", figure="deep_viscosity"),
        Claim("deep.bagnold", "deep", f"exponent of the Reynolds stress vs gamma_dot (Bagnold: "
              f"{paper.BAGNOLD_EXPONENT:g})", paper.BAGNOLD_EXPONENT, 0.3,
              ("fit", "deep_stress", "bagnold_exponent"), figure="deep_rates"),
        Claim("deep.gnu_luding", "deep", "rms of ln(G/G_L) along the profiles", 0.0, 0.3,
              ("fit", "gnu", "rms_log_luding_deep"), figure="gnu_deep"),
    ]
    for run, D in paper.D_FIT.items():
        c.append(Claim(f"deep.D_{run}", "deep", f"fitted diffusion constant D of [GL1], run {run}", D,
                       0.5 * D, ("continuum", run, "D_fit"), figure="continuum_profiles", absent=absent(run)))
    for run in paper.D_FIT:
        c.append(Claim(f"deep.rho_rms_{run}", "deep", f"rms(rho_continuum - rho_MD), run {run}, at our D", 0.0,
                       0.1, ("continuum", run, "rho_rms_fit"), figure="continuum_profiles", absent=absent(run)))
    return c


def build_claims(pressures=None, relax_pressure=None, table1=None, runs=None):
    """Every claim of docs/physics.md section 8 for one study, in report order.

    pressures: the thin pressures run (config ``thin.pressures``; default the
    paper's mu_f pressures); relax_pressure: the relaxation experiment's
    (``thin.relax_pressure``; default the paper's); table1: run id -> Table 1's
    -sigma_yx (default: read from this checkout's config/table1.tsv); runs: the
    deep runs of the preset (None: any), so a claim of another run says why it has
    no number.  Ids are stable between versions.
    """
    pressures = [float(P) for P in (paper.MU_F_PRESSURES if pressures is None else pressures)]
    relax_pressure = paper.RELAX_P if relax_pressure is None else float(relax_pressure)
    table1 = paper.table1_sigma_yx() if table1 is None else {str(k): float(v) for k, v in table1.items()}
    runs = None if runs is None else [str(r) for r in runs]
    return tuple(_thin_claims(pressures, relax_pressure) + _deep_claims(table1, runs))


def _more_averaging(two_se, target):
    """How much more averaging would bring 2 se down to ``target`` (se ~ 1/sqrt(samples))."""
    if not target > 0:
        return "no finite averaging settles it"
    return f"needs ~{math.ceil((two_se / target) ** 2):d}x the averaging"


def judge(kind, ours, unc, paper_value, tolerance):
    """(verdict, why): one of VERDICTS by the rule in the module docstring and one sentence why.

    ours, unc: our value and its standard error (None or non-finite: no value;
    unc None: unknown, taken as 0; unc inf: undetermined, e.g. a fit at its bound).
    """
    if kind not in KINDS:
        raise ValueError(f"claim kind {kind!r} is not one of {KINDS}")
    if kind == "qualitative":
        return "not-run", "qualitative in the paper: judged from the figure"
    ours = _finite(ours)
    if ours is None or _finite(paper_value) is None:
        return "not-run", "no value in this preset's files"
    p, t = float(paper_value), float(tolerance)
    if unc is not None and _finite(unc) is None and float(unc) == math.inf:
        return "inconclusive", "the value is undetermined (its fit ran into a bound of its search)"
    s = _finite(unc) or 0.0
    two_se = f"{2 * s:.3g}" if unc is not None else "0 (no uncertainty estimate)"
    dist = abs(ours - p)
    if kind == "equal":
        if dist > t + 2.0 * s:
            return "disagree", f"|ours - paper| = {dist:.3g} > tol {t:g} + 2 se {two_se}"
        if 2.0 * s <= t:
            return "agree", f"|ours - paper| = {dist:.3g} <= tol {t:g} + 2 se {two_se}"
        return "inconclusive", f"2 se = {2 * s:.3g} > tol {t:g}: {_more_averaging(2 * s, t)}"
    side, sign = (">=", 1.0) if kind == "at_least" else ("<=", -1.0)
    margin = sign * (ours - p)  # > 0: on the paper's side of the bound
    if margin - 2.0 * s >= 0:
        return "agree", f"ours {ours:.4g} {side} {p:g} by {margin:.3g}, at least 2 se {two_se}"
    if margin + 2.0 * s < 0:
        return "disagree", f"ours {ours:.4g} misses {side} {p:g} by {-margin:.3g} > 2 se {two_se}"
    how = _more_averaging(2 * s, abs(margin)) if margin != 0 else "it sits on the bound"
    return "inconclusive", f"ours {ours:.4g} is within 2 se {two_se} of the bound {side} {p:g}: {how}"


def verdict(kind, ours, unc, paper_value, tolerance):
    """One of VERDICTS by the rule in the module docstring."""
    return judge(kind, ours, unc, paper_value, tolerance)[0]


@dataclass(frozen=True)
class Found:
    """Our number behind a claim: value, standard error (None: unknown) and, when an input is
    marked not steady, which (``unsteady``: "" when all are steady)."""

    value: float
    unc: object = None
    unsteady: str = ""
    note: str = ""


def undetermined_text(ds, name):
    """Why a continuum fit gave no value (its ``{name}_status``), or "" when it says nothing."""
    status = str(ds.attrs.get(f"{name}_status", ""))
    if not status or status == "determined":
        return ""
    cliff = _finite(ds.attrs.get("D_cliff"))
    where = f"; the fluid layer vanishes above D = {cliff:.3g}" if cliff is not None else ""
    return f"undetermined: the best D of the scan is {status}{where}, so D is no value"


def steady_only_text(left_out):
    """The clause a claim over several runs carries when runs that are not steady were left
    out (``left_out``: their names, comma-separated)."""
    return f"over the steady runs only ({left_out} left out: not steady)"


def _deep_left_out(claim, fit):
    """Comma-separated runs a pooled fit left out as not steady, when ``claim`` is a deep
    claim of that fit (its thin claims do not depend on them); "" otherwise."""
    return ", ".join(fit.get("deep_not_steady") or []) if claim.section == "deep" else ""


def _replica_text(entry):
    """How a fit constant's error was had from independent ramps ("" when it was not)."""
    if not isinstance(entry, dict) or _finite(entry.get("replica_stderr")) is None:
        return ""
    values = ", ".join(f"{v:.3g}" for v in entry.get("replica_values", []))
    return (f"se from the spread over {entry.get('replicas')} independent ramps fitted alone ({values}; "
            f"Student-widened), not from the per-step errors: its averaging is the number of ramps "
            f"(preset thin.seeds per pressure)")


def lookup(claim, fits, continuum, derived):
    """Our number (a :class:`Found`) for a claim from the loaded files, or None if absent.

    fits: fit key -> JSON dict; continuum: run -> Dataset; derived: name ->
    :class:`grainflow.report.derived.Metric` or a tuple (value, se[, why]).
    """
    from grainflow.plots.data import fit_constant

    src = claim.source
    if src is None:
        return None
    if src[0] == "fit":
        got = fit_constant(fits, src[1], src[2])
        if got is None:
            return None
        fit = fits[src[1]]
        entry = fit.get("constants", {}).get(src[2])
        flags = [fit.get("steady"), entry.get("steady") if isinstance(entry, dict) else None]
        unsteady = f"fit {src[1]}" if any(is_not_steady(f) for f in flags) else ""
        note = entry.get("note", "") if isinstance(entry, dict) else ""
        if unsteady and note:
            unsteady, note = f"{unsteady} ({note})", ""
        replicas = _replica_text(entry)
        if replicas:
            note = "; ".join(t for t in (replicas, note) if t)
        left_out = _deep_left_out(claim, fit)
        if left_out:
            note = "; ".join(t for t in (note, steady_only_text(left_out)) if t)
        return Found(got[0], got[1], unsteady, note)
    if src[0] == "continuum":
        ds = continuum.get(src[1])
        if ds is None or _finite(ds.attrs.get(src[2])) is None:
            return None
        unc = _finite(ds.attrs.get(src[2] + "_se"))
        sys_ = _finite(ds.attrs.get(src[2] + "_sys"))
        if unc is not None and sys_ is not None:
            unc = math.hypot(unc, sys_)  # the spread over the fit's objectives counts too
        if int(ds.attrs.get(src[2] + "_at_bound", 0) or 0):
            unc = math.inf  # a fit that ran into its bound has not determined the value
        unsteady = f"continuum {src[1]}" if is_not_steady(ds.attrs.get("steady")) else ""
        return Found(float(ds.attrs[src[2]]), unc, unsteady)
    if src[0] == "derived":
        got = derived.get(src[1])
        if got is None or _finite(got[0]) is None:
            return None
        return Found(float(got[0]), _finite(got[1]), getattr(got, "unsteady", ""))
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
    "seeds": int, "seed_mean": float, "variants": {setting: value}, "claims_protocol": bool
    (the seeds ran the claims' own ramp protocol, not the study's scale)}}; {} if the file
    is absent.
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
    source = notes.get("base_source", "study scale")
    text = _protocol_text(base, source)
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
            "seed_mean": float(vals.mean()) if len(vals) else math.nan, "variants": variants,
            "claims_protocol": bool(notes.get("claims_protocol", False))}
    return out


def _seed_stats(ctx):
    """(n, mean, sd, se = sd / sqrt(n)) over the protocol knob's seeds, or None when
    fewer than two seeds give finite values."""
    n, mean, sd = ctx["seeds"], ctx["seed_mean"], ctx["seed_sd"]
    if n < 2 or not (math.isfinite(mean) and math.isfinite(sd)):
        return None
    return n, mean, sd, sd / math.sqrt(n)


def seed_ensemble(ctx):
    """(mean, standard error) over the seeds of the claims' own ramp protocol, or None.

    A threshold is a property of the protocol, and one ramp is one realisation of
    it (the seeds of the paper preset's P = 40 ramp spread sigma_1 by 1.7, more than
    its tolerance), so where the protocol knob ran at least two seeds of the claims'
    protocol the claim is their mean, with the standard error sd / sqrt(n).
    """
    stats = _seed_stats(ctx) if ctx and ctx.get("claims_protocol") else None
    return None if stats is None else (stats[1], stats[3])


def _seed_mean_text(ctx, paper_value, single=None):
    """How the mean over the protocol's seeds stands against the paper, what the
    claims' own ramp gave (``single``: its (value, error) when the claim is the seed
    mean) and what the protocol variants gave (the study's evidence on why a
    threshold differs)."""
    stats = _seed_stats(ctx)
    if stats is None or _finite(paper_value) is None:
        return ""
    n, mean, sd, se = stats
    if single is not None:
        text = f"the mean over {n} seeds of the claims' ramp protocol (study protocol knob, sd {sd:.3g})"
        value, err = (_finite(x) for x in single)
        if value is not None:
            text += f"; the ramp in the figures gave {value:.4g}" + (f" +- {err:.2g}" if err is not None else "")
    else:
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


def evaluate(fits, continuum, derived, claims=None, context=None, notes=None, causes=None):
    """One row per claim: dict with COLUMNS plus ``kind``, ``figure``, ``source``.

    claims: from :func:`build_claims` (default: ``build_claims()``, the paper's
    pressures and this checkout's Table 1); context: {claim id: {"protocol",
    "seed_sd", "seeds", "seed_mean", "variants", "claims_protocol"}} from
    :func:`threshold_context`: a claim in it is the mean over the seeds of its own
    protocol (:func:`seed_ensemble`), or where the seeds ran another protocol gets their
    spread added to its uncertainty in quadrature; notes:
    {claim id: sentence} appended to that claim's ``why`` (the deep sensitivity set's
    spread, :func:`grainflow.report.sensitivity.claim_notes`); causes: {claim id: {category,
    evidence}} (:func:`grainflow.report.causes.load_causes`), whose cause a disagreeing
    claim's ``why`` names.
    """
    notes = notes or {}
    claims = build_claims() if claims is None else claims
    context = context or {}
    rows = []
    for claim in claims:
        got = lookup(claim, fits, continuum, derived)
        ours, unc = (got.value, got.unc) if got is not None else (None, None)
        ctx = context.get(claim.id)
        ensemble, single = seed_ensemble(ctx), None
        if ensemble is not None:
            single, (ours, unc) = (ours, unc), ensemble
            got = got if got is not None else Found(ours, unc)
        elif ctx and ours is not None and math.isfinite(ctx["seed_sd"]):
            unc = math.hypot(_finite(unc) or 0.0, ctx["seed_sd"])
        verdict_, why = judge(claim.kind, ours, unc, claim.paper, claim.tolerance)
        note = derived.get(claim.source[1]) if claim.source and claim.source[0] == "derived" else None
        if claim.absent and ours is None:
            why = claim.absent
        elif ours is None and verdict_ == "not-run" and note is not None and len(note) > 2 and note[2]:
            why = note[2]  # the data are there but give no value, and the metric says why
        elif ours is None and claim.source and claim.source[0] == "continuum" and claim.source[1] in continuum:
            why = undetermined_text(continuum[claim.source[1]], claim.source[2]) or why
        elif ours is None and claim.source and claim.source[0] == "fit" and claim.source[1] in fits:
            reason = (fits[claim.source[1]].get("skipped") or {}).get(claim.source[2])
            left_out = _deep_left_out(claim, fits[claim.source[1]])
            if left_out:
                reason = (f"{reason}, {steady_only_text(left_out)}" if reason
                          else f"no steady run gives it ({left_out} not steady)")
            why = f"the data give no value: {reason}" if reason else why
        elif got is not None and got.unsteady:
            verdict_, why = "not-run", f"not steady: {got.unsteady} is marked steady = false; its number is not judged"
        if verdict_ == "inconclusive" and claim.source and claim.source[0] == "continuum" \
                and claim.source[1] in continuum:
            attrs = continuum[claim.source[1]].attrs
            se_, sys_ = _finite(attrs.get(claim.source[2] + "_se")), _finite(attrs.get(claim.source[2] + "_sys"))
            if se_ is not None and sys_ is not None and sys_ > se_:
                why = (f"2 x the error {2 * unc:.3g} > tol {claim.tolerance:g}, dominated by the spread over the "
                       f"fit's objectives ({sys_:.3g} against {se_:.2g} statistical): rho and u want different D, "
                       "so more averaging will not settle it")
        if ours is not None and note is not None and getattr(note, "left_out", ""):
            why = f"{why}; {steady_only_text(note.left_out)}"
        seed_text = _seed_mean_text(ctx, claim.paper, single) if ctx and ours is not None else ""
        if seed_text:
            why = f"{why}; {seed_text}"
        if got is not None and got.note and verdict_ != "not-run":
            why = f"{why}; {got.note}"
        if claim.id in notes:
            why = f"{why}; {notes[claim.id]}"
        cause = cause_text(claim.id, verdict_, causes or {})
        if cause:
            why = f"{why}; {cause}"
        rows.append({
            "id": claim.id, "section": claim.section, "quantity": claim.quantity,
            "paper": "" if claim.paper is None else claim.paper,
            "reproduced": "" if ours is None else ours,
            "uncertainty": "" if unc is None else unc,
            "tolerance": _tolerance_text(claim),
            "verdict": verdict_, "why": why, "status": STATUS_OF[verdict_],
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
