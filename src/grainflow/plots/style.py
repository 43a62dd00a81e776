"""Shared look of the figures: sizes, colours, axis symbols, error bars, saving.

Units are the dimensionless ones of docs/physics.md section 1 (d = 1, m = d^2, g = 1,
t in sqrt(d/g)); axis labels carry them in brackets.
"""

import json
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

#: axis labels, symbols with units; stresses are forces per length in 2D
LABEL = {
    "sigma_yx": r"$-\sigma_{yx}$ [$mg/d$]",
    "delta": r"$\delta = |\sigma_{yx}|/P$",
    "gamma_dot": r"$\dot\gamma$ [$\sqrt{g/d}$]",
    "rho": r"order parameter $\rho$",
    "nu": r"area fraction $\nu$",
    "T": r"$T$ [$gd$]",
    "T_over_P": r"$T/P$ [$d^2$]",
    "y": r"$y$ [$d$]",
    "u": r"$u$ [$\sqrt{gd}$]",
    "G": r"$G(\nu)$",
    "viscosity": r"[$m\sqrt{g/d}$]",
}

PAPER_STYLE = {"color": "k", "ls": "--", "lw": 1.2}
OURS_STYLE = {"color": "tab:red", "ls": "-", "lw": 1.2}


@dataclass
class FigureResult:
    """A drawn figure and what its caption needs.

    fig: the matplotlib Figure; notes: sentences on missing or substituted data;
    facts: numbers read from the data (for captions and the report).
    """

    fig: object
    notes: list = field(default_factory=list)
    facts: dict = field(default_factory=dict)


def new_figure(ncols=1, nrows=1, width=4.2, height=3.4, **kw):
    """A figure with an ncols x nrows grid of axes (each about width x height inches)."""
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows), squeeze=False, **kw)
    return fig, axes.ravel()


def colors(n):
    """n distinguishable colours (viridis, dark to light)."""
    return [plt.cm.viridis(v) for v in np.linspace(0.0, 0.85, max(n, 1))]


#: how error bars look: thin, no caps (dense data: a shaded band, :func:`band`)
ERRORBAR_STYLE = {"capsize": 0, "elinewidth": 0.6}


