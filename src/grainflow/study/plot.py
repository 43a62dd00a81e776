"""Pareto plots of a study table: cost against error, one panel per observable."""

import math

import numpy as np


def pareto_front(cost, error):
    """Indices of the non-dominated points (no other point is both cheaper and more
    accurate), ordered by cost.  cost, error: arrays of shape (n,); NaNs are skipped."""
    cost = np.asarray(cost, float)
    error = np.asarray(error, float)
    ok = np.flatnonzero(np.isfinite(cost) & np.isfinite(error))
    order = ok[np.lexsort((error[ok], cost[ok]))]
    front, best = [], math.inf
    for i in order:
        if error[i] < best:
            front.append(int(i))
            best = error[i]
    return front


def save_png(fig, path):
    """Write matplotlib figure ``fig`` to ``path`` as PNG (130 dpi), whole or not at all,
    and close it."""
    import matplotlib.pyplot as plt

    from grainflow.io.atomic import atomic_path

    try:
        fig.tight_layout()
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png", dpi=130)
    finally:
        plt.close(fig)


def pareto_plot(frame, path, title, group=None, cost="cpu_s", error="rel_error"):
    """Write a PNG: for each observable, ``cost`` (log x) against ``error`` (log y).

    frame: a study table (pandas DataFrame with ``setting``, ``observable`` and
    the cost/error columns); group: optional column that colours the points
    (e.g. ``integrator``).  Rows whose reference is the setting itself (error 0)
    or NaN are drawn at the bottom edge / left out and say so in the legend.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    observables = [o for o in dict.fromkeys(frame["observable"])]
    n = max(1, len(observables))
    ncol = min(3, n)
    nrow = -(-n // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax, obs in zip(axes.flat, observables):
        sub = frame[frame["observable"] == obs]
        x = sub[cost].to_numpy(float)
        y = np.abs(sub[error].to_numpy(float))
        finite = np.isfinite(x) & np.isfinite(y) & (x > 0)
        positive = finite & (y > 0)
        floor = np.nanmin(y[positive]) / 3 if positive.any() else 1e-16
        yplot = np.where(finite & (y == 0), floor, y)
        groups = sub[group].astype(str).to_numpy() if group else np.array(["all"] * len(sub))
        for g in dict.fromkeys(groups):
            m = finite & (groups == g)
            if m.any():
                ax.scatter(x[m], yplot[m], s=22, label=None if g == "all" else g)
        front = pareto_front(np.where(finite, x, np.nan), np.where(finite, yplot, np.nan))
        if len(front) > 1:
            ax.step(x[front], yplot[front], where="post", color="0.3", lw=0.8, label="Pareto front")
        for xi, yi, label, ok in zip(x, yplot, sub["setting"].astype(str), finite):
            if ok:
                ax.annotate(label, (xi, yi), fontsize=5, alpha=0.7, xytext=(2, 2),
                            textcoords="offset points")
        if (finite & (y == 0)).any():
            ax.axhline(floor, color="0.7", lw=0.5, ls=":", label="reference (error 0)")
        if finite.any():
            for values, setter in ((x[finite], ax.set_xlim), (yplot[finite], ax.set_ylim)):
                lo, hi = float(np.min(values)), float(np.max(values))
                setter(lo / 2, hi * 2)  # log axes need a range even when all points coincide
            ax.set_xscale("log")
            ax.set_yscale("log")
            for axis in (ax.xaxis, ax.yaxis):  # minor labels collide over short log ranges
                axis.set_minor_formatter(NullFormatter())
        else:
            ax.text(0.5, 0.5, "no finite cost/error", transform=ax.transAxes, ha="center")
        units = sub["units"].iloc[0] if len(sub) else ""
        ax.set_title(f"{obs}" + (f" [{units}]" if units and error == "error" else ""), fontsize=8)
        ax.set_xlabel({"cpu_s": "CPU time (s)", "particle_steps": "particle-steps"}.get(cost, cost),
                      fontsize=8)
        ax.set_ylabel({"rel_error": "|relative error|", "error": "|error|"}.get(error, error),
                      fontsize=8)
        ax.tick_params(labelsize=7)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6, title=group, title_fontsize=6)
    fig.suptitle(title, fontsize=10)
    save_png(fig, path)
