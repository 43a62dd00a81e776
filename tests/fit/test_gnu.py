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


def test_luding_with_its_own_pole_does_not_depend_on_the_assumed_pole():
    """Data with their pole at 0.82 compared with G_L whose pole is put at 0.805: the
    Luding residual grows, the one with the pole the data give does not move."""
    deep = [make_deep(seed=5, g_model="FV")]
    off, right = (gnu.core([], deep, check_params({"nu_c": nc}, gnu.PARAMS)).values for nc in (0.805, 0.82))
    assert abs(off["nu_c_fit_deep"].value - 0.82) < 3 * off["nu_c_fit_deep"].stderr
    assert off["rms_log_luding_deep"].value > right["rms_log_luding_deep"].value + 0.03
    assert off["rms_log_luding_own_pole_deep"].value == pytest.approx(right["rms_log_luding_own_pole_deep"].value,
                                                                      rel=1e-6)
    assert off["rms_log_luding_own_pole_deep"].value < off["rms_log_luding_deep"].value
