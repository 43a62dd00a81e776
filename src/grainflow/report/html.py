"""Assemble the report: claims table, figures with captions, decisions, provenance.

One self-contained HTML file (PNGs embedded as base64 data URIs, inline CSS, no
external src/href), plus the claims CSV.
"""

import base64
import csv
import datetime
import html
import json
import os
from pathlib import Path

import netCDF4

from grainflow.io.atomic import write_text
from grainflow.plots.data import load_inputs
from grainflow.plots.style import read_png_info
from grainflow.report.captions import DECISIONS, PAPER_FINDINGS, VERDICT_RULE
from grainflow.report.claims import COLUMNS, evaluate, threshold_context, write_claims_csv
from grainflow.report.derived import derived_metrics

STATUS_COLOUR = {"pass": "#c8ecc8", "fail": "#f6c4c4", "not-run": "#e6e6e6"}
#: attributes that record decisions or deviations, collected from every input file
DECISION_ATTRS = ("deviations", "decisions", "warnings")
TIMING_HINTS = ("wall", "cpu", "elapsed", "runtime", "seconds", "time")  # wall-clock and simulated times

CSS = """
body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.35}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}
td,th{border:1px solid #bbb;padding:2px 6px;vertical-align:top}
th{background:#eee}
td.num{text-align:right;font-family:monospace}
figure{margin:1.5em 0;border-top:1px solid #ddd;padding-top:0.5em}
figure img{max-width:100%}
figcaption{font-size:0.9em}
pre{background:#f6f6f6;padding:0.5em;overflow-x:auto;font-size:0.8em;max-height:30em}
.summary span{display:inline-block;padding:2px 8px;margin-right:6px;border-radius:3px}
"""


def _esc(x):
    return html.escape(str(x), quote=True)


def _fmt(x):
    if x == "" or x is None:
        return ""
    if isinstance(x, float):
        return f"{x:.4g}"
    return str(x)


