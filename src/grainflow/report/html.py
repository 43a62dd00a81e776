"""Assemble the report: claims table, figures with captions, decisions, provenance.

One self-contained HTML file (PNGs embedded as base64 data URIs, inline CSS, no
external src/href), plus the claims CSV.
"""

import base64
import csv
import datetime
import json
import math
import os
from pathlib import Path

import netCDF4

from grainflow.io.atomic import write_text
from grainflow.io.provenance import CODE_OF, stage_hash
from grainflow.plots.data import load_inputs
from grainflow.plots.style import read_png_info
from grainflow.report.captions import DECISIONS, PAPER_FINDINGS, VERDICT_RULE
from grainflow.report.causes import load_causes
from grainflow.report.claims import evaluate, threshold_context, write_claims_csv
from grainflow.report.conclusive import CONCLUSIVE_TITLE, conclusive_section, reference_cell, stale_text
from grainflow.report.derived import derived_metrics
from grainflow.report.markup import badge
from grainflow.report.markup import esc as _esc
from grainflow.report.reference import load_references
from grainflow.report.sensitivity import claim_notes, load_lammps_reference, sensitivity_rows

#: the verdicts of the claims table's ``verdict`` column: row colour, badge colour
VERDICTS = ("agree", "disagree", "inconclusive", "not-run")
VERDICT_COLOUR = {"agree": "#dff3df", "disagree": "#f8dada", "inconclusive": "#fbefd0", "not-run": "#efefef"}
#: attributes that record decisions or deviations, collected from every input file
DECISION_ATTRS = ("deviations", "decisions", "warnings")
#: heading of the deep layer's sensitivity table
SENSITIVITY_TITLE = "Deep layer: what the interface width and D depend on"
TIMING_HINTS = ("wall", "cpu", "elapsed", "runtime", "seconds", "time")  # wall-clock and simulated times
DIGITS = 4  #: significant digits of the numbers the report prints (the CSVs keep them all)

CSS = """
body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4;
 overflow-wrap:break-word}
h1{font-size:1.6em}
nav.toc{background:#f6f6f6;border:1px solid #ddd;padding:0.5em 1em;margin:1em 0}
nav.toc ul{margin:0.2em 0;padding-left:1.4em}
nav.toc li{margin:0.1em 0}
.tablewrap{max-width:100%;overflow-x:auto;margin:0.5em 0}
table{border-collapse:collapse;font-size:1em;margin:0}
table.fixed{table-layout:fixed;width:100%}
td,th{border:1px solid #bbb;padding:3px 6px;vertical-align:top;overflow-wrap:break-word}
table.fixed td{overflow-wrap:anywhere}
th{background:#eee;text-align:left}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.id{font-size:0.9em;color:#444}
table.small{font-size:0.9em}
details summary{cursor:pointer}
td details{margin:0}
td details div{margin-top:0.3em;padding:0.3em;background:rgba(255,255,255,0.6);font-size:0.95em}
.badge{display:inline-block;padding:1px 7px;border-radius:9px;color:#fff;font-weight:bold;font-size:0.9em;
 white-space:nowrap}
figure{margin:1.5em 0;border-top:1px solid #ddd;padding-top:0.5em}
figure img{max-width:100%;height:auto}
figcaption{font-size:0.95em}
pre{background:#f6f6f6;padding:0.5em;overflow-x:auto;font-size:0.85em;max-height:30em;white-space:pre-wrap}
.summary span{display:inline-block;padding:2px 8px;margin-right:6px;border-radius:3px}
"""


def _fmt(x, digits=DIGITS):
    """A value as the report prints it: floats (and numeric text) to ``digits`` significant digits."""
    if x == "" or x is None:
        return ""
    if isinstance(x, bool):
        return str(x)
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    if isinstance(x, str):
        try:
            v = float(x)
        except ValueError:
            return x
        return f"{v:.{digits}g}" if any(c in x for c in ".eE") else x
    return str(x)


def _head(name):
    """A column name that may break after its underscores (long study observables)."""
    return _esc(name).replace("_", "_<wbr>")


def _wrap(table_html):
    """A table inside a horizontally scrolling wrapper, so no table widens the page."""
    return f'<div class="tablewrap">{table_html}</div>'


