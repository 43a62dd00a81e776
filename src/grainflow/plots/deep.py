"""Figures of the deep layer under gravity (paper Sec. VI, Table 1) and the continuum fit.

Reduced deep files have dim ``y`` (bin centres, height above the bottom plate)
and attrs ``run, P_e, V, F, sigma_yx_plate``.  Profiles are drawn with y on the
vertical axis, as in the paper.
"""

import numpy as np
from matplotlib.ticker import NullFormatter

from grainflow import paper as published
from grainflow.plots import paper
from grainflow.plots.data import fit_constant, var
from grainflow.plots.style import (
    LABEL, OURS_STYLE, PAPER_STYLE, FigureResult, band, colors, errorbar, mark_outside,
    new_figure, no_data, robust_range,
)
from grainflow.plots.thin import q_fit_curve, gnu_figure, ratio
from grainflow.reduce.steady import is_not_steady
from grainflow.theory.order_parameter import SOLID_SIDE_RHO

DEEP_E = published.E_DEEP  #: restitution of the deep-layer material, if a file does not say
PROFILE_RUNS = ("P10V5", "P10V50", "P50V5", "P50V50")
STRESS_COLOURS = {"total": "k", "fluid": "tab:blue", "solid": "tab:orange"}


def _select(inp, wanted, res, have=None):
    """The datasets of the runs in ``wanted`` that exist, noting the missing ones."""
    have = inp.deep if have is None else have
    got = {r: have[r] for r in wanted if r in have}
    missing = [r for r in wanted if r not in have]
    if missing:
        res.notes.append("Runs not available: " + ", ".join(missing) + ".")
    return got


def _label(run, ds):
    """The run's legend label, marked where its steady-state test failed (a
    runaway plate, or a run stopped at the cap): drawn, but not judged."""
    return f"{run} (not steady)" if is_not_steady(ds.attrs.get("steady")) else run


def _note_unsteady(res, datasets):
    """Say in the figure's notes which of the drawn runs are not steady."""
    names = [run for run, ds in datasets.items() if is_not_steady(ds.attrs.get("steady"))]
    if names:
        res.notes.append("Not steady (drawn, not judged: the claims and the pooled deep fits leave "
                         "them out): " + ", ".join(names) + ".")


def _bulk(ds):
    """Bins of the bed: the reduced file's ``bulk`` mask (away from the plates) where
    present, and with grains in them (nu > 0.05)."""
    nu = np.asarray(ds["nu"].values, dtype=float)
    mask = nu > 0.05
    if "bulk" in ds:
        mask &= np.asarray(ds["bulk"].values).astype(bool)
    return mask


def plot_deep_profiles(inp):
    """Profiles of nu, u, T and rho for P10V5, P10V50, P50V5, P50V50 (where present)."""
    fig, axes = new_figure(4, width=3.0, height=4.0)
    res = FigureResult(fig)
    runs = _select(inp, PROFILE_RUNS, res)
    names = ("nu", "u", "T", "rho")
    for (run, ds), c in zip(runs.items(), colors(len(runs))):
        y = np.asarray(ds["y"].values, dtype=float)
        for ax, name in zip(axes, names):
            v, se = var(ds, name)
            if v is None:
                continue
            band(ax, v, y, se, color=c, lw=1.0, label=_label(run, ds), log=name in ("u", "T"))
        nu, _ = var(ds, "nu")
        rho, _ = var(ds, "rho")
        lower = y < 0.5 * np.nanmax(y)
        res.facts[run] = {"nu_bulk": float(np.nanmedian(nu[lower & (nu > 0.05)])),
                          "rho_bottom_half": float(np.nanmedian(rho[lower]))}
    _note_unsteady(res, runs)
    if not runs:
        for ax in axes:
            no_data(ax, "no deep profile")
    for ax, name in zip(axes, names):
        ax.set_xlabel(LABEL[name] if name != "rho" else r"$\rho$")
        ax.set_ylabel(LABEL["y"])
    axes[0].axvline(published.NU_C, **PAPER_STYLE, label=rf"$\nu_c = {published.NU_C:g}$")
    axes[1].set_xscale("symlog", linthresh=1e-2)
    axes[2].set_xscale("log")
    axes[0].set_xlim(0.0, 1.0)
    axes[3].set_xlim(-0.03, 1.03)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=5, fontsize=7, frameon=False,
               bbox_to_anchor=(0.5, -0.04))
    return res


