"""Fit outputs: JSON written whole or not at all, NaN as null, code hash of sources."""

import json

import numpy as np
import pytest
import xarray as xr

from grainflow.fit.io import code_hash, open_reduced, parse_params, write_json_atomic, write_netcdf_atomic


def test_json_nan_becomes_null_and_numpy_types_convert(tmp_path):
    out = tmp_path / "a" / "b.json"
    write_json_atomic(out, {"x": np.float64(np.nan), "y": np.arange(3), "z": np.int64(4), "w": np.bool_(True)})
    assert json.loads(out.read_text()) == {"x": None, "y": [0, 1, 2], "z": 4, "w": True}


def test_failed_write_leaves_nothing(tmp_path):
    out = tmp_path / "c.json"
    out.write_text('{"old": 1}')
    with pytest.raises(TypeError):
        write_json_atomic(out, {"bad": object()})
    assert json.loads(out.read_text()) == {"old": 1}
    assert list(tmp_path.iterdir()) == [out]


def test_netcdf_roundtrip_and_missing_file(tmp_path):
    out = tmp_path / "d.nc"
    write_netcdf_atomic(out, xr.Dataset({"v": ("y", np.arange(4.0))}))
    assert open_reduced(out)["v"].values.tolist() == [0, 1, 2, 3]
    with pytest.raises(FileNotFoundError, match="reduced file not found"):
        open_reduced(tmp_path / "none.nc")


def test_code_hash_and_params():
    h = code_hash("fit", "theory")
    assert len(h) == 64 and h == code_hash("theory", "fit") and h != code_hash("fit")
    assert parse_params(None) == {} and parse_params('{"a": 1}') == {"a": 1}
    with pytest.raises(ValueError, match="JSON object"):
        parse_params("[1]")