def check_claim_rows(rows):
    """Raise ValueError unless every claims row has a ``verdict`` in VERDICTS and a ``why``."""
    for r in rows:
        for col in ("verdict", "why"):
            if col not in r:
                raise ValueError(f"claims row {r.get('id', '?')!r} has no {col!r} column: the report needs "
                                 f"'verdict' (one of {', '.join(VERDICTS)}) and 'why' beside 'status'")
        if r["verdict"] not in VERDICTS:
            raise ValueError(f"claims row {r.get('id', '?')!r}: verdict = {r['verdict']!r} is not one of "
                             f"{', '.join(VERDICTS)}")


def _ours(r):
    """Our value with its standard error, as printed in the claims table."""
    if r["reproduced"] == "":
        return ""
    unc = r.get("uncertainty", "")
    if unc == "":
        return _esc(_fmt(r["reproduced"]))
    if isinstance(unc, float) and math.isinf(unc):
        return f"{_esc(_fmt(r['reproduced']))} ± ∞"
    return f"{_esc(_fmt(r['reproduced']))} ± {_esc(_fmt(unc, 2))}"


def _claim_details(r):
    """The folded part of a claims row: why, tolerance, protocol, seed spread, status."""
    items = [("why", r.get("why", "")), ("tolerance", r.get("tolerance", "")),
             ("protocol", r.get("protocol", "")), ("seed spread", r.get("seed_spread", "")),
             ("status (pass/fail rule)", r.get("status", ""))]
    return "<br>".join(f"<b>{_esc(k)}:</b> {_esc(_fmt(v))}" for k, v in items if v not in ("", None))


def claims_table(rows, figures=(), reference=None, stale=""):
    """HTML of the compact claims table: id, quantity, paper, ours ± error, verdict; one
    colour per verdict; the why, tolerance and protocol folded in each row's quantity cell.
    Quantities link to their figure when it is in ``figures`` (names).  ``reference``
    (a :class:`grainflow.report.reference.Reference`) adds a column with its verdict and
    value for each claim, marked when ``stale`` (its text) is not empty."""
    check_claim_rows(rows)
    body = []
    for r in rows:
        quantity = _esc(r["quantity"])
        link = (f' <a href="#fig-{_esc(r["figure"])}">[figure]</a>' if r.get("figure") in figures else "")
        details = _claim_details(r)
        cell = (f"<details><summary>{quantity}</summary><div>{details}{link}</div></details>" if details
                else quantity + link)
        body.append(f'<tr id="claim-{_esc(r["id"])}" style="background:{VERDICT_COLOUR[r["verdict"]]}">'
                    f'<td class="id">{_esc(r["id"])}</td><td>{cell}</td>'
                    f'<td class="num">{_esc(_fmt(r["paper"]))}</td><td class="num">{_ours(r)}</td>'
                    f"<td>{badge(r['verdict'])}</td>"
                    + (reference_cell(r["id"], reference, stale) if reference is not None else "") + "</tr>")
    if reference is None:
        head = ("<colgroup><col style='width:19%'><col style='width:47%'><col style='width:9%'>"
                "<col style='width:13%'><col style='width:12%'></colgroup>"
                "<tr><th>id</th><th>quantity (click: why, tolerance, protocol)</th><th>paper</th>"
                "<th>ours ± se</th><th>verdict</th></tr>")
    else:
        head = ("<colgroup><col style='width:17%'><col style='width:37%'><col style='width:8%'>"
                "<col style='width:12%'><col style='width:11%'><col style='width:15%'></colgroup>"
                "<tr><th>id</th><th>quantity (click: why, tolerance, protocol)</th><th>paper</th>"
                f"<th>ours ± se</th><th>verdict</th><th>{_esc(reference.name)} preset (reference/"
                f"{_esc(reference.name)})</th></tr>")
    return _wrap(f"<table class='fixed claims'>{head}{''.join(body)}</table>")


def summary(rows):
    """Counts per verdict, coloured: all claims, then per section."""
    check_claim_rows(rows)
    lines = []
    for label, sel in (("all", rows), ("thin layer", [r for r in rows if r["section"] == "thin"]),
                       ("deep layer", [r for r in rows if r["section"] == "deep"])):
        parts = [f'<span style="background:{VERDICT_COLOUR[v]}">{badge(v)} {sum(r["verdict"] == v for r in sel)}'
                 "</span>" for v in VERDICTS]
        lines.append(f'<p class="summary"><b>{label}</b> ({len(sel)} claims): {"".join(parts)}</p>')
    return "".join(lines)


