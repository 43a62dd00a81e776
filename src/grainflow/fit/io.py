"""Reading reduced files and writing fit outputs (whole or not at all)."""

import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np

__all__ = ["code_hash", "write_json_atomic", "write_netcdf_atomic", "open_reduced", "to_jsonable",
           "parse_params"]


def code_hash(*subpackages):
    """SHA-256 (first 16 hex digits) of the source files of grainflow subpackages, e.g. "fit", "theory"."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for sub in sorted(subpackages):
        for path in sorted((root / sub).glob("*.py")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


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
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def _tmp_in(path):
    """The output path and a temporary name beside it (same file system, so os.replace is atomic;
    the pid keeps concurrent writers apart; default permissions, unlike mkstemp's 0600)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path, path.with_name(f".{path.name}.{os.getpid()}.part")


def write_json_atomic(path, data):
    """Write ``data`` as JSON (NaN -> null) to a temporary name, then rename onto ``path``."""
    path, tmp = _tmp_in(path)
    try:
        with open(tmp, "w") as f:
            json.dump(to_jsonable(data), f, indent=1, allow_nan=False)
            f.write("\n")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_netcdf_atomic(path, ds):
    """Write an xarray.Dataset to netCDF under a temporary name, then rename onto ``path``."""
    path, tmp = _tmp_in(path)
    try:
        ds.to_netcdf(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def open_reduced(path):
    """Load a reduced netCDF file into memory (FileNotFoundError naming it if absent)."""
    import xarray as xr

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"reduced file not found: {path}")
    with xr.open_dataset(path) as ds:
        return ds.load()


def parse_params(text, name="--params"):
    """A JSON object from the command line (ValueError naming the option if it is not one)."""
    if text is None:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"{name} is not valid JSON: {err}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{name} must be a JSON object, got {type(value).__name__}")
    return value
