"""The deep layer's sensitivity set, from the files: what the interface width and D depend on.

Each variant of the deep variants table (config/deep_variants.tsv) that the study runs
stands beside its base, a Table 1 run: the MD interface width (rho / rho_inf from 0.75 up
to 0.25, :func:`grainflow.fit.continuum.md_interface_width`) and rho_inf of its reduced
file; D_fit with its status, statistical and systematic errors and the model's interface
width (at D_fit; at D_shown, the largest scanned D that keeps a fluid layer, when D is
undetermined) from its continuum file; -sigma_yx (the reduced file's sigma_yx_best and
which reading it is) and whether the run is steady.  The LAMMPS numbers of
docs/lammps_reference.yaml stand beside the run each compares with: they are an
independent code's measurements, not the paper's.
"""

import yaml

from grainflow.fit.continuum import interface_width, md_interface_width
from grainflow.plots.data import finite_or_none
from grainflow.reduce.steady import is_not_steady

#: keys of one LAMMPS reference run
LAMMPS_KEYS = ("label", "compares_with", "minus_sigma_yx", "interface_width", "rho_inf", "steady")


def _value_se(value, where):
    """A reference number as (value, se or None); None when absent."""
    if value is None:
        return None
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value), None
    if (isinstance(value, list) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        return float(value[0]), float(value[1])
    raise ValueError(f"{where} = {value!r}: allowed a number or [value, standard error]")


def load_lammps_reference(path):
    """The LAMMPS reference runs of ``path`` (docs/lammps_reference.yaml) as
    {"source": text, "runs": [{label, compares_with, minus_sigma_yx, interface_width,
    rho_inf, steady}]}, numbers as (value, se or None).  Raises ValueError, one line,
    naming the file and the field."""
    with open(path) as fh:
        data = yaml.safe_load(fh)
    if not (isinstance(data, dict) and isinstance(data.get("source"), str) and isinstance(data.get("runs"), list)):
        raise ValueError(f"{path}: allowed a mapping with source (text) and runs (a list)")
    runs = []
    for i, run in enumerate(data["runs"]):
        at = f"{path} runs.{i}"
        if not isinstance(run, dict):
            raise ValueError(f"{at} = {run!r}: allowed a mapping with keys {', '.join(LAMMPS_KEYS)}")
        unknown = sorted(set(run) - set(LAMMPS_KEYS))
        if unknown:
            raise ValueError(f"{at}: unknown key {unknown[0]}: allowed {', '.join(LAMMPS_KEYS)}")
        for key in ("label", "compares_with"):
            if not (isinstance(run.get(key), str) and run[key]):
                raise ValueError(f"{at}.{key} is missing: allowed non-empty text")
        entry = {"label": run["label"], "compares_with": run["compares_with"], "steady": run.get("steady")}
        for key in ("minus_sigma_yx", "interface_width", "rho_inf"):
            entry[key] = _value_se(run.get(key), f"{at}.{key}")
        runs.append(entry)
    return {"source": " ".join(data["source"].split()), "runs": runs}


def _flag(value):
    """A ``steady`` attribute as True / False, None when absent."""
    return None if value is None else not is_not_steady(value)


def _width(ds, name):
    got = interface_width(ds["y"].values, ds[name].values) if name in ds else None
    return None if got is None else got[0]


def run_row(run, reduced=None, continuum=None):
    """The numbers of one run of the sensitivity set, from its reduced and continuum
    Datasets (either may be None): a dict with width, width_se, rho_inf, sigma_yx
    (-sigma_yx_best), sigma_yx_se, sigma_source, steady, D_fit, D_se, D_sys, D_status,
    D_cliff, D_shown, width_model (at D_fit, or D_shown when undetermined) and
    width_paper (at the paper's D); None where a file gives no value."""
    row = {"run": run, "width": None, "width_se": None, "rho_inf": None, "sigma_yx": None,
           "sigma_yx_se": None, "sigma_source": "", "steady": None, "D_fit": None, "D_se": None,
           "D_sys": None, "D_status": "", "D_cliff": None, "D_shown": None, "width_model": None,
           "width_paper": None}
    if reduced is not None:
        got = md_interface_width(reduced)
        if got is not None:
            row.update(width=got[0], width_se=finite_or_none(got[1]), rho_inf=got[2])
        a = reduced.attrs
        best = finite_or_none(a.get("sigma_yx_best"))
        row.update(sigma_yx=None if best is None else -best, sigma_yx_se=finite_or_none(a.get("sigma_yx_best_se")),
                   sigma_source=str(a.get("sigma_yx_best_source", "")), steady=_flag(a.get("steady")))
    if continuum is not None:
        a = continuum.attrs
        row.update({key: finite_or_none(a.get(attr)) for key, attr in (
            ("D_fit", "D_fit"), ("D_se", "D_fit_se"), ("D_sys", "D_fit_sys"), ("D_cliff", "D_cliff"),
            ("D_shown", "D_shown"))})
        row.update(D_status=str(a.get("D_fit_status", "")), width_model=_width(continuum, "rho"),
                   width_paper=_width(continuum, "rho_paper"))
        if row["steady"] is None:
            row["steady"] = _flag(a.get("steady"))
    return row


def sensitivity_rows(variants, reduced, continuum, lammps=None):
    """The sensitivity table: for each base, its row, then its variants' rows.

    variants: [{run, base, what, overrides}] (the report's --params ``sensitivity``);
    reduced, continuum: run -> Dataset (a run without files gets a row of None);
    lammps: :func:`load_lammps_reference` or None.  Each row is :func:`run_row` plus
    ``base`` (its own id for a base), ``what``, ``overrides`` and ``lammps`` (the
    reference runs that compare with it).
    """
    refs = (lammps or {}).get("runs", [])
    rows = []
    for base in dict.fromkeys(v["base"] for v in variants):
        members = [{"run": base, "base": base, "what": "the Table 1 run as this preset runs it", "overrides": {}}]
        members += [v for v in variants if v["base"] == base]
        for v in members:
            row = run_row(v["run"], reduced.get(v["run"]), continuum.get(v["run"]))
            row.update(base=base, what=v["what"], overrides=v.get("overrides", {}),
                       lammps=[r for r in refs if r["compares_with"] == v["run"]])
            rows.append(row)
    return rows


def _span(values, unit=""):
    lo, hi = min(values), max(values)
    return f"{lo:.3g}{unit}" if f"{lo:.3g}" == f"{hi:.3g}" else f"{lo:.3g}-{hi:.3g}{unit}"


def claim_notes(rows):
    """{claim id: sentence} for the D claims (``deep.D_<base>``) of the bases that have
    variants: the base's interface width, the spread over its sensitivity set, where
    D_fit is determined, and the LAMMPS widths beside them."""
    notes = {}
    for base in dict.fromkeys(r["base"] for r in rows):
        group = [r for r in rows if r["base"] == base]
        if len(group) < 2:
            continue
        own = next(r for r in group if r["run"] == base)
        widths = [r["width"] for r in group if r["width"] is not None]
        parts = []
        if widths:
            here = f"{own['width']:.3g} d ({base})" if own["width"] is not None else f"none in {base}"
            parts.append(f"interface width {here}, {_span(widths, ' d')} over the sensitivity set "
                         f"({len(widths)} of {len(group)} runs)")
        D = [r["D_fit"] for r in group if r["D_status"] == "determined" and r["D_fit"] is not None]
        parts.append(f"D_fit {_span(D)} where determined ({len(D)} of {len(group)})" if D
                     else f"D_fit undetermined in all {len(group)} runs of the set")
        ref = [x["interface_width"][0] for r in group for x in r["lammps"] if x["interface_width"]]
        if ref:
            parts.append(f"LAMMPS {_span(ref, ' d')}")
        notes[f"deep.D_{base}"] = "; ".join(parts)
    return notes
