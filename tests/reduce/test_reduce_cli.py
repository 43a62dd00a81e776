"""``grainflow reduce ...`` end to end: files readable by xarray alone, clear errors."""

import json

import numpy as np
import pytest
import xarray as xr

from grainflow.cli import main
from grainflow.reduce import parse_params

from test_deep import sheared_plate_file
from test_thin import ramp_file

PARAMS = json.dumps({"bin_height": 1.0, "bulk_margin": 1.5, "min_blocks": 8, "chunk_frames": 64})


def check_metadata(ds):
    for name, var in ds.variables.items():
        assert var.attrs.get("units"), f"{name} lacks units"
        assert var.attrs.get("long_name"), f"{name} lacks long_name"


@pytest.mark.parametrize("kind,make", [("deep", sheared_plate_file), ("thin", ramp_file)])
def test_cli_writes_self_describing_files(synth, tmp_path, kind, make):
    traj = make(synth, tmp_path / "in.nc")
    out = tmp_path / "reduced" / f"{kind}.nc"
    assert main(["reduce", kind, "--params", PARAMS, "--traj", traj, "--out", str(out)]) == 0
    with xr.open_dataset(out) as ds:
        check_metadata(ds)
        assert "rho_se" in ds and "sigma_f_yx_blocks" in ds and ds.attrs["code_hash"]
        assert json.loads(ds.attrs["params"])["min_blocks"] == 8
    assert not (tmp_path / "reduced" / f"{kind}.nc.part").exists()


def test_cli_reports_bad_input(synth, tmp_path, capsys):
    traj = sheared_plate_file(synth, tmp_path / "in.nc")
    out = tmp_path / "o.nc"
    assert main(["reduce", "deep", "--params", '{"bin_hieght": 1}', "--traj", traj, "--out", str(out)]) == 1
    assert "bin_hieght" in capsys.readouterr().err
    assert main(["reduce", "deep", "--traj", str(tmp_path / "missing.nc"), "--out", str(out)]) == 1
    assert "does not exist" in capsys.readouterr().err
    # a ramp reduction of a deep file names the missing label
    assert main(["reduce", "thin", "--traj", traj, "--out", str(out)]) == 1
    assert "ramp_step" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("params,field", [
    ({"bin_height": 0}, "bin_height"), ({"min_blocks": 1}, "min_blocks"),
    ({"min_blocks": 2.5}, "min_blocks"), ({"chunk_frames": "64"}, "chunk_frames"),
    ({"bulk_margin": -1}, "bulk_margin"), ({"jam_rate": float("nan")}, "jam_rate"),
    ({"extra": 1}, "extra"), ({"block_factor": True}, "block_factor")])
def test_bad_params_name_field_and_range(params, field):
    with pytest.raises(ValueError, match=field):
        parse_params(params)
    assert parse_params(json.dumps({"min_blocks": 10})).min_blocks == 10
    assert np.isclose(parse_params({}).bin_height, 1.0)


def test_amber_netcdf3_file_reduces_like_netcdf4(synth, tmp_path):
    from grainflow.io import convert_trajectory
    from grainflow.reduce import reduce_deep

    src = sheared_plate_file(synth, tmp_path / "in.nc", nf=40)
    amber = convert_trajectory(src, tmp_path / "amber.nc", format="amber")
    a, b = reduce_deep(src, {"min_blocks": 4}), reduce_deep(amber, {"min_blocks": 4})
    for name in ("nu", "u", "rho", "sigma_yx", "sigma_yy_se", "T"):
        assert np.allclose(a[name], b[name], equal_nan=True)
    assert a.attrs["sigma_yx_plate"] == pytest.approx(b.attrs["sigma_yx_plate"])
