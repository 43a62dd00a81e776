"""Outputs written whole or not at all: a temporary name beside the target, renamed on success.

Every writer of the package goes through :func:`atomic_path`, so a killed job
never leaves a half-written result under its final name; :func:`load_netcdf` is
the one reader of a whole netCDF file into memory.
"""

import contextlib
import json
import math
import os
from pathlib import Path

import numpy as np


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success, else remove it.

    Same directory, so ``os.replace`` is atomic; the pid keeps concurrent writers
    apart; the file gets default permissions.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.part")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path, text):
    """Write ``text`` (str) to ``path``, whole or not at all."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def to_jsonable(obj):
    """Nested structure with numpy scalars/arrays turned into JSON types; NaN/inf become None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def write_json(path, data, indent=1):
    """Write ``data`` as JSON (numpy types converted, NaN -> null), whole or not at all."""
    return write_text(path, json.dumps(to_jsonable(data), indent=indent, allow_nan=False) + "\n")


def write_netcdf(path, ds, **to_netcdf_kwargs):
    """Write an xarray.Dataset to netCDF at ``path``, whole or not at all."""
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, **to_netcdf_kwargs)
    return Path(path)


def load_netcdf(path, what="netCDF file"):
    """Read a netCDF file into memory as an xarray.Dataset (the file is closed again);
    FileNotFoundError "``what`` not found: ``path``" if it is absent."""
    import xarray as xr

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{what} not found: {path}")
    with xr.open_dataset(path) as ds:
        return ds.load()