def errorbar(ax, x, y, yerr=None, xerr=None, log=None, faint_above=None, **kw):
    """ax.errorbar on finite points only, thin bars without caps; standard errors may be
    None or contain NaN.

    A point whose bar would say nothing is drawn faint and open, without bars (its label
    starts with "_faint", see :data:`COMPANION_LABELS`; the figure's notes say so):
    log: "x", "y" or "xy", the log axes, where a bar of se >= value / 2 would reach the
    axis floor; faint_above: a y error larger than this (in data units) spans the panel.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)

    def _err(e, sel):
        if e is None:
            return None
        e = np.nan_to_num(np.abs(np.asarray(e, dtype=float))[sel], nan=0.0)
        return e if np.any(e > 0) else None

    kw.setdefault("fmt", "o")
    kw.setdefault("ms", 4)
    for k, v in ERRORBAR_STYLE.items():
        kw.setdefault(k, v)
    faint = np.zeros_like(ok)
    for axis, v, e in (("x", x, xerr), ("y", y, yerr)):
        if e is None:
            continue
        e = np.abs(np.asarray(e, dtype=float))
        if log and axis in log:
            faint |= ok & np.isfinite(e) & (e >= 0.5 * np.abs(v))
        if faint_above is not None and axis == "y":
            faint |= ok & np.isfinite(e) & (e > faint_above)
    if np.any(faint):
        fkw = {k: kw[k] for k in ("color", "ms") if k in kw}
        ax.plot(x[faint], y[faint], "o", alpha=0.3, mfc="none", mew=0.6, **fkw,
                label="_faint: no bar (it would span the panel)")
        ok = ok & ~faint
    return ax.errorbar(x[ok], y[ok], yerr=_err(yerr, ok), xerr=_err(xerr, ok), **kw)


FAINT_NOTE = "Open faint points: a standard error that would span the panel (no bar drawn)."


def has_faint(fig):
    """True if some panel of ``fig`` draws faint points (then its notes should say so)."""
    return any(line.get_label().startswith("_faint") for ax in fig.axes for line in ax.lines)


def band(ax, value, y, se, color, label=None, log=False, **kw):
    """A profile value(y) as a line with a shaded +- se band across it (dense profiles,
    where error bars would merge); NaNs break the line.  log: the value axis is
    logarithmic, and the band is left out where value - se <= 0 (it would reach the floor)."""
    value = np.asarray(value, dtype=float)
    y = np.asarray(y, dtype=float)
    line = ax.plot(value, y, color=color, label=label, **kw)
    if se is not None:
        se = np.nan_to_num(np.abs(np.asarray(se, dtype=float)), nan=0.0)
        ok = np.isfinite(value) & np.isfinite(y)
        if log:
            ok &= value - se > 0
        ax.fill_betweenx(y, np.where(ok, value - se, np.nan), np.where(ok, value + se, np.nan),
                         color=color, alpha=0.2, lw=0, label="_band")
    return line


def robust_range(values, lo=None, hi=None, log=False, fence=3.0, pad=0.05):
    """Axis limits that show the bulk of ``values`` inside the physical range [lo, hi]:
    points beyond ``fence`` interquartile ranges from the quartiles do not stretch the
    axis (mark them with :func:`mark_outside`).  log: limits for a log axis (positive
    values only).  Returns (low, high), or None when no value is usable."""
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    if log:
        v = np.log10(v[v > 0])
    if lo is not None and not log:
        v = v[v >= lo]
    if hi is not None and not log:
        v = v[v <= hi]
    if v.size == 0:
        return None
    q1, q3 = np.percentile(v, [25, 75])
    iqr = q3 - q1
    inside = v[(v >= q1 - fence * iqr) & (v <= q3 + fence * iqr)] if iqr > 0 else v
    a, b = float(inside.min()), float(inside.max())
    span = (b - a) or max(abs(a), 1.0) * 0.1
    a, b = a - pad * span, b + pad * span
    if log:
        return 10.0 ** a, 10.0 ** b
    if lo is not None:
        a = max(a, lo - pad * span)
    if hi is not None:
        b = min(b, hi + pad * span)
    return a, b


def mark_outside(ax, x, y, axis="y", limits=None, color="0.3"):
    """Points of (x, y) beyond ``limits`` on ``axis`` drawn as triangles at the edge (labelled
    "outside the axis"); limits default to the axis' current ones.  Returns how many."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    lo, hi = limits if limits is not None else (ax.get_ylim() if axis == "y" else ax.get_xlim())
    v, w = (y, x) if axis == "y" else (x, y)
    wlo, whi = sorted(ax.get_xlim() if axis == "y" else ax.get_ylim())
    ok = np.isfinite(x) & np.isfinite(y) & (w >= wlo) & (w <= whi)  # only points inside the other axis
    n = 0
    for sel, edge, marker in ((ok & (v < lo), lo, "v" if axis == "y" else "<"),
                              (ok & (v > hi), hi, "^" if axis == "y" else ">")):
        if np.any(sel):
            n += int(np.count_nonzero(sel))
            px, py = (x[sel], np.full(np.count_nonzero(sel), edge)) if axis == "y" else \
                (np.full(np.count_nonzero(sel), edge), y[sel])
            ax.plot(px, py, marker, color=color, ms=5, clip_on=False, label="outside the axis")
    return n


def legend_below(ax, ncol=2, fontsize=7, **kw):
    """A legend below the axes, off the data (one entry per label)."""
    handles, labels = ax.get_legend_handles_labels()
    seen = dict(zip(labels, handles))
    return ax.legend(seen.values(), seen.keys(), loc="upper center", bbox_to_anchor=(0.5, -0.18),
                     ncol=ncol, fontsize=fontsize, frameon=False, **kw)


def has_data(ax):
    """True if an axes draws any data: a line or collection with points, an image or a patch
    other than the background."""
    for line in ax.lines:
        if np.size(line.get_xdata()) and np.any(np.isfinite(np.asarray(line.get_ydata(), dtype=float))):
            return True
    for coll in ax.collections:
        if len(coll.get_offsets()) or (hasattr(coll, "get_paths") and coll.get_paths()):
            return True
    return bool(ax.images)


def drop_empty_panels(fig):
    """Remove every axes that draws no data (a figure with no data at all keeps its first
    axes, which :func:`no_data` has marked).  Returns the number removed."""
    axes = [ax for ax in fig.axes if ax.get_visible()]
    empty = [ax for ax in axes if not has_data(ax)]
    keep_one = len(empty) == len(axes)
    removed = 0
    for ax in empty[1:] if keep_one else empty:
        fig.delaxes(ax)
        removed += 1
    return removed


#: labels of artists that belong to another legend entry (the band of a line, the faint
#: points of a series whose bars say nothing)
COMPANION_LABELS = ("_band", "_faint")


