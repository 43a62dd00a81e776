"""Writing reduced files: whole or not at all, every variable with units and long_name."""

import os

import numpy as np


def put_estimate(ds, names, meta, mean, se, blocks, dims, block_dims):
    """Put each field's mean, ``{X}_se`` and ``{X}_blocks`` into ``ds``.

    ``mean``/``se``/``blocks`` map names to arrays with dims ``dims`` and
    ``block_dims``; ``meta`` maps names to (units, long_name).
    """
    for name in names:
        units, long_name = meta[name]
        ds[name] = (dims, mean[name], {"units": units, "long_name": long_name})
        ds[f"{name}_se"] = (dims, se[name], {
            "units": units, "long_name": f"standard error of the mean of: {long_name} (block averaging)"})
        ds[f"{name}_blocks"] = (block_dims, blocks[name], {
            "units": units, "long_name": f"{long_name}: mean over each time block "
            "(blocks longer than the correlation time; NaN padding)"})


def write_dataset(ds, path):
    """Write ``ds`` to netCDF at ``path`` via a temporary name and os.replace."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    tmp = f"{path}.part"
    encoding = {}
    for name, var in ds.variables.items():
        if var.dtype.kind == "f":
            encoding[name] = {"zlib": True, "complevel": 4, "_FillValue": np.nan}
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
