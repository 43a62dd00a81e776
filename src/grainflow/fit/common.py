"""Shared machinery of the fits: weighted least squares with errors in both
coordinates, the block bootstrap over reduced files, and the JSON record.

Two uncertainties for every fitted constant (interfaces.md 4):

- ``stderr`` from the reduced standard errors: weighted least squares with the
  effective variance s_i^2 = sy_i^2 + (f'(x_i) sx_i)^2 (iterated), covariance
  (J^T J)^-1, scaled by the Birge ratio sqrt(chi2/dof) when that exceeds 1
  (the model does not describe the data within their errors); NaN (null in
  the JSON) for a parameter stopped by a bound or not constrained.  A small floor
  (1e-3 of the largest |y|) is added in quadrature to sy so that a point with
  a zero standard error cannot take all the weight.
- ``bootstrap_stderr``: the fit is repeated on reduced data rebuilt from
  resampled time blocks (:func:`resample`) and the spread of the constant is
  taken.  Selections made from categorical labels (flow_state) are kept fixed.

A constant that one thin ramp alone determines can also have ``replica_stderr``,
from the spread of the fits of each ramp alone (:func:`grainflow.fit.driver.replica_errors`).
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

__all__ = ["FitOut", "TooFewPoints", "skipping", "weighted_fit", "fit_through_origin", "resample", "bootstrap", "median_se", "constant",
           "record", "pressure_of", "pressure_key", "run_of", "SE_FLOOR"]

#: relative floor on y standard errors (see the module docstring)
SE_FLOOR = 1e-3


class TooFewPoints(ValueError):
    """A fit has fewer usable points than parameters."""


class skipping:
    """Context manager: a :class:`TooFewPoints` inside leaves the constant out and
    records why in ``skipped[key]`` (the file is still written; its claim is not-run)."""

    def __init__(self, skipped, key):
        self.skipped, self.key = skipped, key

    def __enter__(self):
        return self

    def __exit__(self, kind, err, tb):
        if kind is not None and issubclass(kind, TooFewPoints):
            self.skipped[self.key] = str(err)
            return True
        return False


@dataclass
class FitOut:
    """Result of :func:`weighted_fit`: params, stderr (Birge-scaled), chi2, dof, birge,
    residuals (model - data at the used points), n (points used), mask (used points)."""
    params: np.ndarray
    stderr: np.ndarray
    chi2: float
    dof: int
    birge: float
    residuals: np.ndarray
    n: int
    mask: np.ndarray = field(repr=False)


def _slope(model, x, p):
    """d model/dx by central differences, falling back to one-sided ones at domain edges."""
    h = 1e-6 * np.maximum(1.0, np.abs(x))
    with np.errstate(all="ignore"):
        f0 = model(x, *p)
        fp, fm = model(x + h, *p), model(x - h, *p)
    d = (fp - fm) / (2 * h)
    d = np.where(np.isfinite(d), d, (f0 - fm) / h)
    d = np.where(np.isfinite(d), d, (fp - f0) / h)
    return np.nan_to_num(d, nan=0.0, posinf=0.0, neginf=0.0)


def weighted_fit(model, x, y, sy, p0, bounds=(-np.inf, np.inf), sx=None, iterations=4, min_points=None):
    """Weighted least squares of y = model(x, *p) with effective variance (module docstring).

    x, y, sy, sx: 1D arrays (non-finite points are dropped); p0: start values;
    bounds: (lower, upper) as for scipy.optimize.least_squares.  Raises
    TooFewPoints when fewer than ``min_points`` (default: the number of
    parameters) usable points remain.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    sy = np.broadcast_to(np.asarray(sy, dtype=float), x.shape)
    sx = np.zeros_like(x) if sx is None else np.broadcast_to(np.asarray(sx, dtype=float), x.shape)
    mask = np.isfinite(x) & np.isfinite(y) & np.isfinite(sy) & np.isfinite(sx)
    p0 = np.asarray(p0, dtype=float)
    n = int(mask.sum())
    if n < max(p0.size, min_points or 0):
        need = max(p0.size, min_points or 0)
        raise TooFewPoints(f"only {n} usable point(s); this fit of {p0.size} parameter(s) needs {need}")
    xm, ym, sxm = x[mask], y[mask], sx[mask]
    floor = SE_FLOOR * max(float(np.max(np.abs(ym))), 1e-12)
    sym = np.sqrt(sy[mask] ** 2 + floor ** 2)
    s = sym
    p = p0
    for i in range(iterations):
        res = least_squares(lambda q: (model(xm, *q) - ym) / s, p, bounds=bounds, x_scale="jac")
        p = res.x
        if not np.any(sxm > 0) or i == iterations - 1:
            break
        s = np.sqrt(sym ** 2 + (_slope(model, xm, p) * sxm) ** 2)
    r = (model(xm, *p) - ym) / s
    chi2 = float(r @ r)
    dof = n - p.size
    J = res.jac
    cov = np.linalg.pinv(J.T @ J)
    birge = math.sqrt(chi2 / dof) if dof > 0 else float("nan")
    scale = max(1.0, birge) if dof > 0 else 1.0
    se = np.sqrt(np.clip(np.diag(cov), 0, None)) * scale
    # a parameter held by a bound, or one the data do not constrain, has no standard error
    free = (res.active_mask == 0) & (np.linalg.norm(J, axis=0) > 1e-12 * max(1.0, np.abs(J).max()))
    se = np.where(free, se, np.nan)
    return FitOut(p, se, chi2, dof, birge, model(xm, *p) - ym, n, mask)