def plot_deep_stress(inp):
    """Fluid, solid and total profiles of sigma_yy, sigma_xx and sigma_yx for P20F10."""
    fig, axes = new_figure(3, width=3.3, height=4.0)
    res = FigureResult(fig)
    runs = _select(inp, ("P20F10",), res)
    if not runs:
        for ax in axes:
            no_data(ax, "run P20F10 not available")
        return res
    ds = runs["P20F10"]
    y = np.asarray(ds["y"].values, dtype=float)
    for ax, comp in zip(axes, ("yy", "xx", "yx")):
        sign = -1.0 if comp == "yx" else 1.0
        for prefix, name, mfc in (("sigma_", "total", None), ("sigma_f_", "fluid", "none"), ("sigma_s_", "solid", None)):
            v, se = var(ds, prefix + comp)
            if v is None:
                continue
            band(ax, sign * v, y, se, color=STRESS_COLOURS[name], lw=1.0, label=name)
        ax.set_xlabel((r"$-\sigma_{yx}$" if comp == "yx" else rf"$\sigma_{{{comp}}}$") + r" [$mg/d$]")
        ax.set_ylabel(LABEL["y"])
    if "sigma_yx_plate" in ds.attrs:
        plate = float(ds.attrs["sigma_yx_plate"])
        res.facts["sigma_yx_plate"] = plate
        axes[2].axvline(-plate, **OURS_STYLE, label=rf"plate: {-plate:.2f}")
    table = inp.expected.get("sigma_yx_table1", {}).get("P20F10")
    if table is not None:
        axes[2].axvline(float(table), **PAPER_STYLE, label=f"Table 1: {float(table):.1f}")
    axes[0].set_ylabel(LABEL["y"])
    axes[0].legend(fontsize=7)
    axes[2].legend(fontsize=7)
    _note_unsteady(res, runs)
    fig.suptitle(f"{_label('P20F10', ds)}: stress profiles", fontsize=10)
    return res


def plot_q_deep(inp):
    """sigma^f/sigma vs rho along the profiles: (a) yx, (b) xx (closed) and yy (open), with q, q_y."""
    fig, (ax_s, ax_n) = new_figure(2)
    res = FigureResult(fig)
    rgrid = np.linspace(0, 1, 200)
    for (run, ds), c in zip(inp.deep.items(), colors(len(inp.deep))):
        m = _bulk(ds)
        r, _ = var(ds, "rho")
        for ax, comps in ((ax_s, ("yx",)), (ax_n, ("xx", "yy"))):
            for comp, mfc in zip(comps, (c, "none")):
                f, f_se = var(ds, f"sigma_f_{comp}")
                tot, tot_se = var(ds, f"sigma_{comp}")
                if f is None or tot is None:
                    continue
                q, q_se = ratio(f, f_se, tot, tot_se)
                ok = m & (np.abs(tot) > 1e-12)
                errorbar(ax, r[ok], q[ok], q_se[ok], ms=3, color=c, mfc=mfc, label=f"{_label(run, ds)} $\\sigma_{{{comp}}}$",
                         faint_above=0.1)
    _note_unsteady(res, inp.deep)
    if not inp.deep:
        for ax in (ax_s, ax_n):
            no_data(ax, "no deep profile")
    res.notes.extend(["Runs not available: " + ", ".join(inp.missing_runs()) + "."] if inp.missing_runs() else [])
    ax_s.plot(rgrid, paper.q_shear(rgrid), **PAPER_STYLE, label=r"paper $(1-\rho)^{2.5}$")
    ax_n.plot(rgrid, paper.q_y(rgrid), **PAPER_STYLE, label=r"paper $(1-\rho^{1.2})^{1.9}$")
    for ax, key, beta in ((ax_s, "alpha_deep", None), (ax_n, "alpha_y_deep", "beta_y_deep")):
        got = q_fit_curve(inp, key, beta)
        if got is not None:
            a, b, fn = got
            res.facts[key] = a
            ax.plot(rgrid, fn(rgrid), **OURS_STYLE, label=rf"ours $(1-\rho^{{{b:.2f}}})^{{{a:.2f}}}$")
    for ax in (ax_s, ax_n):
        ax.set_xlabel(LABEL["rho"])
        ax.set_xlim(-0.02, 1.02)
        ax.set_ylim(-0.05, 1.15)
        ax.legend(fontsize=6)
    ax_s.set_ylabel(r"$\sigma^f_{yx}/\sigma_{yx}$")
    ax_n.set_ylabel(r"$\sigma^f_{\alpha\alpha}/\sigma_{\alpha\alpha}$")
    return res


