"""Measured G(nu) from synthetic data obeying the equation of state with a known G."""

import pytest

from grainflow.fit import gnu
from grainflow.fit.driver import check_params

from .synthetic import make_deep, make_thin


def test_luding_data_match_luding_and_cs_in_the_dilute_range():
    thin = [make_thin(P, seed=k) for k, P in enumerate((20.0, 40.0))]
    v = gnu.core(thin, [make_deep()], check_params({}, gnu.PARAMS)).values
    assert v["rms_log_luding_thin"].value < 0.06
    assert v["rms_log_cs_thin"].value < 0.06
    assert v["rms_log_fv_thin"].value > 2 * v["rms_log_luding_thin"].value
    assert v["rms_log_luding_deep"].value < 0.1


def test_free_volume_data_give_back_nu_c():
    thin = [make_thin(P, seed=k, g_model="FV") for k, P in enumerate((20.0, 40.0))]
    deep = [make_deep(seed=5, g_model="FV")]
    v = gnu.core(thin, deep, check_params({}, gnu.PARAMS)).values
    for key in ("nu_c_fit_thin", "nu_c_fit_deep"):
        assert abs(v[key].value - 0.82) < 3 * v[key].stderr, (key, v[key])
        assert v[key].stderr < 0.01
    assert v["rms_log_fv_deep"].value < 0.1


def test_bad_params_rejected():
    with pytest.raises(ValueError, match="nu_split"):
        gnu.core([make_thin()], [], {"e_thin": 0.92, "e_deep": 0.82, "nu_split": 1.5, "nu_c": 0.82})
    with pytest.raises(ValueError, match="e_thin is null"):
        gnu.core([make_thin()], [], check_params({"e_thin": None}, gnu.PARAMS))
