"""Yield thresholds from the flow states of synthetic ramps with known thresholds."""

import numpy as np
import pytest

from grainflow.fit import thresholds
from grainflow.fit.driver import check_params

from .synthetic import TRUE, make_thin


def _core(thin):
    return thresholds.core(thin, [], check_params({}, thresholds.PARAMS)).values


@pytest.mark.parametrize("P", [20.0, 22.5, 40.0])
def test_thresholds_bracket_the_true_values(P):
    v = _core([make_thin(P)])
    key = f"{P:g}"
    s1, s2 = v[f"sigma_1_P{key}"], v[f"sigma_2_P{key}"]
    assert abs(s1.value - TRUE["delta_1"] * P) <= s1.stderr + 1e-12
    assert abs(s2.value - TRUE["delta_2"] * P) <= s2.stderr + 1e-12
    assert s1.stderr == pytest.approx(0.0125 * P) and not s1.boot
    assert v[f"n_intermittent_up_P{key}"].value == 0


def test_values_at_yield_are_those_of_the_first_flowing_step():
    ds = make_thin(40.0)
    v = _core([ds])
    i = int(np.flatnonzero((ds["direction"].values == "up") & (ds["flow_state"].values == "flowing"))[0])
    assert v["gamma_dot_jump_P40"].value == ds["gamma_dot"].values[i]
    assert v["rho_jump_P40"].stderr == ds["rho_se"].values[i]
    q = (1 - v["rho_jump_P40"].value) ** 2.5
    assert v["gamma_dot_jump_P40"].value == pytest.approx(q * 0.325 * 40 / 12, rel=0.03)
    assert v["rho_change_P40"].value < -0.8


def test_intermittent_steps_are_counted_and_give_an_onset():
    v = _core([make_thin(40.0, intermittent=True)])
    assert v["n_intermittent_up_P40"].value == 1
    assert v["sigma_1_onset_P40"].value < v["sigma_1_P40"].value


def test_a_ramp_that_never_flows_has_no_thresholds():
    ds = make_thin(40.0)
    ds["flow_state"] = ("step", np.array(["jammed"] * ds.sizes["step"], dtype=object))
    core = thresholds.core([ds], [], {})
    assert not any(k.startswith("sigma_") for k in core.values)
    assert any("sigma_1 not reached" in n for n in core.residuals["P40"]["notes"])


def test_settling_flow_at_the_ramp_start_is_not_yield():
    # as in the smoke runs: the first up step flows while the layer settles, then jams
    ds = make_thin(40.0)
    state = ds["flow_state"].values.copy()
    state[0] = "flowing"
    ds["flow_state"] = ("step", state)
    core = thresholds.core([ds], [], {})
    assert abs(core.values["sigma_1_P40"].value - TRUE["delta_1"] * 40) <= core.values["sigma_1_P40"].stderr
    assert any("settling" in n for n in core.residuals["P40"]["notes"])
