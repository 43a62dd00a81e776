"""The continuum model against a deep run: the D fit on synthetic reduced files
(recovery within its error, the plateau, the cliff, the objectives) and the CLI."""

import json

import numpy as np
import pytest
import xarray as xr

from grainflow.fit import continuum as fc
from grainflow.theory import continuum as ct
from grainflow.theory import spectral as sp
from grainflow.fit.continuum_cli import register

from .cli_helpers import dispatcher


main = dispatcher(register)


def synthetic_deep(D_true=3.0, rho_se=0.02, seed=1, P_e=10.0, sigma_yx=-5.0, nbed=60, plateau=1.0, steady=1):
    """A reduced deep file (interfaces.md 3) whose rho(y) is ``plateau`` times the model's at
    D_true plus noise."""
    rng = np.random.default_rng(seed)
    h = 1.0
    y = np.arange(nbed + 4) * h + 0.5           # 4 empty bins above the bed (plate region)
    nu = np.where(np.arange(y.size) < nbed, 0.8, 0.0)
    bed = y[:nbed]
    params = fc.check_continuum_params({"run": "P10V5", "sigma_yx": abs(sigma_yx)})
    N = params["modes"]
    nodes = sp.cosine_grid(nbed * h, N)
    syy = P_e + ct.mass_above(bed, nu[:nbed], nodes, nbed * h)
    rho_nodes, _ = ct.solve_stationary(abs(sigma_yx) / syy, nbed * h, D_true, tol=1e-10)
    rho = sp.evaluate(sp.coefficients(rho_nodes), bed, nbed * h)
    u = ct.velocity_profile(rho_nodes, bed, nbed * h, sigma_yx)
    rho_md = np.full(y.size, np.nan)
    u_md = np.full(y.size, np.nan)
    rho_md[:nbed] = np.clip(plateau * rho + rng.normal(0, rho_se, nbed), 0, 1)
    u_md[:nbed] = u
    ds = xr.Dataset({"nu": ("y", nu), "rho": ("y", rho_md), "rho_se": ("y", np.full(y.size, rho_se)),
                     "u": ("y", u_md), "u_se": ("y", np.full(y.size, 0.01))},
                    coords={"y": y}, attrs={"run": "P10V5", "P_e": P_e, "V": 5.0,
                                           "sigma_yx_plate": sigma_yx, "sigma_yx_plate_se": 0.1,
                                           "sigma_yx_best": sigma_yx, "sigma_yx_best_source": "plate",
                                           "y_bottom_surface": float("nan"), "y_top_surface": float("nan"),
                                           "steady": steady})
    return ds


def test_deep_run_recovers_D_within_its_uncertainty():
    D_true = 3.0
    hits = 0
    for seed in range(3):
        out = fc.solve_deep_run(synthetic_deep(D_true, seed=seed),
                                {"run": "P10V5", "D_paper": 1.0, "convergence_study": seed == 0})
        z = abs(out.attrs["D_fit"] - D_true) / out.attrs["D_fit_se"]
        hits += z < 2
        assert z < 4, (out.attrs["D_fit"], out.attrs["D_fit_se"])
        assert 0.01 < out.attrs["D_fit_se"] / D_true < 0.5
        assert out.attrs["rho_rms_fit"] < out.attrs["rho_rms_paper"]
        assert out.attrs["rho_rms_fit"] == pytest.approx(0.02, rel=0.4)
        assert out.attrs["D_fit_status"] == "determined" and out.attrs["steady"] == 1
    assert hits >= 2
    study = json.loads(fc.solve_deep_run(synthetic_deep(D_true), {"run": "P10V5"}).attrs["convergence_modes"])
    assert study["max_abs_diff"][1][1] < study["max_abs_diff"][0][1]


def test_unconverged_solves_are_kept_out_of_the_D_search():
    # max_time so short that the smallest D values cannot settle: the search avoids them
    out = fc.solve_deep_run(synthetic_deep(3.0), {"run": "P10V5", "dt": 1.0, "max_time": 400.0,
                                                  "convergence_study": False})
    assert json.loads(out.attrs["D_fit_failed_solves"])
    assert out.attrs["D_fit"] == pytest.approx(3.0, rel=0.3)


