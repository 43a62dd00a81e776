"""Arrays out of reduced files (interfaces.md 3) for the fits."""

import numpy as np

from grainflow.fit.common import pressure_of, run_of

__all__ = ["arr", "se", "thin_steps", "deep_bins", "deep_run", "STRESS_UNITS", "RATE_UNITS"]

STRESS_UNITS = "m g / d (force per length)"
RATE_UNITS = "sqrt(g/d)"


def arr(ds, name):
    """Values of variable ``name`` as float array (ValueError naming the file if absent)."""
    if name not in ds:
        raise ValueError(f"{ds.attrs.get('_path', 'reduced file')}: variable {name!r} missing")
    return np.asarray(ds[name].values, dtype=float)


def se(ds, name):
    """Standard error ``{name}_se`` (zeros when the file has none)."""
    key = f"{name}_se"
    if key not in ds:
        return np.zeros(ds[name].shape)
    return np.nan_to_num(np.asarray(ds[key].values, dtype=float), nan=0.0)


def thin_steps(ds):
    """Per-step labels of a thin ramp file: dict P, direction (str array), delta
    (applied_delta), state (flow_state str array)."""
    P = pressure_of(ds, ds.attrs.get("_path"))
    for name in ("direction", "applied_delta", "flow_state"):
        if name not in ds.variables:
            raise ValueError(f"{ds.attrs.get('_path', 'thin file')}: {name!r} missing (interfaces.md 3)")
    return {"P": P, "direction": np.asarray(ds["direction"].values).astype(str),
            "delta": np.asarray(ds["applied_delta"].values, dtype=float),
            "state": np.asarray(ds["flow_state"].values).astype(str)}


def reliable_bins(ds, fields):
    """Mask of the bins of a deep profile where each of ``fields`` has an error from enough
    blocks of its own correlation time (the reduction's ``{X}_se_reliable``): a fit's
    weights and errors then rest on measured errors, not on conservative bounds.  A field
    the file has no flag for (a file reduced before the flags) leaves every bin in."""
    m = np.ones(ds.sizes["y"], bool)
    for name in fields:
        flag = f"{name}_se_reliable"
        if flag in ds:
            m &= np.asarray(ds[flag].values) > 0
    return m


def deep_bins(ds, fields=(), nu_min=0.05):
    """Mask of the bins of a deep profile inside the bed: the file's ``bulk`` flag
    (bins at least bulk_margin from both plates) when present, else nu >= nu_min; with
    ``fields``, only the bins where those fields' errors are reliable (:func:`reliable_bins`)."""
    if "bulk" in ds:
        m = np.asarray(ds["bulk"].values) > 0
    else:
        m = np.nan_to_num(arr(ds, "nu"), nan=0.0) >= nu_min
    return m & reliable_bins(ds, fields)


def deep_run(ds):
    """Run id of a deep reduced file."""
    return run_of(ds, ds.attrs.get("_path"))
