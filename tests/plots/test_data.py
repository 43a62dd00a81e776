"""Loading files and reading fit constants."""

import json

import pytest
import xarray as xr

from grainflow.plots.data import fit_constant, load_fit, load_inputs


def test_fit_constant_cases():
    fits = {"viscosity": {"constants": {
        "mu_f": {"value": 11.0, "stderr": 0.5, "bootstrap_stderr": 0.7},
        "bad": {"value": None, "stderr": 0.1},
        "nan": {"value": float("nan")},
        "no_err": {"value": 3.0},
    }}}
    assert fit_constant(fits, "viscosity", "mu_f") == (11.0, 0.7)
    assert fit_constant(fits, "viscosity", "bad") is None
    assert fit_constant(fits, "viscosity", "nan") is None
    assert fit_constant(fits, "viscosity", "no_err") == (3.0, None)
    assert fit_constant(fits, "viscosity", "absent") is None
    assert fit_constant(fits, "gnu", "mu_f") is None


def test_a_replica_error_takes_the_place_of_stderr_not_of_the_bootstrap():
    fits = {"q": {"constants": {
        "a": {"value": 2.0, "stderr": 0.5, "bootstrap_stderr": 0.02, "replica_stderr": 0.05, "replicas": 3},
        "b": {"value": 2.0, "stderr": 0.5, "bootstrap_stderr": 0.08, "replica_stderr": 0.05},
        "c": {"value": 2.0, "stderr": 0.5, "bootstrap_stderr": None, "replica_stderr": None},
    }}}
    assert fit_constant(fits, "q", "a") == (2.0, 0.05)
    assert fit_constant(fits, "q", "b") == (2.0, 0.08)
    assert fit_constant(fits, "q", "c") == (2.0, 0.5)


def test_inputs_are_told_apart(synth):
    inp = load_inputs(synth["thin"] + synth["relax"] + synth["deep"], synth["fits"], synth["continuum"])
    assert sorted(inp.thin) == [20, 30, 40]
    assert inp.relax is not None and "P20F10" in inp.deep and "P10V5" in inp.continuum
    assert "thresholds" in inp.fits  # thin_thresholds.json under the workflow's key


def test_bad_files_are_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.nc"):
        load_inputs(reduced=[tmp_path / "nope.nc"])
    bad = tmp_path / "x.json"
    bad.write_text(json.dumps({"name": "x"}))
    with pytest.raises(ValueError, match="constants"):
        load_fit(bad)
    odd = tmp_path / "odd.nc"
    xr.Dataset({"a": ("z", [1.0])}).to_netcdf(odd)
    with pytest.raises(ValueError, match="odd.nc.*dims"):
        load_inputs(reduced=[odd])