def claims_table(rows, figures=()):
    """HTML of the claims table, one colour per status; quantities link to their figure
    when it is in ``figures`` (names)."""
    head = "".join(f"<th>{_esc(c)}</th>" for c in COLUMNS)
    body = []
    for r in rows:
        cells = []
        for c in COLUMNS:
            cls = ' class="num"' if c in ("paper", "reproduced", "uncertainty", "tolerance") else ""
            text = _esc(_fmt(r[c]))
            if c == "quantity" and r.get("figure") in figures:
                text = f'<a href="#fig-{_esc(r["figure"])}">{text}</a>'
            cells.append(f"<td{cls}>{text}</td>")
        body.append(f'<tr id="claim-{_esc(r["id"])}" style="background:{STATUS_COLOUR[r["status"]]}">'
                    + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def summary(rows):
    """Counts per status, coloured: all claims, then per section."""
    lines = []
    for label, sel in (("all", rows), ("thin layer", [r for r in rows if r["section"] == "thin"]),
                       ("deep layer", [r for r in rows if r["section"] == "deep"])):
        parts = [f'<span style="background:{STATUS_COLOUR[st]}">{st}: {sum(r["status"] == st for r in sel)}</span>'
                 for st in ("pass", "fail", "not-run")]
        lines.append(f'<p class="summary"><b>{label}</b> ({len(sel)} claims): {"".join(parts)}</p>')
    return "".join(lines)


def _claim_sentence(r):
    if r["reproduced"] == "":
        return f"{r['quantity']}: not computed in this preset (paper: {_fmt(r['paper']) or 'qualitative'})."
    unc = f" ± {_fmt(r['uncertainty'])}" if r["uncertainty"] != "" else ""
    return (f"{r['quantity']}: ours {_fmt(r['reproduced'])}{unc}, paper {_fmt(r['paper'])} "
            f"(tolerance {r['tolerance']}) — {r['status']}.")


def _flat_facts(facts, prefix=""):
    out = []
    for k, v in facts.items():
        if isinstance(v, dict):
            out += _flat_facts(v, f"{prefix}{k}.")
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out.append(f"{prefix}{k} = {v:.4g}")
    return out


def figure_block(png, rows):
    """<figure> with the embedded PNG and a caption: the paper's finding, then ours."""
    png = Path(png)
    name = png.stem
    title, finding = PAPER_FINDINGS.get(name, (name, ""))
    info = read_png_info(png)
    data = base64.b64encode(png.read_bytes()).decode("ascii")
    ours = [_claim_sentence(r) for r in rows if r["figure"] == name]
    facts = _flat_facts(info.get("facts", {}))
    parts = [f"<b>{_esc(title)}.</b> <i>Paper:</i> {_esc(finding)}"]
    if ours:
        parts.append("<i>We find:</i> " + " ".join(_esc(s) for s in ours))
    if facts:
        parts.append("<i>Read from the data:</i> " + _esc("; ".join(facts)) + ".")
    if info.get("notes"):
        parts.append("<i>Missing:</i> " + _esc(" ".join(info["notes"])))
    return (f'<figure id="fig-{_esc(name)}"><img alt="{_esc(name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{'<br>'.join(parts)}</figcaption></figure>")


def _nc_attrs(path):
    with netCDF4.Dataset(path) as nc:
        return {k: nc.getncattr(k) for k in nc.ncattrs()}


def _json_or_text(v):
    if isinstance(v, str):
        try:
            return json.loads(v)
        except json.JSONDecodeError:
            return v
    if hasattr(v, "tolist"):
        return v.tolist()
    return v


def provenance(paths_by_kind, fits, preset_text):
    """Provenance section: versions, preset, then every input file's recorded attributes.

    paths_by_kind: {"trajectory": [...], "reduced": [...], "continuum": [...]};
    fits: fit key -> JSON.  Returns (html, recorded decisions as (file, text) pairs).
    """
    from grainflow.io.provenance import versions

    vers = versions()
    try:
        import matplotlib

        vers["matplotlib"] = matplotlib.__version__
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        pass
    recorded = []
    out = ["<h2 id='provenance'>Provenance</h2>",
           f"<p>Report built {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}.</p>",
           "<h3>Versions (report step)</h3><table>"
           + "".join(f"<tr><td>{_esc(k)}</td><td>{_esc(v)}</td></tr>" for k, v in vers.items()) + "</table>"]
    try:
        preset = json.loads(preset_text) if preset_text else None
    except json.JSONDecodeError:
        preset = preset_text
    out.append("<h3>Preset and configuration</h3><pre>" + _esc(json.dumps(preset, indent=1, sort_keys=True)) + "</pre>")
    for kind, paths in paths_by_kind.items():
        if not paths:
            continue
        out.append(f"<h3>{_esc(kind.capitalize())} files</h3><table><tr><th>file</th><th>seed</th><th>code hash</th>"
                   "<th>version</th><th>times</th><th>configuration</th></tr>")
        for p in paths:
            a = _nc_attrs(p)
            for key in DECISION_ATTRS:
                if key in a:
                    recorded.append((str(p), str(a[key])))
            timing = "; ".join(f"{k} = {a[k]}" for k in a if any(h in k.lower() for h in TIMING_HINTS))
            cfg = {k: _json_or_text(a[k]) for k in ("scene", "material", "engine", "config", "params") if k in a}
            out.append(f"<tr><td>{_esc(p)}</td><td>{_esc(a.get('seed', ''))}</td>"
                       f"<td>{_esc(str(a.get('code_hash', ''))[:16])}</td>"
                       f"<td>{_esc(a.get('programVersion', ''))} {_esc(str(a.get('git_commit', ''))[:12])}</td>"
                       f"<td>{_esc(timing)}</td>"
                       f"<td><details><summary>config</summary><pre>{_esc(json.dumps(cfg, indent=1, default=str))}"
                       "</pre></details></td></tr>")
        out.append("</table>")
    if fits:
        out.append("<h3>Fit files</h3><table><tr><th>fit</th><th>method</th><th>code hash</th><th>points</th>"
                   "<th>bootstrap</th><th>absent inputs</th><th>inputs</th></tr>")
        for key, fit in fits.items():
            for dkey in DECISION_ATTRS:
                if fit.get(dkey):
                    recorded.append((f"fits/{key}", json.dumps(fit[dkey])))
            out.append(f"<tr><td>{_esc(key)}</td><td>{_esc(fit.get('method', ''))}</td>"
                       f"<td>{_esc(str(fit.get('code_hash', ''))[:16])}</td>"
                       f"<td>{_esc(_points(fit.get('n_points', '')))}</td>"
                       f"<td>{_esc(_bootstrap(fit.get('bootstrap')))}</td>"
                       f"<td>{_esc(', '.join(map(str, fit.get('absent', []) or [])))}</td>"
                       f"<td>{_esc(', '.join(map(str, fit.get('inputs', []))))}</td></tr>")
        out.append("</table>")
    return "\n".join(out), recorded


def _points(n):
    """n_points of a fit record: a number, or a dict per constant summed."""
    if isinstance(n, dict):
        return str(sum(v for v in n.values() if isinstance(v, (int, float))))
    return str(n)


def _bootstrap(b):
    if not isinstance(b, dict):
        return ""
    return f"{b.get('good_replicates', '?')}/{b.get('n_boot', '?')} replicates, seed {b.get('seed', '?')}"


def _material_choices(trajectories):
    """Sentences on how each deep trajectory's material was configured (e or gamma_n) and resolved."""
    out = []
    for p in trajectories:
        a = _nc_attrs(p)
        scene = _json_or_text(a.get("scene", ""))
        given = scene.get("material", {}) if isinstance(scene, dict) else {}
        resolved = _json_or_text(a.get("material", ""))
        resolved = resolved if isinstance(resolved, dict) else {}
        if given.get("e") is not None:
            how = f"configured by e = {given['e']}"
        elif given.get("gamma_n") is not None:
            how = f"configured by gamma_n = {given['gamma_n']}"
        elif resolved.get("e") is not None:
            how = f"configured by e = {resolved['e']}"
        else:
            continue
        extra = [f"{k} = {resolved[k]:.4g}" for k in ("gamma_n", "e_mean_pair", "t_c_mean_pair")
                 if isinstance(resolved.get(k), (int, float))]
        out.append(f"{Path(p).name}: {how}" + (f" (resolved: {', '.join(extra)})" if extra else ""))
    return out


def _run_flags(paths):
    """(file, text) for runs whose attributes say they did not reach a steady state."""
    out = []
    for p in paths:
        a = _nc_attrs(p)
        if "steady_reached" in a and not int(a["steady_reached"]):
            out.append((str(p), "steady state not reached within the preset's max_time; the profiles average "
                                 "the last window regardless"))
    return out


def recommendation_table(data):
    """Preset x knob table of the ``recommended`` settings in a study recommendation record
    (``per_preset[preset][knob]["recommended"]``); empty if the record has no such entries."""
    per = data.get("per_preset") if isinstance(data, dict) else None
    if not isinstance(per, dict):
        return ""
    knobs = sorted({k for v in per.values() if isinstance(v, dict) for k in v})
    rows = []
    for preset, v in per.items():
        cells = []
        for k in knobs:
            rec = v.get(k, {}).get("recommended") if isinstance(v.get(k), dict) else None
            cells.append(", ".join(f"{a} = {b}" for a, b in rec.items()) if isinstance(rec, dict) else "")
        rows.append(f"<tr><td>{_esc(preset)}</td>" + "".join(f"<td>{_esc(c)}</td>" for c in cells) + "</tr>")
    head = "<th>preset</th>" + "".join(f"<th>{_esc(k)}</th>" for k in knobs)
    return f"<p>Recommended settings per preset:</p><table><tr>{head}</tr>{''.join(rows)}</table>"


def preset_comparison(data, preset):
    """Table: each of this preset's settings against what the study recommends for it."""
    from grainflow.study.recommend import compare_preset

    rows = compare_preset(data, preset)
    if not rows:
        return ""
    cols = ("knob", "setting", "preset", "recommended", "status", "basis")
    head = "".join(f"<th>{_esc(c)}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{_esc(_fmt(r[c]))}</td>" for c in cols) + "</tr>" for r in rows)
    return (f"<p>Settings of the preset run here ({_esc(preset.get('name', '?'))}) against the study's "
            "recommendation for it (follows: equal within 1 %; safer: costs more than the budget needs; "
            "outside: less than the study supports; basis: the measurement the preset cites):</p>"
            f"<table><tr>{head}</tr>{body}</table>")


#: how the study section shows a CSV or PNG of a given stem (others: every column, and
#: "cost against error" under the Pareto plot): a caption above the table, the columns shown
#: (the CSV keeps them all), those printed only where they change within a case, and the
#: caption of the figure
STUDY_VIEWS = {
    "extremes": {
        "caption": "What was tried at the extremes and what happened: one row per case and "
                   "observable. outcome is works (the numbers are measured), refused: (the engine, "
                   "the scene checks or the theory refused the setting, in its own words) or "
                   "blow-up: (the engine stopped a run that had started). reference: the baseline "
                   "layer for the layer cases, the analytic law for collisions, P/k_n for the mean "
                   "overlap, the analytic limit for the continuum and G(nu). Costs and errors: "
                   "extremes.csv.",
        "columns": ["case", "tried", "outcome", "warnings", "state", "observable", "units",
                    "value", "reference"],
        "once": ["case", "tried", "outcome", "warnings", "state"],
        "digits": {"value": 4, "reference": 4},
        "figure": "extremes: mean and largest overlap per diameter against P, with the estimate "
                  "P/k_n and the soft-contact limit of the scene checks; rho and nu of every layer "
                  "case that ran",
    },
}


def _study_cell(text, digits):
    """A CSV cell, numbers rounded to ``digits`` significant digits (None: as written)."""
    if digits is None:
        return text
    try:
        return f"{float(text):.{digits}g}" if text else text
    except ValueError:
        return text


def _study_table(stem, rows):
    """HTML table of a study CSV (header row + rows), through its STUDY_VIEWS entry if any:
    a ``once`` column is printed where it changes within a case (the first column)."""
    view = STUDY_VIEWS.get(stem, {})
    header = rows[0]
    cols = [header.index(c) for c in view.get("columns", header) if c in header]
    once = {header.index(c) for c in view.get("once", ()) if c in header}
    digits = {header.index(c): n for c, n in view.get("digits", {}).items() if c in header}
    key = cols[0] if cols else 0
    head = "".join(f"<th>{_esc(header[i])}</th>" for i in cols)
    body, last = [], None
    for r in rows[1:]:
        new = last is None or r[key] != last[key]
        cells = [_esc(_study_cell(r[i], digits.get(i))) if new or i not in once or r[i] != last[i]
                 else "" for i in cols]
        last = r
        body.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    caption = f"<p>{_esc(view['caption'])}</p>" if "caption" in view else ""
    return f"<h3>{_esc(stem)}</h3>{caption}<table><tr>{head}</tr>{''.join(body)}</table>"


def study_section(paths, preset=None):
    """The speed-accuracy study: recommendation JSONs as text (and, given the preset
    dict, its settings against the recommendation), CSVs as tables, PNGs embedded."""
    out = []
    for p in sorted(paths, key=lambda q: (Path(q).suffix != ".json", str(q))):
        p = Path(p)
        if p.suffix == ".json":
            data = json.loads(p.read_text())
            out.append(f"<h3>{_esc(p.stem)}</h3>" + recommendation_table(data)
                       + (preset_comparison(data, preset) if preset else "")
                       + f"<details><summary>full record</summary><pre>"
                       f"{_esc(json.dumps(data, indent=1, sort_keys=True))}</pre></details>")
        elif p.suffix == ".csv":
            with open(p, newline="") as fh:
                rows = list(csv.reader(fh))
            if rows:
                out.append(_study_table(p.stem, rows))
        elif p.suffix == ".png":
            data = base64.b64encode(p.read_bytes()).decode("ascii")
            caption = STUDY_VIEWS.get(p.stem, {}).get("figure", f"{p.stem}: cost against error")
            out.append(f'<figure><img alt="{_esc(p.stem)}" src="data:image/png;base64,{data}">'
                       f"<figcaption>{_esc(caption)}</figcaption></figure>")
        else:
            raise ValueError(f"study input {p}: suffix {p.suffix!r} not one of .json, .csv, .png")
    return "\n".join(out)


def _preset_of(preset_text):
    """The preset dict inside the report's --preset JSON ({"preset": ..., "config": ...}), or None."""
    try:
        data = json.loads(preset_text) if preset_text else None
    except json.JSONDecodeError:
        return None
    preset = data.get("preset") if isinstance(data, dict) else None
    return preset if isinstance(preset, dict) else None


def build_report(out_html, out_csv, figures=(), fits=(), continuum=(), reduced=(), trajectories=(), study=(),
                 preset_text="", expected=None, claims=None):
    """Evaluate the claims and write ``out_csv`` and the self-contained ``out_html``.

    figures: PNG paths written by ``grainflow plot``; fits, continuum, reduced,
    trajectories: input paths; study: the speed-accuracy study's CSVs, PNGs and
    recommendation JSON (optional); preset_text: the resolved preset as JSON;
    claims: from :func:`grainflow.report.claims.build_claims` (None: its defaults).
    Returns the claims rows.
    """
    inp = load_inputs(reduced, fits, continuum, (), expected)
    for p in list(figures) + list(trajectories) + list(study):
        if not Path(p).exists():
            raise FileNotFoundError(f"report input {p} does not exist")
    protocol = [p for p in study if Path(p).name == "protocol.csv"]
    context = threshold_context(protocol[0]) if protocol else {}
    rows = evaluate(inp.fits, inp.continuum, derived_metrics(inp), claims=claims, context=context)
    write_claims_csv(rows, out_csv)
    title = "grainflow: Volfson, Tsimring &amp; Aranson, PRE 68, 021301 (2003), reproduced"
    prov, recorded = provenance({"trajectory": list(map(str, trajectories)), "reduced": list(map(str, reduced)),
                                 "continuum": list(map(str, continuum))}, inp.fits, preset_text)
    deep_traj = [t for t in trajectories if "/deep/" in str(t).replace(os.sep, "/")]
    decisions = [f"<li><b>{_esc(k)}.</b> {_esc(v)}</li>" for k, v in DECISIONS]
    decisions += [f"<li><b>Material as run.</b> {_esc(s)}.</li>" for s in _material_choices(deep_traj)]
    decisions += [f"<li><b>Recorded in {_esc(f)}.</b> {_esc(t)}</li>" for f, t in recorded + _run_flags(deep_traj)]
    body = [
        f"<h1>{title}</h1>",
        "<h2 id='claims'>Claims: paper vs ours</h2>",
        summary(rows),
        f"<p>{_esc(VERDICT_RULE)}</p>",
        claims_table(rows, [Path(p).stem for p in figures]),
        "<h2 id='figures'>Figures</h2>",
        *[figure_block(p, rows) for p in figures],
        "<h2 id='decisions'>Deviations and decisions</h2><ul>" + "".join(decisions) + "</ul>",
    ]
    if study:
        body += ["<h2 id='study'>Speed-accuracy study, recommended settings and extremes</h2>",
                 study_section(study, _preset_of(preset_text))]
    body.append(prov)
    doc = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>grainflow report</title>"
           f"<style>{CSS}</style></head><body>" + "\n".join(body) + "</body></html>")
    write_text(out_html, doc)
    return rows