def _drawn(artist):
    if hasattr(artist, "lines") and isinstance(artist.lines, tuple) and artist.lines[0] is not None:
        return _drawn(artist.lines[0])  # an errorbar container: drawn if its data line is
    if hasattr(artist, "get_xdata"):
        return bool(np.size(artist.get_xdata()))
    return bool(len(artist.get_offsets())) if hasattr(artist, "get_offsets") else True


def figure_problems(fig):
    """What a reader would trip over in a drawn figure, as sentences (empty: none): an axes
    without data and without a message, one without axis labels, a line or point set that
    is in no legend."""
    from matplotlib.collections import PathCollection

    problems = []
    in_legend = set()
    for leg in [ax.get_legend() for ax in fig.axes] + list(fig.legends):
        if leg is not None:
            in_legend |= {t.get_text() for t in leg.get_texts()}
    for k, ax in enumerate(fig.axes):
        if not ax.get_visible() or getattr(ax, "_colorbar", None) is not None:
            continue  # a colorbar carries its own label
        if not has_data(ax):
            if not any(t.get_text() for t in ax.texts):
                problems.append(f"axes {k}: no data and no message")
            continue
        if not ax.get_xlabel() or not ax.get_ylabel():
            problems.append(f"axes {k}: missing axis label")
        parts = set()
        for c in ax.containers:
            parts |= {id(a) for a in c.get_children()}
        artists = [a for a in ax.lines if id(a) not in parts]
        artists += [a for a in ax.collections if isinstance(a, PathCollection) and id(a) not in parts]
        artists += list(ax.containers)
        for a in artists:
            label = a.get_label() or ""
            if label.startswith(COMPANION_LABELS) or not _drawn(a):
                continue
            if not label or label.startswith("_"):
                problems.append(f"axes {k}: a {type(a).__name__} has no label")
            elif label not in in_legend:
                problems.append(f"axes {k}: {label!r} is in no legend")
    return problems


def no_data(ax, text):
    """Mark a panel that has nothing to show: it says what is missing (and is removed when
    another panel of the figure has data, see :func:`drop_empty_panels`)."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=9,
            color="0.35", wrap=True)
    ax.set_xticks([])
    ax.set_yticks([])


def add_notes(fig, notes):
    """Print the notes (missing data, clipped points) below everything else in the figure."""
    if notes:
        renderer = fig.canvas.get_renderer()
        bottom = fig.get_tightbbox(renderer).y0 / fig.get_figheight()  # inches -> figure fraction
        fig.text(0.01, bottom - 0.01, "\n".join(notes), fontsize=7, color="0.3", va="top", ha="left")


def save_figure(result, png_path, metadata=None):
    """Write the figure as PNG and as PDF beside it (same stem), each whole or not at all.

    result: FigureResult; png_path: target ``*.png``; metadata: dict stored in both
    files (PNG text chunk ``grainflow``: JSON with notes, facts and metadata).
    Returns (png_path, pdf_path).
    """
    png_path = Path(png_path)
    if png_path.suffix != ".png":
        raise ValueError(f"out: {png_path} must end in .png (the PDF is written beside it)")
    png_path.parent.mkdir(parents=True, exist_ok=True)
    pdf_path = png_path.with_suffix(".pdf")
    info = {"notes": result.notes, "facts": result.facts, **(metadata or {})}
    text = json.dumps(info, sort_keys=True, default=float)
    fig = result.fig
    drop_empty_panels(fig)
    if has_faint(fig) and FAINT_NOTE not in result.notes:
        result.notes.append(FAINT_NOTE)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tight_layout may not fit insets; bbox_inches="tight" still applies
        fig.tight_layout()
    add_notes(fig, result.notes)
    tmp_png = png_path.with_name(png_path.name + ".part")
    tmp_pdf = pdf_path.with_name(pdf_path.name + ".part")
    try:
        fig.savefig(tmp_png, format="png", dpi=130, bbox_inches="tight", metadata={"grainflow": text})
        fig.savefig(tmp_pdf, format="pdf", bbox_inches="tight",
                    metadata={"Title": png_path.stem, "Subject": text[:2000], "Creator": "grainflow"})
        os.replace(tmp_pdf, pdf_path)
        os.replace(tmp_png, png_path)
    finally:
        for tmp in (tmp_png, tmp_pdf):
            if tmp.exists():
                tmp.unlink()
        plt.close(fig)
    return png_path, pdf_path


def read_png_info(png_path):
    """The JSON stored by save_figure in a PNG's ``grainflow`` text chunk ({} if none)."""
    from PIL import Image

    with Image.open(png_path) as im:
        text = im.info.get("grainflow")
    return json.loads(text) if text else {}
