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

    def finite_rows(sub):
        x = sub[cost].to_numpy(float)
        y = np.abs(sub[error].to_numpy(float))
        return np.isfinite(x) & np.isfinite(y) & (x > 0)

    # a panel with nothing to show is left out; its settings are named in the title instead
    all_obs = list(dict.fromkeys(frame["observable"]))
    observables = [o for o in all_obs if finite_rows(frame[frame["observable"] == o]).any()]
    empty = [o for o in all_obs if o not in observables]
    n = max(1, len(observables))
    ncol = min(3, n)
    nrow = -(-n // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.8 * nrow), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    if not observables:
        axes.flat[0].text(0.5, 0.5, "no setting has a finite cost and error", transform=axes.flat[0].transAxes,
                          ha="center")
    for ax, obs in zip(axes.flat, observables):
        sub = frame[frame["observable"] == obs]
        x = sub[cost].to_numpy(float)
        y = np.abs(sub[error].to_numpy(float))
        finite = finite_rows(sub)
        positive = finite & (y > 0)
        floor = np.nanmin(y[positive]) / 3 if positive.any() else 1e-16
        yplot = np.where(finite & (y == 0), floor, y)
        groups = sub[group].astype(str).to_numpy() if group else np.array(["all"] * len(sub))
        labels = sub["setting"].astype(str).to_numpy()
        for gi, g in enumerate(dict.fromkeys(groups)):
            m = finite & (groups == g)
            if m.any():
                pts = ax.scatter(x[m], yplot[m], s=26, label=None if g == "all" else g, zorder=3)
                for xi, yi, label in zip(x[m], yplot[m], labels[m]):
                    short = label[len(g):].strip() if group and label.startswith(g) else label
                    ax.annotate(short, (xi, yi), fontsize=7, color=pts.get_facecolor()[0],
                                xytext=(4, 4 if gi % 2 == 0 else -9), textcoords="offset points")
        front = pareto_front(np.where(finite, x, np.nan), np.where(finite, yplot, np.nan))
        if len(front) > 1:
            ax.step(x[front], yplot[front], where="post", color="0.3", lw=0.8, label="Pareto front")
        if (finite & (y == 0)).any():
            ax.axhline(floor, color="k", lw=1.0, ls="--", label="reference setting (error 0)")
        missing = [f"{lab} ({str(out).split(':', 1)[0]})" for lab, out, ok in
                   zip(labels, sub["outcome"] if "outcome" in sub else [""] * len(sub), finite) if not ok]
        if missing:
            ax.text(0.02, 0.02, "not plotted: " + ", ".join(missing), transform=ax.transAxes, fontsize=7,
                    va="bottom", color="0.25", wrap=True,
                    bbox={"fc": "white", "ec": "0.7", "alpha": 0.9})
        for values, setter in ((x[finite], ax.set_xlim), (yplot[finite], ax.set_ylim)):
            lo, hi = float(np.min(values)), float(np.max(values))
            setter(lo / 2, hi * 2)  # log axes need a range even when all points coincide
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):  # minor labels collide over short log ranges
            axis.set_minor_formatter(NullFormatter())
        units = sub["units"].iloc[0] if len(sub) else ""
        ax.set_title(f"{obs}" + (f" [{units}]" if units and error == "error" else ""), fontsize=9)
        ax.set_xlabel({"cpu_s": "CPU time (s)", "particle_steps": "particle-steps"}.get(cost, cost),
                      fontsize=8)
        ax.set_ylabel({"rel_error": "|relative error|", "error": "|error|"}.get(error, error),
                      fontsize=8)
        ax.tick_params(labelsize=7)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, title=group, title_fontsize=7, loc="upper right")
    if empty:
        title += "\n(no finite cost and error, not drawn: " + ", ".join(empty) + ")"
    fig.suptitle(title, fontsize=10)
    save_png(fig, path)
