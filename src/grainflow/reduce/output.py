"""Writing reduced files: whole or not at all, every variable with units and long_name."""


import numpy as np

from grainflow.io.atomic import write_netcdf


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
    """Write ``ds`` to compressed netCDF at ``path``, whole or not at all."""
    encoding = {name: {"zlib": True, "complevel": 4, "_FillValue": np.nan}
                for name, var in ds.variables.items() if var.dtype.kind == "f"}
    write_netcdf(path, ds, engine="netcdf4", encoding=encoding)
    return path
