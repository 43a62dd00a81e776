"""Reading reduced files and writing fit outputs (whole or not at all)."""

from grainflow.io.atomic import load_netcdf, to_jsonable, write_json, write_netcdf
from grainflow.io.jsonarg import parse_json_object
from grainflow.io.provenance import code_hash as _code_hash

__all__ = ["code_hash", "write_json_atomic", "write_netcdf_atomic", "open_reduced", "to_jsonable",
           "parse_params"]


def code_hash(*subpackages):
    """Hash of the named grainflow subpackages' sources (see grainflow.io.provenance.code_hash)."""
    return _code_hash(subpackages)


write_json_atomic = write_json
write_netcdf_atomic = write_netcdf


def open_reduced(path):
    """Load a reduced netCDF file into memory (FileNotFoundError naming it if absent)."""
    return load_netcdf(path, "reduced file")


def parse_params(text, name="--params"):
    """A JSON object from the command line (ValueError naming the option if it is not one)."""
    return parse_json_object(text, name)
