"""Running a fit: load the reduced files, estimate, bootstrap, write the JSON record.

A fit is a *core* function ``core(thin, deep, params) -> Core`` over lists of
reduced datasets (each with its path in ``attrs["_path"]``).  The driver calls
it once on the data (values and standard errors), ``n_boot`` times on
block-resampled data (:func:`grainflow.fit.common.bootstrap`) and, for the
constants a fit names in ``REPLICAS``, once on each thin ramp alone
(:func:`replica_errors`), and writes the file of interfaces.md 4 whole or not at all.
"""

from dataclasses import dataclass, field

import numpy as np

from scipy import stats

from grainflow.fit.common import TooFewPoints, bootstrap, constant, record
from grainflow.fit.io import open_reduced, write_json_atomic
from grainflow.fit.data import deep_run
from grainflow.io.provenance import stage_hash
from grainflow.reduce.steady import is_not_steady

__all__ = ["Core", "Value", "load_group", "run_fit", "replica_errors", "FIT_PARAM_DEFAULTS", "MIN_REPLICAS"]

#: options every fit takes from --params (plus fit-specific ones)
FIT_PARAM_DEFAULTS = {"n_boot": 100, "seed": 12345}


@dataclass
class Value:
    """One constant: value, stderr, units, description; ``boot`` False when a block
    bootstrap has no meaning for it (a threshold read from categorical flow states);
    ``steady`` False when it comes from a run that is not steady (None: not a per-run value);
    ``note``: why it is not steady, when the run says (e.g. it ran away)."""
    value: float
    stderr: float
    units: str
    description: str
    boot: bool = True
    steady: object = None
    note: str = ""


@dataclass
class Core:
    """What a core returns: constants (name -> Value), data_range, residuals, n_points,
    and extra JSON entries."""
    values: dict
    data_range: dict
    residuals: dict
    n_points: object
    extra: dict = field(default_factory=dict)


def load_group(paths):
    """Reduced datasets for ``paths``, each remembering its path in attrs["_path"]."""
    out = []
    for p in paths or []:
        ds = open_reduced(p)
        ds.attrs["_path"] = str(p)
        out.append(ds)
    return out


def steady_runs(deep):
    """(the deep datasets whose ``steady`` attribute does not say not steady, the run ids
    of the others in order): a fit that pools bed bins over runs takes only steady ones."""
    keep = [ds for ds in deep if not is_not_steady(ds.attrs.get("steady"))]
    return keep, [deep_run(ds) for ds in deep if is_not_steady(ds.attrs.get("steady"))]


def check_params(params, allowed):
    """Fill FIT_PARAM_DEFAULTS and ``allowed`` (name -> default); unknown keys are an error."""
    defaults = {**FIT_PARAM_DEFAULTS, **allowed}
    unknown = sorted(set(params) - set(defaults))
    if unknown:
        raise ValueError(f"fit params: unknown key(s) {unknown}; allowed {sorted(defaults)}")
    p = {**defaults, **params}
    n_boot = p["n_boot"]
    if isinstance(n_boot, bool) or int(n_boot) != n_boot or not 0 <= int(n_boot) <= 100000:
        raise ValueError(f"n_boot = {n_boot!r} out of range: an integer in [0, 100000]")
    p["n_boot"] = int(n_boot)
    p["seed"] = int(p["seed"])
    return p


#: fewest independent ramps that give a replica standard error
MIN_REPLICAS = 3


def replica_errors(core, thin, params, names):
    """Standard errors of the constants ``names`` from independent thin ramps.

    Each ramp (reduced thin file, its own preparation and seed) is fitted alone; for a
    constant found in n >= MIN_REPLICAS of them the error of the pooled value is
    sd / sqrt(n) x t_{0.975, n-1} / z_{0.975}: the spread of independent realisations,
    widened by Student's factor so that 2 se keeps its 95 % meaning with few replicas.
    It measures every source of scatter between realisations (preparation, ramp history,
    time noise) without the per-step errors, which are conservative bounds when a ramp
    step holds fewer blocks than ``min_blocks`` (``se_reliable`` = 0).  Returns
    {name: {"stderr", "n", "values"}} for the constants with enough replicas.
    """
    found = {name: [] for name in names}
    if len(thin) < MIN_REPLICAS:
        return {}
    for ds in thin:
        try:
            values = core([ds], [], params).values
        except TooFewPoints:
            continue
        for name in names:
            v = values.get(name)
            if v is not None and np.isfinite(v.value):
                found[name].append(float(v.value))
    out = {}
    for name, vals in found.items():
        n = len(vals)
        if n >= MIN_REPLICAS:
            widen = stats.t.ppf(0.975, n - 1) / stats.norm.ppf(0.975)
            out[name] = {"stderr": float(np.std(vals, ddof=1) / np.sqrt(n) * widen), "n": n, "values": vals}
    return out


def run_fit(name, core, thin_paths, deep_paths, params, method, out, log=None, groups=("thin", "deep"),
            steady_deep_only=False, replicas=()):
    """Fit, bootstrap and write ``out``; returns the record (dict).

    groups: the groups of files the fit reads; those given no files are listed as ``absent``.
    steady_deep_only: leave out the deep files that are not steady (a fit pooling bed bins
    over runs), naming them under ``deep_not_steady``.
    replicas: the thin constants that one ramp alone determines (:func:`replica_errors`).
    """
    thin = load_group(thin_paths)
    deep = load_group(deep_paths)
    left_out = []
    if steady_deep_only:
        deep, left_out = steady_runs(deep)
    base = core(thin, deep, params)
    n_boot = params["n_boot"]
    boot_params = {**params, **base.extra.pop("_boot_params", {})}

    def values_of(groups):
        return {k: v.value for k, v in core(groups[0], groups[1], boot_params).values.items() if v.boot}

    boot, good = bootstrap(values_of, [thin, deep], n_boot, params["seed"]) if n_boot else ({}, 0)
    replica = replica_errors(core, thin, params, replicas) if replicas else {}
    constants = {k: constant(v.value, v.stderr, boot.get(k) if v.boot else None, v.units, v.description,
                             v.steady, v.note, replica.get(k))
                 for k, v in base.values.items()}
    absent = [g for g, data in (("thin", thin), ("deep", deep)) if g in groups and not data and
              not (g == "deep" and left_out)]
    rec = record(name, list(thin_paths or []) + list(deep_paths or []), stage_hash("fit"), method,
                 constants, base.data_range, base.residuals, base.n_points,
                 bootstrap={"n_boot": n_boot, "good_replicates": good, "seed": params["seed"],
                            "scheme": "time blocks resampled with replacement (per ramp step for thin "
                                      "files, shared by all bins for deep files); categorical selections fixed"},
                 absent=absent, params=params, **({"deep_not_steady": left_out} if steady_deep_only else {}),
                 **base.extra)
    write_json_atomic(out, rec)
    if log:
        log(f"fit {name}: {len(constants)} constant(s), {good}/{n_boot} bootstrap replicates -> {out}")
    return rec


def finite_range(a):
    """[min, max] of the finite values of a (None if none)."""
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return [float(a.min()), float(a.max())] if a.size else None
