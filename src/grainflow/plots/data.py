"""Load the files a figure draws from (interfaces.md sections 2-4) into one bundle.

A preset may run only some pressures and runs, so every loader takes whatever
files exist; figures then draw what is there and say what is missing.
"""

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from grainflow.io.atomic import load_netcdf

#: file stem of a fit JSON -> key used in ``FigureInputs.fits`` (the workflow's FITS keys)
FIT_ALIASES = {"thin_thresholds": "thresholds"}
FIT_KEYS = ("thresholds", "order_parameter", "q_exponents", "viscosity", "gnu", "temperature", "deep_stress")


@dataclass
class FigureInputs:
    """Everything a figure may draw from.

    thin: pressure P (int) -> reduced thin ramp (dim ``step``);
    relax: the reduced relaxation experiment (dims ``branch``, ``time``) or None;
    deep: run id -> reduced deep profiles (dim ``y``);
    fits: fit key (``FIT_KEYS``) -> parsed fit JSON;
    continuum: run id -> continuum solution (dim ``y``);
    trajectories: trajectory paths (for geometry snapshots);
    expected: what the preset asked for, ``{"pressures": [...], "runs": [...]}``,
    so figures can name what is missing.
    """

    thin: dict = field(default_factory=dict)
    relax: object = None
    deep: dict = field(default_factory=dict)
    fits: dict = field(default_factory=dict)
    continuum: dict = field(default_factory=dict)
    trajectories: list = field(default_factory=list)
    expected: dict = field(default_factory=dict)
    sources: list = field(default_factory=list)

    def missing_pressures(self, wanted=None):
        """Pressures that were asked for (or are in ``wanted``) but have no reduced ramp."""
        wanted = wanted if wanted is not None else self.expected.get("pressures", [])
        return [p for p in wanted if int(round(float(p))) not in self.thin]

    def missing_runs(self, wanted=None, have=None):
        """Run ids asked for (or in ``wanted``) without a file in ``have`` (default: deep)."""
        wanted = wanted if wanted is not None else self.expected.get("runs", [])
        have = self.deep if have is None else have
        return [r for r in wanted if r not in have]


def _pressure_of(ds, path):
    from grainflow.config import fmt_pressure, parse_pressure
    from grainflow.fit.common import pressure_of

    return parse_pressure(fmt_pressure(pressure_of(ds, path)))


def load_fit(path):
    """Parse one fit JSON (interfaces.md section 4); returns (key, dict)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"fit file {path} does not exist")
    with open(path) as fh:
        data = json.load(fh)
    if not isinstance(data, dict) or "constants" not in data:
        raise ValueError(f"fit file {path} has no 'constants' object (interfaces.md section 4)")
    return FIT_ALIASES.get(path.stem, path.stem), data


def load_inputs(reduced=(), fits=(), continuum=(), trajectories=(), expected=None):
    """Read reduced, fit, continuum files and list trajectories into a FigureInputs.

    reduced: paths of reduced thin ramps, the relaxation file and deep profiles
    (told apart by their dimensions: ``step``, ``branch``, ``y``).
    """
    inp = FigureInputs(expected=dict(expected or {}))
    for path in reduced:
        ds = load_netcdf(path, "input file")
        inp.sources.append(str(path))
        if "branch" in ds.dims:
            inp.relax = ds
        elif "step" in ds.dims:
            inp.thin[_pressure_of(ds, path)] = ds
        elif "y" in ds.dims:
            inp.deep[str(ds.attrs.get("run", Path(path).stem))] = ds
        else:
            raise ValueError(
                f"reduced file {path} has dims {sorted(ds.dims)}; expected 'step' (thin ramp), "
                "'branch' (relaxation) or 'y' (deep profiles)"
            )
    for path in fits:
        key, data = load_fit(path)
        inp.fits[key] = data
        inp.sources.append(str(path))
    for path in continuum:
        ds = load_netcdf(path, "input file")
        inp.continuum[str(ds.attrs.get("run", Path(path).stem))] = ds
        inp.sources.append(str(path))
    for path in trajectories:
        if not Path(path).exists():
            raise FileNotFoundError(f"trajectory {path} does not exist")
        inp.trajectories.append(Path(path))
        inp.sources.append(str(path))
    inp.thin = dict(sorted(inp.thin.items()))
    return inp


def finite_or_none(x):
    """``x`` as a float if it is a finite number, else None."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def fit_constant(fits, fit_key, const_key):
    """(value, uncertainty) of constant ``const_key`` in fit ``fit_key``, or None.

    The uncertainty is the larger of ``stderr`` and ``bootstrap_stderr`` that is
    finite (None if neither is), except where the constant has a ``replica_stderr``
    (the spread over independent ramps, fit.driver.replica_errors): that measures the
    scatter of realisations directly and takes the place of ``stderr``, whose per-step
    inputs are conservative bounds on short ramp steps.  A missing file, key or a
    non-finite value gives None.
    """
    fit = fits.get(fit_key)
    if fit is None:
        return None
    entry = fit.get("constants", {}).get(const_key)
    if entry is None:
        return None
    if not isinstance(entry, dict):
        value = finite_or_none(entry)
        return None if value is None else (value, None)
    value = finite_or_none(entry.get("value"))
    if value is None:
        return None
    # the spread of independent ramps where there is one, else the fit's own error
    fit_error = finite_or_none(entry.get("replica_stderr"))
    if fit_error is None:
        fit_error = finite_or_none(entry.get("stderr"))
    errs = [e for e in (fit_error, finite_or_none(entry.get("bootstrap_stderr"))) if e is not None]
    return value, (max(errs) if errs else None)


def var(ds, name):
    """(values, standard errors) of variable ``name`` in ``ds`` as float arrays; se may be None."""
    if name not in ds:
        return None, None
    values = ds[name].values.astype(float)
    se = ds[name + "_se"].values.astype(float) if name + "_se" in ds else None
    return values, se
