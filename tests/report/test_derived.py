"""Metrics computed from the reduced files, against the synthetic model's known values."""

import numpy as np
import pytest

from grainflow.plots import synthetic
from grainflow.report import derived


def test_relaxation_ratio_of_two_exponentials():
    # rho_jam = 1 - 0.5 exp(-t/0.8), rho_flow = 0.15 + 0.7 exp(-t/12): t_1/2 ratio ~ 12/0.8 = 15
    ratio, _ = derived.relaxation_ratio(synthetic.relaxation())
    assert ratio == pytest.approx(15.0, rel=0.1)


def test_relaxation_ratio_says_why_when_both_branches_end_alike():
    relax = synthetic.relaxation()
    relax["gamma_dot"][0] = 0.3  # the quickly re-jamming branch now keeps flowing
    value, se, reason = derived.relaxation_ratio(relax)
    assert value is None and se is None
    assert "amplitude 0.5 flowing" in reason and "amplitude 3 flowing" in reason
    from grainflow.report.claims import evaluate

    row = {r["id"]: r for r in evaluate({}, {}, {"relaxation_ratio": (value, se, reason)})}
    assert row["thin.relaxation_ratio"]["verdict"] == "not-run"
    assert row["thin.relaxation_ratio"]["why"] == reason
    assert "flowing above gamma_dot = 0.02" in reason  # the reduction's jam_rate


def test_full_stress_at_stop_is_the_last_flowing_delta():
    thin = {P: synthetic.thin_ramp(P) for P in (20, 40)}
    value, _ = derived.thin_full_stress_at_stop(thin)
    # synthetic ramp: the slowest flowing step is the smallest delta above delta_* + 0.01 = 0.27
    assert value == pytest.approx(0.275)


def test_deep_metrics():
    deep = {r: synthetic.deep_profile(r) for r in ("P10V5", "P50V50")}
    nu, se = derived.deep_nu_bulk(deep)
    assert nu == pytest.approx(0.81, abs=0.005) and se is not None
    aniso, _ = derived.deep_normal_anisotropy(deep)
    assert aniso == pytest.approx(0.0, abs=1e-12)  # synthetic sigma_xx = sigma_yy


def test_T_over_P_collapse_is_zero_for_identical_scaled_curves():
    base = synthetic.thin_ramp(20)
    other = base.copy(deep=True)
    other["T"] = base["T"] * 2.0  # T/P identical at P = 40
    spread, _ = derived.thin_T_over_P_spread({20: base, 40: other})
    assert spread == pytest.approx(0.0, abs=1e-12)
    third = base.copy(deep=True)
    third["T"] = base["T"] * 1.5 * np.e  # ln(T/P) at P = 30 is ln(T/20) + 1: std of the two = 0.5
    assert derived.thin_T_over_P_spread({20: base, 30: third})[0] == pytest.approx(0.5, abs=1e-9)


def test_missing_data_gives_no_metric():
    assert derived.thin_T_over_P_spread({20: synthetic.thin_ramp(20)}) is None
    assert derived.deep_nu_bulk({}) is None


def test_interface_width_grows_with_the_synthetic_width():
    # synthetic rho = 0.97 - 0.92 / (1 + exp(-(y - 90)/w)), w = 2 + P_e/10: 3 for P10, 7 for P50;
    # rho 0.75 -> 0.25 spans w (ln(0.92/0.22 - 1) + ln(0.92/0.72 - 1)^-1) = 2.45 w
    deep = {r: synthetic.deep_profile(r) for r in ("P10V5", "P50V5")}
    w10 = derived.interface_width(deep["P10V5"])
    assert w10 == pytest.approx(2.45 * 3.0, abs=1.0)  # bins of height 1
    ratio, _ = derived.deep_interface_width_ratio(deep)
    assert ratio == pytest.approx(7.0 / 3.0, rel=0.25)


def test_exponential_velocity_has_r2_one():
    ds = synthetic.deep_profile("P10V5")
    ds["u"] = ("y", 5.0 * np.exp((ds["y"].values - 100.0) / 4.0))
    r2, _ = derived.deep_velocity_exponential({"P10V5": ds})
    assert r2 == pytest.approx(1.0, abs=1e-9)


def test_metrics_name_the_runs_marked_not_steady():
    deep = {r: synthetic.deep_profile(r) for r in ("P10V5", "P50V50")}
    deep["P50V50"].attrs["steady"] = "false"
    inp = type("Inputs", (), {"thin": {}, "relax": None, "deep": deep, "continuum": {}})()
    got = derived.derived_metrics(inp)
    assert got["deep_nu_bulk"].left_out == "P50V50" and got["deep_nu_bulk"].unsteady == ""
    deep["P50V50"].attrs["steady"] = 1
    assert derived.derived_metrics(inp)["deep_nu_bulk"].left_out == ""
    deep["P10V5"].attrs["steady"] = deep["P50V50"].attrs["steady"] = 0
    assert derived.derived_metrics(inp)["deep_nu_bulk"].value is None
    assert [derived.is_not_steady(f) for f in (None, True, 1, "true", False, 0, "false", "no")] == [
        False, False, False, False, True, True, True, True]