def fit_through_origin(x, y, sy, sx=None):
    """Slope of y = m x (weighted, effective variance); returns FitOut."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y) & (x != 0)
    m0 = float(np.median(y[ok] / x[ok])) if ok.any() else 1.0
    return weighted_fit(lambda x, m: m * x, x, y, sy, [m0], sx=sx, min_points=2)


# ---------------------------------------------------------------------------
# block bootstrap

def _block_names(ds):
    return [v[: -len("_blocks")] for v in ds.data_vars if v.endswith("_blocks") and v[: -len("_blocks")] in ds]


def resample(ds, rng):
    """A copy of a reduced dataset whose means X are rebuilt from resampled time blocks.

    Every X with an ``X_blocks`` variable becomes the nan-mean of blocks drawn
    with replacement.  Thin files (``X_blocks`` over (step, block), NaN-padded):
    each step draws its own blocks among its valid ones (steps are separate time
    windows).  Deep files (over (block, y)): one draw shared by all bins (a block
    is one time window of the whole profile).  Without any ``_blocks`` variable
    the means get Gaussian noise of their ``X_se`` (a parametric bootstrap).
    Attributes with ``{name}_blocks`` variables over ``block`` alone (deep
    plate values) are resampled with the same draw.
    """
    out = ds.copy(deep=False)
    var = out.variables      # new Variable objects sharing data: replacing .values leaves ds untouched
    names = _block_names(ds)
    if not names:
        for v in list(ds.data_vars):
            if f"{v}_se" in ds and not v.endswith("_se"):
                noise = rng.normal(size=ds[v].shape) * np.nan_to_num(ds[f"{v}_se"].values, nan=0.0)
                var[v].values = ds[v].values + noise
        return out
    ref = ds.variables[f"{names[0]}_blocks"]
    if "step" in ref.dims:
        arr = ref.transpose("step", "block").values
        valid = np.isfinite(arr)
        idx = np.full(arr.shape, -1)
        for s in range(arr.shape[0]):
            pos = np.flatnonzero(valid[s])
            if pos.size:
                idx[s, : pos.size] = rng.choice(pos, pos.size)
        take = np.clip(idx, 0, None)
        for name in names:
            blk = ds.variables[f"{name}_blocks"]
            if blk.dims != ("step", "block") or ds.variables[name].dims != ("step",):
                continue
            g = np.take_along_axis(blk.values, take, axis=1)
            g = np.where(idx >= 0, g, np.nan)
            with _quiet():
                var[name].values = np.nanmean(g, axis=1)
        return out
    rows = [d for d in ref.dims if d != "block"]
    a = ref.transpose("block", *rows).values.reshape(ref.sizes["block"], -1)
    pos = np.flatnonzero(np.isfinite(a).any(axis=1))
    draw = rng.choice(pos, pos.size) if pos.size else pos
    for name in names:
        blk = ds.variables[f"{name}_blocks"]
        target = ds.variables[name].dims
        if set(blk.dims) != set(target) | {"block"}:
            continue
        g = blk.transpose("block", *target).values[draw]
        with _quiet():
            var[name].values = np.nanmean(g, axis=0)
    for key in list(ds.attrs):
        if f"{key}_blocks" in ds and ds[f"{key}_blocks"].dims == ("block",):
            vals = ds[f"{key}_blocks"].values
            out.attrs[key] = float(np.nanmean(vals[draw])) if draw.size else float("nan")
    return out


class _quiet:
    def __enter__(self):
        import warnings
        self._w = warnings.catch_warnings()
        self._w.__enter__()
        warnings.simplefilter("ignore", RuntimeWarning)

    def __exit__(self, *exc):
        return self._w.__exit__(*exc)


def bootstrap(estimate, groups, n_boot=200, seed=12345):
    """Bootstrap standard deviations of the constants returned by ``estimate``.

    estimate(groups) -> dict name -> value, where ``groups`` is a list of lists of
    reduced datasets (e.g. [thin, deep]); each replicate resamples every dataset
    (:func:`resample`).  Replicates whose fit fails are skipped.  Returns
    (dict name -> std with ddof = 1, or NaN with fewer than 10 good replicates,
    number of good replicates).
    """
    rng = np.random.default_rng(seed)
    draws = {}
    good = 0
    for _ in range(int(n_boot)):
        groups_b = [[resample(ds, rng) for ds in g] for g in groups]
        try:
            with _quiet():
                vals = estimate(groups_b)
        except (ValueError, RuntimeError, np.linalg.LinAlgError, FloatingPointError):
            continue
        good += 1
        for k, v in vals.items():
            draws.setdefault(k, []).append(np.nan if v is None else float(v))
    out = {}
    for k, v in draws.items():
        v = np.asarray(v, dtype=float)
        v = v[np.isfinite(v)]
        out[k] = float(np.std(v, ddof=1)) if v.size >= 10 else float("nan")
    return out, good


def median_se(values, n_boot=1000, seed=12345):
    """Median of ``values`` and its standard error from resampling the values themselves
    (bootstrap with a fixed seed, so the same values give the same error); NaN se for
    fewer than 3 values."""
    v = np.asarray(values, dtype=float)
    if v.size < 3:
        return float(np.median(v)) if v.size else math.nan, math.nan
    draws = np.random.default_rng(seed).choice(v, (int(n_boot), v.size))
    return float(np.median(v)), float(np.std(np.median(draws, axis=1), ddof=1))


# ---------------------------------------------------------------------------
# records

def constant(value, stderr, bootstrap_stderr, units, description, steady=None, note="", replica=None):
    """One entry of a fit file's ``constants`` (interfaces.md 4); ``steady`` (bool) only
    for a value of one run, which the claims do not judge when it is False; ``note``: why
    (a sentence, e.g. the run ran away), kept only when given; ``replica``: the
    {"stderr", "n", "values"} of :func:`grainflow.fit.driver.replica_errors`, kept as
    ``replica_stderr``, ``replicas`` and ``replica_values`` when given."""
    f = (lambda v: None if v is None or not np.isfinite(v) else float(v))
    out = {"value": f(value), "stderr": f(stderr), "bootstrap_stderr": f(bootstrap_stderr),
           "units": units, "description": description}
    if steady is not None:
        out["steady"] = bool(steady)
    if note:
        out["note"] = note
    if replica:
        out.update(replica_stderr=f(replica["stderr"]), replicas=int(replica["n"]),
                   replica_values=[float(v) for v in replica["values"]])
    return out


def record(name, inputs, code_hash, method, constants, data_range, residuals, n_points, **extra):
    """A whole fit file (interfaces.md 4) as a dict."""
    return {"name": name, "inputs": [str(p) for p in inputs], "code_hash": code_hash, "method": method,
            "constants": constants, "data_range": data_range, "residuals": residuals,
            "n_points": n_points, **extra}


def pressure_of(ds, path=None):
    """Pressure P of a thin reduced file: its ``P`` attribute (read strictly: a file
    without a positive P is an error naming ``path``; the file name is not consulted)."""
    P = ds.attrs.get("P")
    try:
        P = float(P)
    except (TypeError, ValueError):
        P = float("nan")
    if not (np.isfinite(P) and P > 0):
        raise ValueError(f"{path or 'thin file'}: attribute P = {ds.attrs.get('P')!r}: allowed a pressure > 0 "
                         "(every thin reduction writes it)")
    return P


def pressure_key(P):
    """The {P} of constant keys, as in the file names: 40, 22.5."""
    from grainflow.config import fmt_pressure

    return fmt_pressure(P)


def run_of(ds, path=None):
    """Run id of a deep reduced file: its ``run`` attribute, else the file's stem."""
    run = str(ds.attrs.get("run", "") or "")
    if not run and path is not None:
        run = Path(path).stem
    if not run:
        raise ValueError("deep file without a run attribute or file name")
    return run