def test_deep_params_validation():
    with pytest.raises(ValueError, match="unknown key"):
        fc.check_continuum_params({"run": "P10V5", "Dpaper": 1})
    with pytest.raises(ValueError, match="modes"):
        fc.check_continuum_params({"run": "P10V5", "modes": 3})
    with pytest.raises(ValueError, match="does not match"):
        fc.solve_deep_run(synthetic_deep(), {"run": "P50V5"})


def test_cli_continuum_solve(tmp_path):
    red = tmp_path / "P10V5.nc"
    synthetic_deep().to_netcdf(red)
    out = tmp_path / "continuum" / "P10V5.nc"
    # the keys the workflow's solve_continuum rule passes
    params = json.dumps({"run": "P10V5", "sigma_yx": 5.0, "P_e": 10.0, "D_paper": 1.0, "rho_star": 0.6,
                         "A": 25.0, "delta_star": 0.26, "q_exponent": 2.5, "mu_f": 12.0, "modes": 32,
                         "dt": 0.05, "tol": 1e-6, "max_time": 1000.0, "convergence_study": False})
    assert main(["continuum", "solve", "--params", params, "--reduced", str(red), "--out", str(out)]) == 0
    with xr.open_dataset(out) as ds:
        for key in ("D_fit", "D_fit_se", "D_paper", "rho_rms_fit", "rho_rms_paper", "u_rms_fit",
                    "u_rms_paper", "code_hash"):
            assert key in ds.attrs
        assert {"rho", "u", "rho_md", "u_md", "rho_paper", "u_paper"} <= set(ds.data_vars)
        assert ds["u"].attrs["units"]
    assert main(["continuum", "solve", "--params", "{bad", "--reduced", str(red), "--out", str(out)]) == 1
    assert main(["continuum", "solve", "--params", params, "--reduced", str(tmp_path / "no.nc"),
                 "--out", str(out)]) == 1


def test_a_plateau_below_one_does_not_bias_D():
    """MD rho saturating at 0.95 (the model's solid is 1): the fit compares rho / rho_inf."""
    out = fc.solve_deep_run(synthetic_deep(3.0, plateau=0.95, steady=0), {"run": "P10V5", "convergence_study": False})
    assert out.attrs["rho_inf"] == pytest.approx(0.95, abs=0.01)
    assert abs(out.attrs["D_fit"] - 3.0) < 4 * out.attrs["D_fit_se"]
    assert out.attrs["steady"] == 0  # carried over from the reduced file
    by = json.loads(out.attrs["D_by_objective"])
    assert set(by) == {"rho", "u", "both"} and all(v["status"] == "determined" for v in by.values())
    assert out.attrs["D_fit_sys"] >= 0


def test_a_minimum_at_the_cliff_is_undetermined():
    """A bed whose data want more diffusion than the fluid layer survives: no D is a value."""
    ds = synthetic_deep(3.0)
    # all solid: the best model is the one with the least fluid, right below the cliff
    ds["rho"].values[np.isfinite(ds["rho"].values)] = 1.0
    out = fc.solve_deep_run(ds, {"run": "P10V5", "convergence_study": False, "D_grid": 15})
    assert out.attrs["D_fit_status"] in ("at cliff", "at bound")
    assert np.isnan(out.attrs["D_fit"]) and out.attrs["D_fit_at_bound"] == 1
    assert np.isfinite(out.attrs["D_shown"])
    scan = json.loads(out.attrs["D_scan"])["rho"]
    assert len(scan) == 15 and any(not g[2] for g in scan) == np.isfinite(out.attrs["D_cliff"])


def test_scan_reports_each_status():
    bounds, n = (0.01, 100.0), 13
    # a parabola in log10 D with its minimum at D = 1
    S = lambda D: (np.log10(D)) ** 2 + 0.01
    assert fc.scan_diffusion(S, lambda D: True, bounds, n, 50)["status"] == "determined"
    r = fc.scan_diffusion(S, lambda D: True, bounds, n, 50)
    assert r["D"] == pytest.approx(1.0, rel=0.01) and r["D_se"] > 0
    assert fc.scan_diffusion(S, lambda D: D < 1.5, bounds, n, 50)["status"] == "at cliff"
    assert fc.scan_diffusion(lambda D: D, lambda D: True, bounds, n, 50)["status"] == "at bound"
    assert fc.scan_diffusion(S, lambda D: False, bounds, n, 50)["status"] == "no fluid layer"