def plot_deep_rates(inp):
    """(a) -sigma^f_yx and (b) Reynolds -sigma^k_yx vs the local gamma_dot, mu_f and Bagnold lines."""
    fig, (ax_f, ax_r) = new_figure(2)
    res = FigureResult(fig)
    gall, rall, fall = [], [], []
    for (run, ds), c in zip(inp.deep.items(), colors(len(inp.deep))):
        g, g_se = var(ds, "gamma_dot")
        f, f_se = var(ds, "sigma_f_yx")
        k, k_se = var(ds, "sigma_k_yx")
        ok = _bulk(ds) & (g > 0)
        okf = ok & (-f > 0)
        errorbar(ax_f, g[okf], -f[okf], f_se[okf] if f_se is not None else None, ms=3, color=c,
                 label=_label(run, ds), log="y")
        fall.extend(-f[okf])
        if k is not None:
            okk = ok & (-k > 0)
            errorbar(ax_r, g[okk], -k[okk], k_se[okk] if k_se is not None else None, ms=3, color=c,
                     label=_label(run, ds), log="y")
            gall.extend(g[okk])
            rall.extend(-k[okk])
    _note_unsteady(res, inp.deep)
    if not inp.deep:
        for ax in (ax_f, ax_r):
            no_data(ax, "no deep profile")
    if inp.missing_runs():
        res.notes.append("Runs not available: " + ", ".join(inp.missing_runs()) + ".")
    for ax in (ax_f, ax_r):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"local " + LABEL["gamma_dot"])
    if gall:
        gg = np.geomspace(min(gall), max(gall), 50)
        ax_f.plot(gg, published.MU_F * gg, **PAPER_STYLE, label=rf"paper $\mu_f = {published.MU_F:g}$")
        got = fit_constant(inp.fits, "viscosity", "mu_f_deep")
        if got is not None:
            res.facts["mu_f_deep"] = got[0]
            ax_f.plot(gg, got[0] * gg, **OURS_STYLE, label=rf"ours $\mu_f = {got[0]:.1f}$")
        # Bagnold guide: slope 2 through the geometric mean of the data
        g0, r0 = np.exp(np.mean(np.log(gall))), np.exp(np.mean(np.log(rall)))
        ax_r.plot(gg, r0 * (gg / g0) ** 2, **PAPER_STYLE, label=r"Bagnold $\propto\dot\gamma^2$")
        got = fit_constant(inp.fits, "deep_stress", "bagnold_exponent")
        if got is not None:
            res.facts["bagnold_exponent"] = got[0]
            ax_r.plot(gg, r0 * (gg / g0) ** got[0], **OURS_STYLE, label=rf"ours slope {got[0]:.2f}")
    for ax, values in ((ax_f, fall), (ax_r, rall)):
        lim = robust_range(values, log=True)
        if lim is not None:
            ax.set_ylim(*lim)
    ax_f.set_ylabel(r"$-\sigma^f_{yx}$ [$mg/d$]")
    ax_r.set_ylabel(r"Reynolds $-\sigma^R_{yx}$ [$mg/d$]")
    ax_f.legend(fontsize=6.5)
    ax_r.legend(fontsize=6.5)
    return res


