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


def errorbar(ax, x, y, yerr=None, xerr=None, **kw):
    """ax.errorbar on finite points only; standard errors may be None or contain NaN."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)

    def _err(e):
        if e is None:
            return None
        e = np.nan_to_num(np.abs(np.asarray(e, dtype=float))[ok], nan=0.0)
        return e if np.any(e > 0) else None

    kw.setdefault("fmt", "o")
    kw.setdefault("ms", 4)
    kw.setdefault("capsize", 2)
    kw.setdefault("elinewidth", 0.8)
    return ax.errorbar(x[ok], y[ok], yerr=_err(yerr), xerr=_err(xerr), **kw)


def no_data(ax, text):
    """Mark an empty panel: it says what is missing instead of drawing anything."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=9,
            color="0.35", wrap=True)


def add_notes(fig, notes):
    """Print the notes (missing data) along the bottom edge of the figure."""
    if notes:
        fig.text(0.01, 0.005, "\n".join(notes), fontsize=7, color="0.3", va="bottom", ha="left")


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
