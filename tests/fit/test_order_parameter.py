"""Fit of the fluid branch of [FF] to synthetic ramps: recovers rho_*, A, delta_*."""

import json

import numpy as np

from grainflow.fit import order_parameter
from grainflow.fit.driver import check_params, run_fit

from .synthetic import TRUE, make_thin


def test_recovers_the_constants_within_their_uncertainty(thin_files, tmp_path):
    out = tmp_path / "order_parameter.json"
    params = check_params({"n_boot": 30}, order_parameter.PARAMS)
    run_fit("order_parameter", order_parameter.core, thin_files, [], params, order_parameter.METHOD, out,
            groups=order_parameter.GROUPS)
    rec = json.loads(out.read_text())
    for key in ("rho_star", "A", "delta_star"):
        c = rec["constants"][key]
        assert abs(c["value"] - TRUE[key]) < 3 * c["stderr"], (key, c)
        assert 0 < c["stderr"] < 0.05 * TRUE[key]
        assert 0.25 < c["bootstrap_stderr"] / c["stderr"] < 4, (key, c)
    assert rec["n_points"] > 20 and rec["absent"] == []      # this fit reads no deep files
    assert len(rec["residuals"]["rho_minus_fit"]) == rec["n_points"]


def test_fit_starts_away_from_the_paper_values():
    # the paper's start (0.6, 25, 0.26) lies in another basin for these data
    thin = [make_thin(P, seed=k) for k, P in enumerate((20.0, 40.0))]
    v = order_parameter.core(thin, [], {}).values
    assert abs(v["rho_star"].value - TRUE["rho_star"]) < 3 * v["rho_star"].stderr
    noisy = [make_thin(40.0, seed=9, noise=0.2)]
    w = order_parameter.core(noisy, [], {}).values
    assert w["A"].stderr > v["A"].stderr          # noisier data, larger uncertainty
    assert np.isfinite(w["delta_star"].value)