def plot_deep_viscosity(inp):
    """Full -sigma_yx/gamma_dot (closed) and fluid -sigma^f_yx/gamma_dot (open) vs nu and rho; the
    solid side of the interface (rho >= SOLID_SIDE_RHO, where deep.full_viscosity_diverges takes
    its bins) shaded."""
    fig, (ax_n, ax_r) = new_figure(2)
    res = FigureResult(fig)
    mus = []
    for (run, ds), c in zip(inp.deep.items(), colors(len(inp.deep))):
        g, g_se = var(ds, "gamma_dot")
        tot, tot_se = var(ds, "sigma_yx")
        f, f_se = var(ds, "sigma_f_yx")
        nu, _ = var(ds, "nu")
        r, _ = var(ds, "rho")
        ok = _bulk(ds) & (g > 0)
        mu, mu_se = ratio(-tot, tot_se, g, g_se)
        mu_f, mu_f_se = ratio(-f, f_se, g, g_se)
        for ax, x in ((ax_n, nu), (ax_r, r)):
            pos, posf = ok & (mu > 0), ok & (mu_f > 0)
            errorbar(ax, x[pos], mu[pos], mu_se[pos], ms=3, color=c, label=f"{_label(run, ds)} full", log="y")
            errorbar(ax, x[posf], mu_f[posf], mu_f_se[posf], ms=3, color=c, mfc="none", label=f"{_label(run, ds)} fluid",
                     log="y")
        mus.extend(mu[ok & (mu > 0)])
        mus.extend(mu_f[ok & (mu_f > 0)])
    _note_unsteady(res, inp.deep)
    if not inp.deep:
        for ax in (ax_n, ax_r):
            no_data(ax, "no deep profile")
    if inp.missing_runs():
        res.notes.append("Runs not available: " + ", ".join(inp.missing_runs()) + ".")
    for ax, xl in ((ax_n, LABEL["nu"]), (ax_r, LABEL["rho"])):
        ax.axhline(published.MU_F, **PAPER_STYLE, label=rf"paper $\mu_f = {published.MU_F:g}$")
        ax.set_yscale("log")
        ax.set_xlabel(xl)
        ax.set_ylabel(r"$-\sigma_{yx}/\dot\gamma$, $-\sigma^f_{yx}/\dot\gamma$ " + LABEL["viscosity"])
    lim = robust_range(mus + [published.MU_F], log=True)
    if lim is not None:
        for ax in (ax_n, ax_r):
            ax.set_ylim(*lim)
    ax_n.set_xlim(right=1.0)
    ax_r.set_xlim(-0.03, 1.03)
    ax_n.axvline(published.NU_C, color="0.5", ls=":", lw=1, label=rf"$\nu_c = {published.NU_C:g}$")
    ax_r.axvspan(SOLID_SIDE_RHO, 1.03, color="0.9", zorder=0,
                 label=rf"solid side, $\rho \geq {SOLID_SIDE_RHO:g}$ (divergence claim's bins)")
    handles, labels = ax_n.get_legend_handles_labels()
    for h, lab in zip(*ax_r.get_legend_handles_labels()):
        if lab not in labels:
            handles.append(h)
            labels.append(lab)
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.02), ncol=4, fontsize=7,
               frameon=False)
    return res


def plot_gnu_deep(inp):
    """Measured G(nu) along the deep profiles with CS, FV and Luding."""
    res = gnu_figure(inp, {_label(r, ds): ds for r, ds in inp.deep.items()}, "{}", DEEP_E, "deep")
    _note_unsteady(res, inp.deep)
    if inp.missing_runs():
        res.notes.append("Runs not available: " + ", ".join(inp.missing_runs()) + ".")
    return res


def _finite_attr(attrs, key):
    """attrs[key] as a float, None when absent or not finite."""
    try:
        v = float(attrs[key])
    except (KeyError, TypeError, ValueError):
        return None
    return v if np.isfinite(v) else None


