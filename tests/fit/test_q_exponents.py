"""q(rho) exponents from synthetic thin ramps and deep profiles built with known q functions."""

import pytest

from grainflow.fit import q_exponents

from .synthetic import TRUE, make_deep, make_thin


@pytest.fixture(scope="module")
def values():
    thin = [make_thin(P, seed=k) for k, P in enumerate((20.0, 30.0, 40.0))]
    deep = [make_deep("P10V5", 1), make_deep("P50V5", 2, sigma_yx=17.0, P_e=50.0)]
    return q_exponents.core(thin, deep, {"thin_branch": "down"}).values


@pytest.mark.parametrize("key,true", [("alpha_thin", "alpha"), ("alpha_xy_thin", "alpha"),
                                      ("alpha_x_thin", "alpha_x"), ("alpha_y_thin", "alpha_y"),
                                      ("beta_y_thin", "beta_y"), ("alpha_deep", "alpha"),
                                      ("alpha_y_deep", "alpha_y"), ("beta_y_deep", "beta_y")])
def test_exponents_recovered(values, key, true):
    v = values[key]
    assert abs(v.value - TRUE[true]) < 3 * v.stderr, (key, v)
    assert v.stderr < 0.05 * TRUE[true]


def test_deep_only_and_bad_branch():
    v = q_exponents.core([], [make_deep()], {}).values
    assert "alpha_deep" in v and "alpha_thin" not in v
    with pytest.raises(ValueError, match="thin_branch"):
        q_exponents.core([make_thin()], [], {"thin_branch": "sideways"})


def test_too_few_points_leave_the_constant_out_with_a_reason():
    deep = make_deep()
    deep["sigma_yx_se"] = deep["sigma_yx"] * 0 + 1e3      # no bin with a significant shear stress
    core = q_exponents.core([make_thin()], [deep], {})
    assert "alpha_deep" not in core.values and "alpha_thin" in core.values
    assert "usable point" in core.extra["skipped"]["alpha_deep"]
