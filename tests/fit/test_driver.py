"""The fit driver's replica errors: the spread of independent ramps fitted alone."""

import json

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from grainflow.fit import order_parameter, q_exponents
from grainflow.fit.common import TooFewPoints
from grainflow.fit.driver import MIN_REPLICAS, Core, Value, check_params, replica_errors, run_fit

from .synthetic import TRUE, make_thin


def _fake_core(thin, deep, params):
    """A core whose constant c is the mean of the files' attribute c; a file with c = None has
    too few points."""
    cs = [ds.attrs["c"] for ds in thin]
    if any(c is None for c in cs):
        raise TooFewPoints("no points")
    return Core({"c": Value(float(np.mean(cs)), 0.5, "1", "c"), "other": Value(1.0, 0.1, "1", "o")}, {}, {}, len(cs))


def _files(values):
    return [xr.Dataset(attrs={"c": v}) for v in values]


def test_replica_error_is_the_widened_standard_error_of_the_ramps():
    vals = [1.0, 1.3, 0.8, 1.1]
    got = replica_errors(_fake_core, _files(vals), {}, ("c",))
    widen = stats.t.ppf(0.975, 3) / stats.norm.ppf(0.975)
    assert got["c"]["stderr"] == pytest.approx(np.std(vals, ddof=1) / 2 * widen)
    assert got["c"]["n"] == 4 and got["c"]["values"] == vals
    assert "other" not in got  # only the named constants


def test_too_few_replicas_give_no_error():
    assert replica_errors(_fake_core, _files([1.0, 2.0]), {}, ("c",)) == {}
    # a ramp that cannot be fitted alone is no replica: 2 of 3 left
    assert replica_errors(_fake_core, _files([1.0, None, 2.0]), {}, ("c",)) == {}
    assert MIN_REPLICAS == 3


def test_conservative_step_errors_do_not_inflate_the_replica_error(tmp_path):
    """Per-step errors 10x too large (the fallback of steps shorter than min_blocks blocks)
    inflate stderr tenfold but not the spread of the ramps fitted alone."""
    paths, inflated = [], []
    for k, P in enumerate((20.0, 30.0, 40.0, 50.0)):
        ds = make_thin(P, seed=10 + k)
        honest = tmp_path / f"P{P:g}_ramp.nc"
        ds.to_netcdf(honest)
        for name in [v for v in ds.data_vars if v.endswith("_se")]:
            ds[name] = ds[name] * 10.0
        bad = tmp_path / f"P{P:g}_bad.nc"
        ds.to_netcdf(bad)
        paths.append(str(honest))
        inflated.append(str(bad))
    params = check_params({"n_boot": 0}, q_exponents.PARAMS)
    recs = []
    for files, name in ((paths, "honest.json"), (inflated, "inflated.json")):
        run_fit("q_exponents", q_exponents.core, files, [], params, q_exponents.METHOD, tmp_path / name,
                groups=q_exponents.GROUPS, replicas=q_exponents.REPLICAS)
        recs.append(json.loads((tmp_path / name).read_text())["constants"]["alpha_thin"])
    honest, bad = recs
    assert bad["stderr"] > 5 * honest["stderr"]  # (the honest fit's Birge ratio scales it up a little)
    assert bad["replicas"] == honest["replicas"] == 4
    assert bad["replica_stderr"] == pytest.approx(honest["replica_stderr"], rel=0.05)
    assert bad["replica_stderr"] < 0.5 * bad["stderr"]
    assert abs(honest["value"] - TRUE["alpha"]) < 3 * honest["replica_stderr"]


def test_order_parameter_records_its_replicas(thin_files, tmp_path):
    out = tmp_path / "order_parameter.json"
    params = check_params({"n_boot": 0}, order_parameter.PARAMS)
    run_fit("order_parameter", order_parameter.core, thin_files, [], params, order_parameter.METHOD, out,
            groups=order_parameter.GROUPS, replicas=order_parameter.REPLICAS)
    rec = json.loads(out.read_text())
    for key in ("rho_star", "A", "delta_star"):
        c = rec["constants"][key]
        assert c["replicas"] == 3 and len(c["replica_values"]) == 3
        assert abs(c["value"] - TRUE[key]) < 3 * c["replica_stderr"], (key, c)
        assert 0.1 < c["replica_stderr"] / c["stderr"] < 10, (key, c)
    assert "replica_stderr" not in rec["constants"]["rms_residual_P20"]  # one ramp gives one value
