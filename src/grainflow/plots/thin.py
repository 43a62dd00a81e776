"""Figures of the thin Couette layer (paper Sec. V): one function per figure.

Each takes a :class:`~grainflow.plots.data.FigureInputs` and returns a
:class:`~grainflow.plots.style.FigureResult`.  Reduced thin ramps have dim
``step`` with coords ``direction`` ("up"/"down") and ``applied_delta``; with the
top plate moving in +x, sigma_yx < 0, so shear stresses are drawn as -sigma.
"""

import math

import numpy as np
from matplotlib.ticker import NullFormatter

from grainflow import paper as published
from grainflow.fit.ramps import ends_flowing, flowing_steps, ramp_directions, relaxation_times
from grainflow.io.jsonarg import json_attr
from grainflow.plots import paper
from grainflow.plots.data import fit_constant, var
from grainflow.plots.style import (
    LABEL, OURS_STYLE, PAPER_STYLE, FigureResult, colors, errorbar, legend_below, mark_outside, new_figure,
    no_data, robust_range,
)

G_LINEAR_MAX = 150.0  #: top of the linear G(nu) panel; larger G show on the semi-log panel
THIN_E = published.E_THIN  #: restitution of the thin-layer material, if a file does not say


def restitution(ds, default=THIN_E):
    """The restitution coefficient recorded in a file's ``material`` attribute, else ``default``."""
    mat = json_attr(ds.attrs, "material")
    if mat is not None and mat.get("e") is not None:
        return float(mat["e"])
    if "e" in ds.attrs:
        return float(ds.attrs["e"])
    return default


