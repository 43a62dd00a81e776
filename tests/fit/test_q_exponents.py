"""q(rho) exponents from synthetic thin ramps and deep profiles built with known q functions."""

import numpy as np
import pytest

from grainflow.fit import q_exponents
from grainflow.fit.data import deep_bins, reliable_bins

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


def test_deep_bins_with_unreliable_errors_are_left_out():
    """A bin whose error is only the conservative bound (``X_se_reliable`` = 0 for a field the
    fit reads) does not enter the deep fit: its point is corrupted here, and the fit still
    recovers the truth; the flag of a field the fit does not read changes nothing."""
    clean = q_exponents.core([], [make_deep()], {}).values["alpha_deep"]
    deep = make_deep()
    bad = (deep["y"].values > 30) & (deep["y"].values < 40)
    deep["sigma_f_yx"] = deep["sigma_f_yx"].where(~bad, deep["sigma_f_yx"] * 3)  # a drifting bin's wrong mean
    for name in ("rho", "sigma_yx", "sigma_f_yx", "nu"):
        deep[f"{name}_se_reliable"] = ("y", np.ones(deep.sizes["y"], np.int8))
    deep["sigma_f_yx_se_reliable"] = ("y", (~bad).astype(np.int8))
    assert np.array_equal(reliable_bins(deep, ("rho", "sigma_f_yx")), ~bad)
    assert np.array_equal(deep_bins(deep, ("nu",)), deep_bins(deep))
    assert np.array_equal(deep_bins(deep, q_exponents.DEEP_FIELDS["yx"]), deep_bins(deep) & ~bad)
    kept = q_exponents.core([], [deep], {}).values["alpha_deep"]
    assert kept.value == pytest.approx(clean.value, abs=3 * kept.stderr)
    deep["sigma_f_yx_se_reliable"] = ("y", np.ones(deep.sizes["y"], np.int8))  # the bins back in: biased
    biased = q_exponents.core([], [deep], {}).values["alpha_deep"]
    assert abs(biased.value - clean.value) > 3 * biased.stderr