def plot_continuum_profiles(inp):
    """Continuum rho(y), u(y) (lines) vs MD (points with a shaded error band) per run (rows),
    u also on a log scale; one legend for the figure."""
    runs = list(inp.continuum)
    n = max(len(runs), 1)
    fig, axes = new_figure(3, n, width=3.0, height=2.8)
    axes = axes.reshape(n, 3)
    res = FigureResult(fig)
    missing = inp.missing_runs(have=inp.continuum)
    if missing:
        res.notes.append("No continuum solution for: " + ", ".join(missing) + ".")
    if not runs:
        no_data(axes[0][0], "no continuum solution")
    _note_unsteady(res, inp.continuum)
    handles = {}
    clipped = 0
    for row, run in zip(axes, runs):
        cs = inp.continuum[run]
        y = np.asarray(cs["y"].values, dtype=float)
        a = cs.attrs
        D, D_se, D_p = (_finite_attr(a, k) for k in ("D_fit", "D_fit_se", "D_paper"))
        res.facts[run] = {k: _finite_attr(a, k) for k in
                          ("D_fit", "D_fit_se", "D_paper", "rho_rms_fit", "rho_rms_paper", "u_rms_fit", "u_rms_paper")}
        row[0].plot(cs["rho"].values, y, **OURS_STYLE, label="continuum, fitted D")
        rho_md, rho_se = var(cs, "rho_md")
        band(row[0], rho_md, y, rho_se, color="k", lw=0, marker="o", ms=2.5, mfc="none", mew=0.6, label="MD")
        u = np.asarray(cs["u"].values, float)
        u_md, u_se = var(cs, "u_md")
        for ax, log in zip(row[1:], (False, True)):
            ax.plot(u, y, **OURS_STYLE, label="continuum, fitted D")
            band(ax, u_md, y, u_se, color="k", lw=0, marker="o", ms=2.5, mfc="none", mew=0.6, label="MD",
                 log=log)
        if "rho_paper" in cs and D_p is not None:
            row[0].plot(cs["rho_paper"].values, y, **PAPER_STYLE, label="continuum, paper's D")
            if "u_paper" in cs:
                for ax in row[1:]:
                    ax.plot(cs["u_paper"].values, y, **PAPER_STYLE, label="continuum, paper's D")
        name = _label(run, cs)
        text = f"{name}\nD = {D:.3g}" + (f" ± {D_se:.2g}" if D_se is not None else "") if D is not None else name
        if D_p is not None:
            text += f"\npaper D = {D_p:g}"
        row[0].text(0.04, 0.04, text, transform=row[0].transAxes, fontsize=7, va="bottom",
                    bbox={"fc": "white", "ec": "0.8", "alpha": 0.85})
        row[0].set_xlim(-0.03, 1.03)  # rho in [0, 1]: an outlier is marked at the edge
        clipped += mark_outside(row[0], rho_md, y, axis="x")
        row[2].set_xscale("log")
        row[2].xaxis.set_minor_formatter(NullFormatter())
        pos = u_md[np.isfinite(u_md) & (u_md > 0)]
        if pos.size:
            row[2].set_xlim(max(pos.min(), 1e-4 * pos.max()), 2 * pos.max())
        row[0].set_ylabel(f"{run}: " + LABEL["y"])
        for ax in row:
            handles.update(zip(*reversed(ax.get_legend_handles_labels())))
    for ax, title in zip(axes[0], (r"order parameter $\rho(y)$", r"velocity $u(y)$", r"$u(y)$, log scale")):
        ax.set_title(title, fontsize=9)
    for row in axes:
        for ax, lab in zip(row, (LABEL["rho"], LABEL["u"], LABEL["u"])):
            ax.set_xlabel(lab)
        for ax in row[1:]:
            ax.set_ylabel(LABEL["y"])
    if clipped:
        res.notes.append(f"{clipped} MD point(s) outside the axes' range drawn as triangles at the edge.")
    handles = {k: v for k, v in handles.items() if not k.startswith("_")}
    if handles:
        fig.legend(list(handles.values()), list(handles.keys()), loc="lower center", ncol=len(handles),
                   fontsize=8, frameon=False, bbox_to_anchor=(0.5, 1.0))
    return res