def ratio(num, num_se, den, den_se):
    """num/den with a first-order standard error (the two treated as independent)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = num / den
        rel = np.zeros_like(r)
        if num_se is not None:
            rel = rel + (num_se / num) ** 2
        if den_se is not None:
            rel = rel + (den_se / den) ** 2
        return r, np.abs(r) * np.sqrt(rel)


def threshold(fits, name, P):
    """(value, se) of threshold ``name`` (sigma_1, sigma_2, gamma_dot_jump, rho_jump) at P, or None."""
    for key in (f"{name}_P{P}", f"{name}[{P}]", f"{name}_{P}"):
        got = fit_constant(fits, "thresholds", key)
        if got is not None:
            return got
    return None


def _pick_pressure(inp, wanted, result):
    """The ramp at pressure ``wanted``, or the nearest one with a note; None if there is none."""
    if not inp.thin:
        return None, None
    if wanted in inp.thin:
        return wanted, inp.thin[wanted]
    P = min(inp.thin, key=lambda p: abs(p - wanted))
    result.notes.append(f"P = {wanted:g} was not run in this preset; showing P = {P:g} instead.")
    return P, inp.thin[P]


def _missing_note(inp, result):
    missing = inp.missing_pressures()
    if missing:
        result.notes.append("Pressures not available: " + ", ".join(f"P = {p}" for p in missing) + ".")


def plot_hysteresis(inp):
    """gamma_dot and rho vs the applied shear stress F/L_x at the paper's P = 40 (else the
    nearest pressure run), up and down branches."""
    fig, (ax_g, ax_r) = new_figure(2)
    res = FigureResult(fig)
    P, ds = _pick_pressure(inp, published.THRESHOLD_P, res)
    if ds is None:
        for ax in (ax_g, ax_r):
            no_data(ax, "no reduced thin ramp available")
        res.notes.append("No thin ramp was reduced.")
        return res
    up, down = ramp_directions(ds)
    sigma = np.asarray(ds["applied_delta"].values, dtype=float) * P
    g, g_se = var(ds, "gamma_dot")
    r, r_se = var(ds, "rho")
    for mask, name, mfc in ((up, "ramp up", None), (down, "ramp down", "none")):
        idx = np.nonzero(mask)[0]  # time order: the ramp is monotonic within a branch
        kw = {"mfc": mfc} if mfc else {}
        errorbar(ax_g, sigma[idx], g[idx], g_se[idx] if g_se is not None else None, fmt="o-", label=name, **kw)
        errorbar(ax_r, sigma[idx], r[idx], r_se[idx] if r_se is not None else None, fmt="o-", label=name, **kw)
    for ax in (ax_g, ax_r):
        if P == published.THRESHOLD_P:  # the paper states its thresholds at this pressure only
            ax.axvline(published.SIGMA_1, **{**PAPER_STYLE, "ls": ":"}, label=rf"paper $\sigma_1 = {published.SIGMA_1:g}$")
            ax.axvline(published.SIGMA_2, **{**PAPER_STYLE, "ls": (0, (1, 3))},
                       label=rf"paper $\sigma_2 = {published.SIGMA_2:g}$")
        for name, ls in (("sigma_1", "-."), ("sigma_2", "--")):
            got = threshold(inp.fits, name, P)
            if got is not None:
                res.facts[f"{name}_P{P}"] = got[0]
                ax.axvline(got[0], color="tab:red", ls=ls, lw=1,
                           label=rf"ours $\sigma_{name[-1]} = {got[0]:.2f}$")
        ax.set_xlabel(r"$F/L_x = -\sigma_{yx}$ [$mg/d$]")
    ax_g.set_ylabel(LABEL["gamma_dot"])
    ax_r.set_ylabel(LABEL["rho"])
    ax_r.set_ylim(-0.03, 1.03)
    lim = robust_range(g, lo=0.0)
    if lim is not None:
        ax_g.set_ylim(min(lim[0], -0.02 * lim[1]), lim[1])
        mark_outside(ax_g, sigma, g)
    legend_below(ax_g, ncol=3)
    fig.suptitle(f"Thin layer, P = {P}: hysteresis of the fluidization transition", fontsize=10)
    res.facts["P"] = P
    res.facts["max_gamma_dot"] = float(np.nanmax(g)) if np.any(np.isfinite(g)) else None
    return res


def plot_rho_vs_delta(inp):
    """rho vs delta = sigma/P for every pressure, with the F(rho, delta) = 0 branches."""
    fig, (ax,) = new_figure(1, width=5.0)
    res = FigureResult(fig)
    _missing_note(inp, res)
    if not inp.thin:
        no_data(ax, "no reduced thin ramp available")
        return res
    for (P, ds), c in zip(inp.thin.items(), colors(len(inp.thin))):
        up, down = ramp_directions(ds)
        delta = np.asarray(ds["applied_delta"].values, dtype=float)
        r, r_se = var(ds, "rho")
        for mask, mfc, lab in ((up, c, f"P = {P} up"), (down, "none", f"P = {P} down")):
            errorbar(ax, delta[mask], r[mask], r_se[mask] if r_se is not None else None, color=c, mfc=mfc,
                     label=lab)
    consts = [fit_constant(inp.fits, "order_parameter", k) for k in ("rho_star", "A", "delta_star")]
    d_hi = max(0.6, ax.get_xlim()[1], (consts[2][0] + 0.2) if consts[2] is not None else 0.0)
    dgrid = np.linspace(published.DELTA_STAR, d_hi, 300)
    stable, unstable = paper.rho_branches(dgrid)
    ax.plot(dgrid, _physical(stable), **PAPER_STYLE, label=r"paper: $\rho_*=0.6, A=25, \delta_*=0.26$")
    ax.plot(dgrid, _physical(unstable), color="k", ls=":", lw=1, label="paper: unstable branch")
    if all(c is not None for c in consts):
        rs, A, ds_ = (c[0] for c in consts)
        res.facts.update(rho_star=rs, A=A, delta_star=ds_)
        dg = np.linspace(ds_, dgrid[-1], 300)
        st, un = paper.rho_branches(dg, rs, A, ds_)
        ax.plot(dg, _physical(st), **OURS_STYLE, label=rf"ours: $\rho_*={rs:.2f}, A={A:.1f}, \delta_*={ds_:.3f}$")
        ax.plot(dg, _physical(un), color="tab:red", ls=":", lw=1, label="ours: unstable branch")
    else:
        res.notes.append("No order-parameter fit available: only the paper's curve is drawn.")
    ax.set_xlabel(LABEL["delta"])
    ax.set_ylabel(LABEL["rho"])
    ax.set_ylim(-0.03, 1.03)  # rho is a fraction of solid contacts: [0, 1]
    for (P, ds), c in zip(inp.thin.items(), colors(len(inp.thin))):
        mark_outside(ax, ds["applied_delta"].values, var(ds, "rho")[0], color=c)
    legend_below(ax, ncol=3, fontsize=6.5)
    return res


def _physical(rho):
    """A branch of F(rho, delta) = 0 inside the physical range [0, 1] of rho (NaN outside)."""
    rho = np.asarray(rho, dtype=float)
    return np.where((rho >= 0.0) & (rho <= 1.0), rho, np.nan)


def plot_nu_T_vs_rho(inp):
    """nu and T/P vs rho on the ramp down (flowing steps), every pressure."""
    fig, (ax_n, ax_t) = new_figure(2)
    res = FigureResult(fig)
    _missing_note(inp, res)
    if not inp.thin:
        for ax in (ax_n, ax_t):
            no_data(ax, "no reduced thin ramp available")
        return res
    spreads = []
    for (P, ds), c in zip(inp.thin.items(), colors(len(inp.thin))):
        _, down = ramp_directions(ds)
        m = down & flowing_steps(ds)
        r, r_se = var(ds, "rho")
        n, n_se = var(ds, "nu")
        T, T_se = var(ds, "T")
        errorbar(ax_n, r[m], n[m], n_se[m] if n_se is not None else None, xerr=r_se[m] if r_se is not None else None,
                 color=c, label=f"P = {P}")
        errorbar(ax_t, r[m], T[m] / P, T_se[m] / P if T_se is not None else None, color=c, label=f"P = {P}")
        sel = m & (r > 0.1)
        if np.count_nonzero(sel) > 1:
            spreads.append(float(np.nanstd(n[sel]) / np.nanmean(n[sel])))
    if spreads:
        res.facts["nu_relative_spread_rho_gt_0.1"] = max(spreads)
    ax_n.set_xlabel(LABEL["rho"])
    ax_n.set_ylabel(LABEL["nu"])
    ax_t.set_xlabel(LABEL["rho"])
    ax_t.set_ylabel(LABEL["T_over_P"])
    ax_t.set_yscale("log")
    ax_n.legend(fontsize=7)
    return res


def plot_relaxation(inp):
    """rho(t) after the two kicks at the relaxation pressure (the paper's: P = 40,
    sigma_yx = -12), one that jams and one that flows."""
    fig, (ax,) = new_figure(1, width=5.0)
    res = FigureResult(fig)
    relax = inp.relax
    if relax is None:
        no_data(ax, "relaxation experiment not available")
        res.notes.append("The relaxation experiment was not run or not reduced.")
        return res
    t = np.asarray(relax["time"].values, dtype=float)
    times = relaxation_times(relax)
    for b, info in enumerate(times):
        r = np.asarray(relax["rho"].isel(branch=b).values, dtype=float)
        ok = np.isfinite(r)  # branches are sampled on their own times: NaN elsewhere
        end = "flows" if ends_flowing(info) else "jams"
        th = f", $t_{{1/2}}$ = {info['t_half']:.2g}" if info["t_half"] is not None else ""
        ax.plot(t[ok], r[ok], ls="-" if end == "flows" else "--",
                label=f"kick amplitude {info['kick_amplitude']:.3g} ({end}{th})")
        res.facts[f"branch{b}"] = info
    ax.axvline(0.0, color="0.6", lw=0.8, label="kick")
    ax.set_xlabel(r"$t$ since kick [$\sqrt{d/g}$]")
    ax.set_ylabel(LABEL["rho"])
    ax.set_ylim(-0.05, 1.05)
    ax.legend(fontsize=7)
    P, sigma = (float(relax.attrs.get(k, math.nan)) for k in ("P", "sigma_yx"))
    res.facts["P"] = P
    ax.set_title(rf"Thin layer, $P = {P:g}$, $\sigma_{{yx}} = {sigma:g}$", fontsize=9)
    return res


def q_fit_curve(inp, key, beta_key=None):
    """Our fitted q(rho) = (1 - rho^beta)^alpha from q_exponents.json, or None."""
    a = fit_constant(inp.fits, "q_exponents", key)
    if a is None:
        return None
    beta = fit_constant(inp.fits, "q_exponents", beta_key) if beta_key else None
    b = beta[0] if beta else 1.0
    return a[0], b, (lambda rho: (1.0 - np.clip(rho, 0, 1) ** b) ** a[0])


def plot_shear_vs_delta(inp):
    """Fluid and static shear stress vs delta at P = 30; lines: q(rho) split of the total."""
    fig, (ax,) = new_figure(1, width=5.0)
    res = FigureResult(fig)
    P, ds = _pick_pressure(inp, 30, res)
    if ds is None:
        no_data(ax, "no reduced thin ramp available")
        return res
    _, down = ramp_directions(ds)
    delta = np.asarray(ds["applied_delta"].values, dtype=float)
    order = np.argsort(delta)
    f, f_se = var(ds, "sigma_f_yx")
    s, s_se = var(ds, "sigma_s_yx")
    tot, _ = var(ds, "sigma_yx")
    r, _ = var(ds, "rho")
    errorbar(ax, delta, -f, f_se, color="tab:blue", label=r"fluid $-\sigma^f_{yx}$")
    errorbar(ax, delta, -s, s_se, color="tab:orange", mfc="none", label=r"static $-\sigma^s_{yx}$")
    q = paper.q_shear(r[order])
    ax.plot(delta[order], -q * tot[order], color="tab:blue", lw=1, label=r"$q(\rho)\,\sigma_{yx}$, $q=(1-\rho)^{2.5}$")
    ax.plot(delta[order], -(1 - q) * tot[order], color="tab:orange", lw=1, label=r"$(1-q(\rho))\,\sigma_{yx}$")
    ax.set_xlabel(LABEL["delta"])
    ax.set_ylabel(r"$-\sigma_{yx}$ components [$mg/d$]")
    ax.legend(fontsize=7)
    ax.set_title(f"Thin layer, P = {P}", fontsize=9)
    res.facts["P"] = P
    return res


def plot_q_thin(inp):
    """sigma^f/sigma vs rho: (a) shear yx (closed) and xy (open), (b) normal xx (closed), yy (open)."""
    fig, (ax_s, ax_n) = new_figure(2)
    res = FigureResult(fig)
    _missing_note(inp, res)
    rgrid = np.linspace(0, 1, 200)
    if not inp.thin:
        for ax in (ax_s, ax_n):
            no_data(ax, "no reduced thin ramp available")
    for (P, ds), c in zip(inp.thin.items(), colors(len(inp.thin))):
        r, r_se = var(ds, "rho")
        for ax, comps in ((ax_s, ("yx", "xy")), (ax_n, ("xx", "yy"))):
            for comp, mfc in zip(comps, (c, "none")):
                f, f_se = var(ds, f"sigma_f_{comp}")
                tot, tot_se = var(ds, f"sigma_{comp}")
                if f is None or tot is None:
                    continue
                q, q_se = ratio(f, f_se, tot, tot_se)
                ok = np.abs(tot) > 1e-12
                errorbar(ax, r[ok], q[ok], q_se[ok], color=c, mfc=mfc, label=f"P = {P}, $\\sigma_{{{comp}}}$",
                         faint_above=0.25)
    ax_s.plot(rgrid, paper.q_shear(rgrid), **PAPER_STYLE, label=r"paper $(1-\rho)^{2.5}$")
    ax_n.plot(rgrid, paper.q_x(rgrid), **PAPER_STYLE, label=r"paper $q_x=(1-\rho)^{1.9}$")
    ax_n.plot(rgrid, paper.q_y(rgrid), color="k", ls="-.", lw=1.2, label=r"paper $q_y=(1-\rho^{1.2})^{1.9}$")
    for ax, key, beta, name in ((ax_s, "alpha_thin", None, "q"), (ax_n, "alpha_x_thin", None, "q_x"),
                                (ax_n, "alpha_y_thin", "beta_y_thin", "q_y")):
        got = q_fit_curve(inp, key, beta)
        if got is not None:
            a, b, fn = got
            res.facts[key] = a
            lab = rf"ours ${name}=(1-\rho^{{{b:.2f}}})^{{{a:.2f}}}$" if beta else rf"ours ${name}=(1-\rho)^{{{a:.2f}}}$"
            ax.plot(rgrid, fn(rgrid), color="tab:red", ls="-" if name != "q_y" else "-.", lw=1.2, label=lab)
    if "q_exponents" not in inp.fits:
        res.notes.append("No q-exponent fit available: only the paper's curves are drawn.")
    for ax, lab in ((ax_s, r"$\sigma^f_{\alpha\beta}/\sigma_{\alpha\beta}$ (shear)"),
                    (ax_n, r"$\sigma^f_{\alpha\alpha}/\sigma_{\alpha\alpha}$ (normal)")):
        ax.set_xlabel(LABEL["rho"])
        ax.set_ylabel(lab)
        ax.set_xlim(-0.02, 1.02)
        ax.set_ylim(-0.05, 1.15)
        ax.legend(fontsize=6)
    return res


def plot_diagonal_stress(inp):
    """sigma_xx and sigma_yy: fluid, solid and total vs delta at P = 30."""
    fig, axes = new_figure(2)
    res = FigureResult(fig)
    P, ds = _pick_pressure(inp, 30, res)
    if ds is None:
        for ax in axes:
            no_data(ax, "no reduced thin ramp available")
        return res
    delta = np.asarray(ds["applied_delta"].values, dtype=float)
    for ax, comp in zip(axes, ("xx", "yy")):
        for prefix, name, mfc in (("sigma_", "total", None), ("sigma_f_", "fluid", "none"),
                                  ("sigma_s_", "solid", None)):
            v, se = var(ds, prefix + comp)
            if v is None:
                continue
            kw = {"mfc": mfc} if mfc else {}
            errorbar(ax, delta, v, se, fmt="o", label=rf"{name} $\sigma{'^f' if name == 'fluid' else '^s' if name == 'solid' else ''}_{{{comp}}}$", **kw)
        ax.set_xlabel(LABEL["delta"])
        ax.set_ylabel(rf"$\sigma_{{{comp}}}$ [$mg/d$]")
        ax.legend(fontsize=7)
    fig.suptitle(f"Thin layer, P = {P}: normal stresses", fontsize=10)
    res.facts["P"] = P
    return res


def _mu_f(inp, key="mu_f"):
    return fit_constant(inp.fits, "viscosity", key)


def plot_viscosity_thin(inp):
    """(a) -sigma^f_yx vs gamma_dot with the mu_f lines; (b) the same scaled by the kinetic
    viscosity (shear, with G_L) against the paper's collapse onto gamma_dot; (c) -sigma_yx
    vs gamma_dot.  Flowing steps of every pressure."""
    fig, (ax_f, ax_k, ax_t) = new_figure(3, width=3.6)
    res = FigureResult(fig)
    _missing_note(inp, res)
    gmax = 0.0
    scaled_all, series = [], []
    for (P, ds), c in zip(inp.thin.items(), colors(len(inp.thin))):
        m = flowing_steps(ds)
        g, g_se = var(ds, "gamma_dot")
        f, f_se = var(ds, "sigma_f_yx")
        tot, tot_se = var(ds, "sigma_yx")
        errorbar(ax_f, g[m], -f[m], f_se[m] if f_se is not None else None, color=c, label=f"P = {P}")
        errorbar(ax_t, g[m], -tot[m], tot_se[m] if tot_se is not None else None, color=c, label=f"P = {P}")
        nu, _ = var(ds, "nu")
        T, _ = var(ds, "T")
        mu_k = paper.kinetic_viscosity(nu, T, paper.g_luding(nu, restitution(ds)))
        with np.errstate(divide="ignore", invalid="ignore"):
            scaled = -f[m] / mu_k[m]
            scaled_se = f_se[m] / np.abs(mu_k[m]) if f_se is not None else None
        errorbar(ax_k, g[m], scaled, scaled_se, color=c, label=f"P = {P}")
        scaled_all.extend(scaled[np.isfinite(scaled)])
        series.append((g[m], scaled, c))
        if np.any(m):
            gmax = max(gmax, float(np.nanmax(g[m])))
    if not inp.thin:
        no_data(ax_f, "no reduced thin ramp available")
    gg = np.linspace(0, gmax or 1.0, 50)
    ax_f.plot(gg, published.MU_F * gg, **PAPER_STYLE, label=rf"paper ${published.MU_F:g}\dot\gamma$")
    got = _mu_f(inp, "mu_f_thin") or _mu_f(inp)
    if got is not None:
        res.facts["mu_f"] = got[0]
        ax_f.plot(gg, got[0] * gg, **OURS_STYLE, label=rf"ours $\mu_f = {got[0]:.1f}$")
    if inp.thin:
        ax_k.plot(gg, gg, **PAPER_STYLE, label=r"paper: $-\sigma^f_{yx}/\mu_{kin} = \dot\gamma$")
        lim = robust_range(scaled_all + list(gg), lo=0.0)
        if lim is not None:
            ax_k.set_ylim(min(lim[0], 0.0), lim[1])
            for gx, sy, c in series:
                mark_outside(ax_k, gx, sy, color=c)
    for ax, lab in ((ax_f, r"$-\sigma^f_{yx}$ [$mg/d$]"),
                    (ax_k, r"$-\sigma^f_{yx}/\mu_{kin}$ [$\sqrt{g/d}$]"), (ax_t, LABEL["sigma_yx"])):
        ax.set_xlabel(LABEL["gamma_dot"])
        ax.set_ylabel(lab)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="best")
    ax_k.set_title(r"scaled by the kinetic viscosity ($G_L$)", fontsize=8)
    return res


def plot_gnu_thin(inp):
    """Measured G(nu) = (1+e)^-1 (pi p_f/(4 nu T) - 1) with CS, FV and Luding; linear and semi-log."""
    return gnu_figure(inp, inp.thin, "P = {}", THIN_E, "thin")


def gnu_figure(inp, datasets, label_fmt, e_default, tag):
    """G(nu) panels for thin ramps or deep profiles (datasets: label key -> Dataset; tag: thin | deep)."""
    fig, (ax_l, ax_s) = new_figure(2)
    res = FigureResult(fig)
    e_used, g_max = [], 0.0
    all_nu, all_g, series, no_bars = [], [], [], []
    for (key, ds), c in zip(datasets.items(), colors(len(datasets))):
        nu, nu_se = var(ds, "nu")
        T, _ = var(ds, "T")
        fxx, _ = var(ds, "sigma_f_xx")
        fyy, _ = var(ds, "sigma_f_yy")
        if any(v is None for v in (nu, T, fxx, fyy)):
            res.notes.append(f"{label_fmt.format(key)}: fields for G(nu) missing.")
            continue
        e = restitution(ds, e_default)
        e_used.append(e)
        ok = (T > 0) & (nu > 0)
        G = paper.measured_g(0.5 * (fxx + fyy), nu, T, e)
        if np.any(ok & np.isfinite(G)):
            g_max = max(g_max, float(np.nanmax(G[ok])))
        shown = robust_range(nu[ok], lo=0.0, hi=1.0)  # the range the axis will show
        span = shown[1] - shown[0] if shown is not None else 0.0
        wide = nu_se is not None and span > 0 and np.nanmedian(nu_se[ok]) > 0.1 * span
        if wide:
            no_bars.append(label_fmt.format(key))
        elif nu_se is not None and span > 0:
            nu_se = np.where(nu_se > 0.1 * span, np.nan, nu_se)  # a bar across the panel says nothing
            if np.any(np.isnan(nu_se[ok]) & np.isfinite(nu[ok])):
                no_bars.append(f"some points of {label_fmt.format(key)}")
        for ax in (ax_l, ax_s):
            errorbar(ax, nu[ok], G[ok], xerr=None if wide or nu_se is None else nu_se[ok], color=c, ms=3,
                     label=label_fmt.format(key))
        all_nu.extend(nu[ok])
        all_g.extend(G[ok])
        series.append((nu[ok], G[ok], c))
    if no_bars:
        res.notes.append("No nu error bars for " + ", ".join(no_bars) + ": standard errors above "
                         "a tenth of the range drawn.")
    e = e_used[0] if e_used else e_default
    ngrid = np.linspace(0.02, published.NU_C - 0.005, 400)
    for ax in (ax_l, ax_s):
        ax.plot(ngrid, paper.g_cs(ngrid), color="tab:blue", ls="--", lw=1, label="Carnahan-Starling")
        ax.plot(ngrid, paper.g_fv(ngrid, e), color="tab:green", ls=":", lw=1.2, label=f"free volume (e = {e:.2f})")
        ax.plot(ngrid, paper.g_luding(ngrid, e), color="k", lw=1, label="Luding")
        ax.set_xlabel(LABEL["nu"])
        ax.set_ylabel(LABEL["G"])
    ax_s.set_yscale("log")
    top = min(max(60.0, 1.1 * g_max), G_LINEAR_MAX)
    ax_l.set_ylim(0, top)
    if g_max > top:
        res.notes.append(f"Linear panel clipped at G = {top:g} (largest measured G = {g_max:.3g}); "
                         "the semi-log panel shows the points up to its own limit.")
    # nu is an area fraction: the axes show [0, 1] at most, whatever the error bars
    nu_lim = robust_range(all_nu + [published.NU_C], lo=0.0, hi=1.0)
    logs = robust_range([g for g in all_g if g > 0] + [1.0], log=True)
    outside = 0
    for ax in (ax_l, ax_s):
        if nu_lim is not None:
            ax.set_xlim(max(0.0, nu_lim[0] - 0.02), min(1.0, nu_lim[1] + 0.02))
    if logs is not None:
        ax_s.set_ylim(max(logs[0], 1e-2), logs[1])
    for nu_k, g_k, c in series:
        outside += mark_outside(ax_s, nu_k, np.where(g_k > 0, g_k, np.nan), color=c)
        mark_outside(ax_l, nu_k, g_k, color=c)
    if outside:
        res.notes.append(f"{outside} point(s) of G outside the semi-log panel's range drawn as triangles "
                         "at its edge.")
    legend_below(ax_l, ncol=3, fontsize=6.5)
    if not datasets:
        no_data(ax_l, "no reduced data available")
    for k in (f"rms_log_cs_{tag}", f"rms_log_fv_{tag}", f"rms_log_luding_{tag}"):
        got = fit_constant(inp.fits, "gnu", k)
        if got is not None:
            res.facts[k] = got[0]
    return res


def plot_temperature(inp):
    """T vs gamma_dot on log axes with Savage's T^(1/2) = A_T gamma_dot."""
    fig, (ax,) = new_figure(1, width=5.0)
    res = FigureResult(fig)
    _missing_note(inp, res)
    gs = []
    for (P, ds), c in zip(inp.thin.items(), colors(len(inp.thin))):
        m = flowing_steps(ds)
        g, g_se = var(ds, "gamma_dot")
        T, T_se = var(ds, "T")
        ok = m & (g > 0) & (T > 0)
        errorbar(ax, g[ok], T[ok], T_se[ok] if T_se is not None else None,
                 xerr=g_se[ok] if g_se is not None else None, color=c, label=f"P = {P}", log="xy")
        gs.extend(g[ok])
    if not inp.thin:
        no_data(ax, "no reduced thin ramp available")
    got = fit_constant(inp.fits, "temperature", "A_T")
    if got is not None and gs:
        res.facts["A_T"] = got[0]
        gg = np.geomspace(min(gs), max(gs), 50)
        ax.plot(gg, (got[0] * gg) ** 2, **OURS_STYLE, label=rf"ours $T^{{1/2}} = {got[0]:.2f}\,\dot\gamma$")
    elif got is None:
        res.notes.append("No temperature fit available: A_T not drawn (the paper gives no value).")
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):  # minor labels collide over short log ranges
        axis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(LABEL["gamma_dot"])
    ax.set_ylabel(LABEL["T"])
    ax.legend(fontsize=7)
    return res
