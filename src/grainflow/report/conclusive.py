"""The report's view of the reference results: the paper-scale verdict beside each claim,
and the cost to conclusive (each claim's verdict and precision at every preset kept in
``reference/``, and a figure of precision against CPU cost per claim family).

Precision is the settling ratio of :func:`grainflow.report.reference.settling_ratio`:
2 se over what the verdict must resolve (at or below 1 the claim is settled by its
precision, whatever the value).
"""

import base64
import io
import math

from grainflow.report.markup import badge as _badge
from grainflow.report.markup import esc as _esc
from grainflow.report.reference import PRESET_ORDER, family_ratios, settling_ratio

CONCLUSIVE_TITLE = "Cost to conclusive: every claim at every preset"


def _ratio_text(x):
    if x is None:
        return ""
    return "2se/tol ∞" if math.isinf(x) else f"2se/tol {x:.2g}"


def stale_text(ref, code, config_hashes):
    """'' for a current reference, else 'stale: ...' naming what changed since it was made."""
    changed = ref.stale(code, (config_hashes or {}).get(ref.name))
    return f"stale: {', '.join(changed)} changed since commit {str(ref.summary.get('commit'))[:10]}" if changed else ""


def reference_cell(row_id, ref, stale=""):
    """The claims table's cell of the reference's verdict and value for claim ``row_id``."""
    r = ref.rows.get(row_id)
    if r is None:
        return "<td></td>"
    value = r.get("reproduced", "")
    unc = r.get("uncertainty", "")
    text = ""
    if value not in ("", None):
        text = f"{float(value):.4g}" + (f" ± {float(unc):.2g}" if unc not in ("", None) else "")
    mark = f' <span title="{_esc(stale)}">(stale)</span>' if stale else ""
    return (f'<td title="{_esc(r.get("why", ""))}">{_badge(r["verdict"])}{mark}<br>'
            f'<span class="num">{_esc(text)}</span></td>')


def _levels(rows, preset, references):
    """[(label, rows as dicts, cost core-hours or None)] of every reference, then this run."""
    out = [(name, list(ref.rows.values()), ref.summary.get("cost", {}).get("core_hours"))
           for name, ref in references.items()]
    own = references.get(preset)
    out.append((f"this run ({preset})", rows, own.summary.get("cost", {}).get("core_hours") if own else None))
    return out


def cost_figure(levels):
    """PNG bytes: median settling ratio per claim family against the preset's core-hours
    (log-log), one line per family; None when fewer than two levels have a cost."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    points = [(label, cost, family_ratios(rows)) for label, rows, cost in levels
              if cost and not label.startswith("this run")]
    if len(points) < 2:
        return None
    families = sorted({f for _, _, fr in points for f in fr})
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for fam in families:
        xs = [cost for _, cost, fr in points if fam in fr]
        ys = [max(fr[fam], 1e-3) for _, _, fr in points if fam in fr]
        ax.plot(xs, ys, marker="o", label=fam)
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.text(min(p[1] for p in points), 0.9, "settled by its precision below", va="top", fontsize=8)
    for label, cost, _ in points:
        ax.annotate(label, (cost, ax.get_ylim()[0]), xytext=(0, 4), textcoords="offset points",
                    fontsize=8, ha="center")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU cost of the preset [core-hours]")
    ax.set_ylabel("median 2 se / tolerance of the family")
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


def conclusive_section(rows, preset, references, code, config_hashes=None):
    """HTML of the cost-to-conclusive section: a table of every claim's verdict and
    settling ratio at each reference preset and in this run, each preset's cost and
    verdict counts, and the figure of :func:`cost_figure`.  '' without references."""
    if not references:
        return ""
    levels = _levels(rows, preset, references)
    head = "".join(f"<th>{_esc(label)}</th>" for label, _, _ in levels)
    cost_row = "".join(f"<td class='num'>{'' if c is None else f'{c:.2f} core-h'}</td>" for _, _, c in levels)
    stale_row = "".join(f"<td>{_esc(stale_text(references[label], code, config_hashes))}</td>"
                        if label in references else "<td></td>" for label, _, _ in levels)
    by_level = [{r["id"]: r for r in lrows} for _, lrows, _ in levels]
    ids = [r["id"] for r in rows] + sorted({i for m in by_level for i in m} - {r["id"] for r in rows})
    body = []
    for cid in ids:
        cells = []
        for m in by_level:
            r = m.get(cid)
            cells.append("<td></td>" if r is None else
                         f"<td>{_badge(r['verdict'])} <span class='num'>{_esc(_ratio_text(settling_ratio(r)))}</span></td>")
        body.append(f"<tr><td class='id'>{_esc(cid)}</td>{''.join(cells)}</tr>")
    table = (f"<div class='tablewrap'><table class='small'><tr><th>claim</th>{head}</tr>"
             f"<tr><td>cost</td>{cost_row}</tr><tr><td>reference state</td>{stale_row}</tr>"
             f"{''.join(body)}</table></div>")
    png = cost_figure(levels)
    fig = ""
    if png is not None:
        data = base64.b64encode(png).decode("ascii")
        fig = (f'<figure><img alt="cost to conclusive" src="data:image/png;base64,{data}"><figcaption>'
               "Median 2 se / tolerance of each claim family (the claims of one figure) against the CPU "
               "cost of the preset that measured it, from the reference results. Below the dashed line "
               "the family's precision settles its claims; a family above it at the paper preset is not "
               "settled by averaging alone.</figcaption></figure>")
    order = ", ".join(n for n in PRESET_ORDER if n in references)
    intro = (f"<p>Each claim's verdict and 2 se / tolerance (for a bound: 2 se / its distance from the bound) "
             f"at the presets kept in <code>reference/</code> ({_esc(order)}) and in this run. The cost is the "
             "sum of the preset's job times (core-hours) recorded by Snakemake when the reference was made.</p>")
    return intro + table + fig