def _claim_sentence(r):
    if r["reproduced"] == "":
        return f"{r['quantity']}: not computed in this preset (paper: {_fmt(r['paper']) or 'qualitative'})."
    unc = f" ± {_fmt(r['uncertainty'], 2)}" if r["uncertainty"] != "" else ""
    return (f"{r['quantity']}: ours {_fmt(r['reproduced'])}{unc}, paper {_fmt(r['paper'])} "
            f"(tolerance {r['tolerance']}): {r['verdict']}.")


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
        parts.append("<i>Notes:</i> " + _esc(" ".join(info["notes"])))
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
           "<h3>Versions (report step)</h3>" + _wrap("<table class='small'>"
           + "".join(f"<tr><td>{_esc(k)}</td><td>{_esc(v)}</td></tr>" for k, v in vers.items()) + "</table>")]
    try:
        preset = json.loads(preset_text) if preset_text else None
    except json.JSONDecodeError:
        preset = preset_text
    out.append("<h3>Preset and configuration</h3><pre>" + _esc(json.dumps(preset, indent=1, sort_keys=True)) + "</pre>")
    for kind, paths in paths_by_kind.items():
        if not paths:
            continue
        out.append(f"<h3>{_esc(kind.capitalize())} files</h3><div class='tablewrap'><table class='small'><tr><th>file</th><th>seed</th><th>code hash</th>"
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
        out.append("</table></div>")
    if fits:
        out.append("<h3>Fit files</h3><div class='tablewrap'><table class='small'><tr><th>fit</th><th>method</th><th>code hash</th><th>points</th>"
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
        out.append("</table></div>")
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
            cells.append(", ".join(f"{a} = {_fmt(b)}" for a, b in rec.items()) if isinstance(rec, dict) else "")
        rows.append(f"<tr><td>{_esc(preset)}</td>" + "".join(f"<td>{_esc(c)}</td>" for c in cells) + "</tr>")
    head = "<th>preset</th>" + "".join(f"<th>{_esc(k)}</th>" for k in knobs)
    return ("<p>Recommended settings per preset (the cheapest setting within each preset's error budget):</p>"
            + _wrap(f"<table class='small'><tr>{head}</tr>{''.join(rows)}</table>"))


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
            + _wrap(f"<table class='small'><tr>{head}</tr>{body}</table>"))


#: how the study section summarises a knob's CSV (stem -> view): ``summary`` "pivot" (one row
#: per setting, one column per observable, the ``cell`` column in each: rel_error or value)
#: or "cases" (the ``columns`` listed, one row per distinct combination); a caption above
#: the summary and the caption of the knob's figure.  The full CSV is folded below and
#: attached whole.
STUDY_VIEWS = {
    "extremes": {
        "summary": "cases",
        "columns": ["case", "tried", "outcome"],
        "caption": "What was tried at the extremes and what happened: one row per case. outcome is works "
                   "(the numbers are measured), refused: (the engine, the scene checks or the theory refused "
                   "the setting, in its own words) or blow-up: (the engine stopped a run that had started). "
                   "The full table gives, per case and observable, the measured value against its reference "
                   "(the baseline layer for the layer cases, the analytic law for collisions, P/k_n for the "
                   "mean overlap, the analytic limit for the continuum and G(nu)).",
        "figure": "extremes: mean and largest overlap per diameter against P, with the estimate "
                  "P/k_n and the soft-contact limit of the scene checks; rho and nu of every layer "
                  "case that ran",
    },
    "protocol": {"summary": "pivot", "cell": "value",
                 "caption": "Thresholds per protocol variant and seed: value ± standard error."},
}
DEFAULT_VIEW = {"summary": "pivot", "cell": "rel_error",
                "caption": "|relative error| per setting (rows) and observable (columns), against the "
                           "reference of the full table; CPU s: the cost of the setting's runs; outcome: "
                           "where a run did not end ok."}


def _num_or_none(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _outcome_short(text):
    """An outcome cell shortened to its kind ("refused", "blow-up", "warned"); ok and empty stay empty."""
    text = (text or "").strip()
    if text in ("", "ok"):
        return ""
    return text.split(":", 1)[0]


def _pivot_summary(header, rows, cell):
    """One row per setting, one column per observable: ``cell`` (3 significant digits, with
    ± stderr for values), then CPU s and outcome."""
    ix = {c: i for i, c in enumerate(header)}
    if "setting" not in ix or "observable" not in ix:
        return ""
    settings = list(dict.fromkeys(r[ix["setting"]] for r in rows))
    observables = list(dict.fromkeys(r[ix["observable"]] for r in rows))
    grid, cpu, outcome = {}, {}, {}
    for r in rows:
        s, o = r[ix["setting"]], r[ix["observable"]]
        v = _num_or_none(r[ix[cell]]) if cell in ix else None
        if v is not None:
            text = f"{abs(v) if cell == 'rel_error' else v:.3g}"
            se = _num_or_none(r[ix["stderr"]]) if cell == "value" and "stderr" in ix else None
            grid[s, o] = text + (f" ± {se:.2g}" if se is not None else "")
        c = _num_or_none(r[ix["cpu_s"]]) if "cpu_s" in ix else None
        if c is not None:
            cpu[s] = max(cpu.get(s, 0.0), c)
        short = _outcome_short(r[ix["outcome"]]) if "outcome" in ix else ""
        if short:
            outcome.setdefault(s, (short, r[ix["outcome"]]))
    head = "<th>setting</th>" + "".join(f"<th>{_head(o)}</th>" for o in observables) + "<th>CPU s</th><th>outcome</th>"
    body = []
    for s in settings:
        cells = "".join(f'<td class="num">{_esc(grid.get((s, o), ""))}</td>' for o in observables)
        short, full = outcome.get(s, ("", ""))
        body.append(f"<tr><td>{_esc(s)}</td>{cells}<td class='num'>{_esc(f'{cpu[s]:.3g}' if s in cpu else '')}</td>"
                    f"<td title=\"{_esc(full)}\">{_esc(short)}</td></tr>")
    return _wrap(f"<table class='small'><tr>{head}</tr>{''.join(body)}</table>")


def _cases_summary(header, rows, columns):
    """The listed columns, one row per distinct combination (first seen order)."""
    idx = [header.index(c) for c in columns if c in header]
    seen = list(dict.fromkeys(tuple(r[i] for i in idx) for r in rows))
    head = "".join(f"<th>{_esc(header[i])}</th>" for i in idx)
    body = "".join("<tr>" + "".join(f"<td>{_esc(v)}</td>" for v in row) + "</tr>" for row in seen)
    return _wrap(f"<table class='small'><tr>{head}</tr>{body}</table>")


def _full_table(header, rows):
    """Every column and row of a study CSV, numbers to DIGITS significant digits."""
    head = "".join(f"<th>{_head(c)}</th>" for c in header)
    body = "".join("<tr>" + "".join(f"<td>{_esc(_fmt(v))}</td>" for v in r) + "</tr>" for r in rows)
    return _wrap(f"<table class='small'><tr>{head}</tr>{body}</table>")


def _study_table(stem, rows, raw=b""):
    """The summary of a study CSV (header row + rows) through its STUDY_VIEWS entry, the full
    table folded below it, and the CSV itself attached (``raw``: its bytes)."""
    view = {**DEFAULT_VIEW, **STUDY_VIEWS.get(stem, {})}
    header, data = rows[0], rows[1:]
    if view["summary"] == "cases":
        summ = _cases_summary(header, data, view["columns"])
    else:
        summ = _pivot_summary(header, data, view["cell"])
    link = ""
    if raw:
        link = (f' <a download="{_esc(stem)}.csv" href="data:text/csv;base64,'
                f'{base64.b64encode(raw).decode("ascii")}">{_esc(stem)}.csv</a> (every digit).')
    return (f"<p>{_esc(view['caption'])}</p>{summ}"
            f"<details><summary>full table: {len(data)} rows, numbers to {DIGITS} significant digits"
            f"</summary>{_full_table(header, data)}</details><p>Download:{link}</p>")


def _study_png(p):
    data = base64.b64encode(Path(p).read_bytes()).decode("ascii")
    caption = STUDY_VIEWS.get(Path(p).stem, {}).get("figure", f"{Path(p).stem}: cost against error "
                                                   "(Pareto front: no cheaper setting is more accurate)")
    return (f'<figure><img alt="{_esc(Path(p).stem)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{_esc(caption)}</figcaption></figure>")


def _recommendation_block(p, preset):
    data = json.loads(Path(p).read_text())
    return ((preset_comparison(data, preset) if preset else "") + recommendation_table(data)
            + "<details><summary>full recommendation record (JSON)</summary><pre>"
            f"{_esc(json.dumps(data, indent=1, sort_keys=True))}</pre></details>")


def study_parts(paths, preset=None):
    """The study section as [(anchor, title, html)]: the recommendation JSONs first (with,
    given the preset dict, its settings against the recommendation), then one part per knob:
    its figure, the summary of its CSV, the full table folded and the CSV attached."""
    for p in paths:
        if Path(p).suffix not in (".json", ".csv", ".png"):
            raise ValueError(f"study input {p}: suffix {Path(p).suffix!r} not one of .json, .csv, .png")
    parts = []
    for p in sorted(p for p in paths if Path(p).suffix == ".json"):
        parts.append((f"study-{Path(p).stem}", f"{Path(p).stem} (what the study recommends)",
                      _recommendation_block(p, preset)))
    stems = list(dict.fromkeys(Path(p).stem for p in sorted(paths, key=str) if Path(p).suffix != ".json"))
    for stem in stems:
        out = []
        for p in paths:
            if Path(p).stem == stem and Path(p).suffix == ".png":
                out.append(_study_png(p))
        for p in paths:
            if Path(p).stem == stem and Path(p).suffix == ".csv":
                raw = Path(p).read_bytes()
                with open(p, newline="") as fh:
                    rows = list(csv.reader(fh))
                if rows:
                    out.append(_study_table(stem, rows, raw))
        parts.append((f"study-{stem}", stem, "\n".join(out)))
    return parts


def study_section(paths, preset=None):
    """HTML of :func:`study_parts`, one h3 per part."""
    return "\n".join(f"<h3 id='{_esc(a)}'>{_esc(t)}</h3>{h}" for a, t, h in study_parts(paths, preset))


def toc(entries):
    """Table of contents: entries are (anchor, title, [(anchor, title), ...])."""
    items = []
    for anchor, title, subs in entries:
        sub = "".join(f'<li><a href="#{_esc(a)}">{_esc(t)}</a></li>' for a, t in subs)
        items.append(f'<li><a href="#{_esc(anchor)}">{_esc(title)}</a>' + (f"<ul>{sub}</ul>" if sub else "")
                     + "</li>")
    return f"<nav class='toc'><b>Contents</b><ul>{''.join(items)}</ul></nav>"


def _pm(value, se, digits=3):
    """``value +- se`` as the sensitivity table prints it ("" when no value)."""
    if value is None:
        return ""
    return f"{value:.{digits}g}" + (f" &plusmn; {se:.2g}" if se is not None else "")


def _steady_text(flag):
    return "" if flag is None else "steady" if flag else "<b>not steady</b>"


def _D_text(r):
    if r["D_status"] == "determined" and r["D_fit"] is not None:
        text = _pm(r["D_fit"], r["D_se"]) + (f" &plusmn; {r['D_sys']:.2g} (sys)" if r["D_sys"] is not None else "")
        return text + " (determined)"
    if not r["D_status"]:
        return ""
    cliff = f"; cliff at D = {r['D_cliff']:.3g}" if r["D_cliff"] is not None else ""
    return f"undetermined ({_esc(r['D_status'])}{cliff})"


def sensitivity_section(rows, lammps=None):
    """HTML of the deep layer's sensitivity table (rows of
    :func:`grainflow.report.sensitivity.sensitivity_rows`), the LAMMPS reference runs
    beside the run each compares with, and their source sentence."""
    head = ("run", "what it changes", "steady", "&minus;&sigma;<sub>yx</sub> (reading)",
            "interface width, MD [d]", "&rho;<sub>&infin;</sub>", "D_fit &plusmn; stat &plusmn; sys",
            "model width at D_fit [d]", "model width at the paper's D [d]")
    body = []
    for r in rows:
        model = _pm(r["width_model"], None)
        if model and r["D_status"] != "determined" and r["D_shown"] is not None:
            model += f" (at D = {r['D_shown']:.3g}, the last with a fluid layer)"
        sigma = _pm(r["sigma_yx"], r["sigma_yx_se"]) + (f" ({_esc(r['sigma_source'])})" if r["sigma_source"] else "")
        cells = [f"<b>{_esc(r['run'])}</b>" if r["run"] == r["base"] else _esc(r["run"]), _esc(r["what"]),
                 _steady_text(r["steady"]), sigma, _pm(r["width"], r["width_se"]), _pm(r["rho_inf"], None),
                 _D_text(r), model, _pm(r["width_paper"], None)]
        body.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
        for ref in r["lammps"]:
            cells = [f"&nbsp;&nbsp;{_esc(ref['label'])}", f"LAMMPS, compares with {_esc(r['run'])}",
                     _steady_text(ref["steady"]), _pm(*ref["minus_sigma_yx"]) if ref["minus_sigma_yx"] else "",
                     _pm(*ref["interface_width"]) if ref["interface_width"] else "",
                     _pm(*ref["rho_inf"]) if ref["rho_inf"] else "", "", "", ""]
            body.append("<tr class='reference'>" + "".join(f"<td><i>{c}</i></td>" for c in cells) + "</tr>")
    table = ("<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>" + "".join(body) + "</table>")
    intro = ("<p>Each variant of config/deep_variants.tsv beside its base (bold), from the reduced and continuum "
             "files. The interface width is the rise of &rho;/&rho;<sub>&infin;</sub> from 0.25 to 0.75 "
             "(interpolated between bins; its error from the bins' &rho; errors through the local slope); D_fit is "
             "the continuum fit's, undetermined where the best D of the scan lies at a bound or at the cliff where "
             "the model's fluid layer vanishes. In the model D sets the width of the interface, not its position: "
             "compare the MD width with the model's at D_fit and at the paper's D. No parameter here is tuned "
             "toward the paper's values.</p>")
    source = f"<p><i>LAMMPS reference (italic rows):</i> {_esc(lammps['source'])}</p>" if lammps else ""
    return intro + _wrap(table) + source


def _preset_of(preset_text):
    """The preset dict inside the report's --preset JSON ({"preset": ..., "config": ...}), or None."""
    try:
        data = json.loads(preset_text) if preset_text else None
    except json.JSONDecodeError:
        return None
    preset = data.get("preset") if isinstance(data, dict) else None
    return preset if isinstance(preset, dict) else None


def build_report(out_html, out_csv, figures=(), fits=(), continuum=(), reduced=(), trajectories=(), study=(),
                 preset_text="", expected=None, claims=None, sensitivity=None, references=None,
                 reference_config=None, causes=None):
    """Evaluate the claims and write ``out_csv`` and the self-contained ``out_html``.

    figures: PNG paths written by ``grainflow plot``; fits, continuum, reduced,
    trajectories: input paths; study: the speed-accuracy study's CSVs, PNGs and
    recommendation JSON (optional); preset_text: the resolved preset as JSON;
    claims: from :func:`grainflow.report.claims.build_claims` (None: its defaults);
    sensitivity: {"variants": [{run, base, what, overrides}], "reduced": paths,
    "continuum": paths, "lammps": path or None} for the deep sensitivity table (None:
    no table), whose spreads the D claims' ``why`` names; references: the folder of the
    reference results (grainflow.report.reference; None: none shown), reference_config:
    {preset: config hash} of the current config (its stale check); causes: the file of the
    disagreements' measured causes (docs/claim_causes.yaml; None: none).
    Returns the claims rows.
    """
    inp = load_inputs(reduced, fits, continuum, (), expected)
    sens_rows, lammps = [], None
    if sensitivity and sensitivity.get("variants"):
        files = load_inputs(sensitivity.get("reduced", ()), (), sensitivity.get("continuum", ()))
        lammps = load_lammps_reference(sensitivity["lammps"]) if sensitivity.get("lammps") else None
        sens_rows = sensitivity_rows(sensitivity["variants"], files.deep, files.continuum, lammps)
    for p in list(figures) + list(trajectories) + list(study):
        if not Path(p).exists():
            raise FileNotFoundError(f"report input {p} does not exist")
    protocol = [p for p in study if Path(p).name == "protocol.csv"]
    context = threshold_context(protocol[0]) if protocol else {}
    rows = evaluate(inp.fits, inp.continuum, derived_metrics(inp), claims=claims, context=context,
                    notes=claim_notes(sens_rows), causes=load_causes(causes) if causes else None)
    check_claim_rows(rows)
    write_claims_csv(rows, out_csv)
    extra = sensitivity_section(sens_rows, lammps) if sens_rows else ""
    refs = load_references(references) if references else {}
    write_report_html(out_html, rows, figures, inp.fits, continuum, reduced, trajectories, study, preset_text,
                      sensitivity_html=extra, references=refs, reference_config=reference_config)
    return rows


def write_report_html(out_html, rows, figures=(), fits=None, continuum=(), reduced=(), trajectories=(),
                      study=(), preset_text="", sensitivity_html="", references=None, reference_config=None):
    """Write the self-contained report of the evaluated claims ``rows`` (each with ``verdict``
    and ``why``); fits: fit key -> JSON (provenance); sensitivity_html: the deep
    sensitivity table (:func:`sensitivity_section`, "" for none); references: {preset:
    Reference} (the paper preset's, when there, beside each claim; all in the cost-to-conclusive
    section); the other arguments as for :func:`build_report`."""
    check_claim_rows(rows)
    references = references or {}
    code = {stage: stage_hash(stage) for stage in CODE_OF}
    preset = (_preset_of(preset_text) or {}).get("name", "?")
    paper_ref = references.get("paper")
    paper_stale = stale_text(paper_ref, code, reference_config) if paper_ref else ""
    conclusive = conclusive_section(rows, preset, references, code, reference_config)
    title = "grainflow: Volfson, Tsimring &amp; Aranson, PRE 68, 021301 (2003), reproduced"
    prov, recorded = provenance({"trajectory": list(map(str, trajectories)), "reduced": list(map(str, reduced)),
                                 "continuum": list(map(str, continuum))}, fits or {}, preset_text)
    deep_traj = [t for t in trajectories if "/deep/" in str(t).replace(os.sep, "/")]
    decisions = [f"<li><b>{_esc(k)}.</b> {_esc(v)}</li>" for k, v in DECISIONS]
    decisions += [f"<li><b>Material as run.</b> {_esc(s)}.</li>" for s in _material_choices(deep_traj)]
    decisions += [f"<li><b>Recorded in {_esc(f)}.</b> {_esc(t)}</li>" for f, t in recorded + _run_flags(deep_traj)]
    fig_names = [Path(p).stem for p in figures]
    parts = study_parts(study, _preset_of(preset_text)) if study else []
    contents = [("claims", "Claims: paper vs ours", []),
                ("figures", "Figures", [(f"fig-{n}", PAPER_FINDINGS.get(n, (n, ""))[0]) for n in fig_names])]
    if conclusive:
        contents.append(("conclusive", CONCLUSIVE_TITLE, []))
    if sensitivity_html:
        contents.append(("sensitivity", SENSITIVITY_TITLE, []))
    contents.append(("decisions", "Deviations and decisions", []))
    if parts:
        contents.append(("study", "Speed-accuracy study, recommended settings and extremes",
                         [(a, t) for a, t, _ in parts]))
    contents.append(("provenance", "Provenance", []))
    body = [
        f"<h1>{title}</h1>",
        toc(contents),
        "<h2 id='claims'>Claims: paper vs ours</h2>",
        summary(rows),
        f"<details><summary>How the verdict is decided</summary><p>{_esc(VERDICT_RULE)}</p></details>",
        (f"<p>Beside each claim: the verdict of the paper preset's reference results (reference/paper/)"
         + (f", <b>{_esc(paper_stale)}</b>" if paper_stale else ", made by this code and config")
         + ".</p>" if paper_ref else ""),
        claims_table(rows, fig_names, paper_ref, paper_stale),
        "<h2 id='figures'>Figures</h2>",
        *[figure_block(p, rows) for p in figures],
    ]
    if conclusive:
        body += [f"<h2 id='conclusive'>{CONCLUSIVE_TITLE}</h2>", conclusive]
    if sensitivity_html:
        body += [f"<h2 id='sensitivity'>{SENSITIVITY_TITLE}</h2>", sensitivity_html]
    body.append("<h2 id='decisions'>Deviations and decisions</h2><ul>" + "".join(decisions) + "</ul>")
    if parts:
        body += ["<h2 id='study'>Speed-accuracy study, recommended settings and extremes</h2>",
                 "\n".join(f"<h3 id='{_esc(a)}'>{_esc(t)}</h3>{h}" for a, t, h in parts)]
    body.append(prov)
    doc = ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
           "<meta name='viewport' content='width=device-width, initial-scale=1'><title>grainflow report</title>"
           f"<style>{CSS}</style></head><body>" + "\n".join(body) + "</body></html>")
    write_text(out_html, doc)
