"""The steady-state test: halves of a window agree on stationary series, not on drifting ones."""

import numpy as np
import pytest

from grainflow.reduce.steady import halves, interface_heights, steady_test


def ar1(rng, n, phi, sd=1.0):
    """A stationary AR(1) series of n samples, correlation phi per sample."""
    x = np.empty(n)
    x[0] = rng.normal(0, sd)
    e = rng.normal(0, sd * np.sqrt(1 - phi ** 2), n)
    for k in range(1, n):
        x[k] = phi * x[k - 1] + e[k]
    return x


def test_stationary_correlated_series_pass_and_drifts_fail():
    rng = np.random.default_rng(4)
    trials, n = 200, 400
    passed = {"stationary": 0, "drift": 0}
    for _ in range(trials):
        x = 5.0 + ar1(rng, n, 0.8)
        passed["stationary"] += halves("x", x, 2.5).ok
        # a drift of 3 standard deviations of the series over the window: the halves'
        # means differ by 1.5 sd, five times their error sd sqrt(2 tau / 200) at tau = 9
        passed["drift"] += halves("x", x + 3.0 * np.linspace(0, 1, n), 2.5).ok
    assert passed["stationary"] > 0.9 * trials, passed
    assert passed["drift"] < 0.1 * trials, passed


def test_correlation_is_accounted_for():
    """Ignoring tau (white-noise errors) would reject most strongly correlated stationary series."""
    rng = np.random.default_rng(5)
    x = [ar1(rng, 2000, 0.95) for _ in range(100)]
    assert sum(halves("x", s, 2.5).ok for s in x) > 85
    white = 0
    for s in x:  # the same series judged with white-noise errors (tau = 1)
        a, b = s[:1000], s[1000:]
        white += abs(b.mean() - a.mean()) / np.hypot(a.std(), b.std()) * np.sqrt(1000) <= 2.5
    assert white < 50


def test_a_window_too_short_for_its_correlation_time_is_not_steady():
    rng = np.random.default_rng(6)
    x = ar1(rng, 400, 0.8)
    assert halves("x", x, 2.5).ok  # 200 samples a half hold 22 tau
    r = halves("x", x, 2.5, min_tau=40.0)  # but not 40 tau
    assert r.reason == "too short" and not r.ok and r.z < 2.5
    assert halves("x", np.ones(5), 2.5).reason == "too short"
    assert halves("x", np.r_[np.ones(20), np.nan], 2.5).reason == "not finite"


def test_every_observable_must_agree():
    rng = np.random.default_rng(7)
    flat = ar1(rng, 500, 0.5)
    res = steady_test({"a": flat, "b": flat + np.linspace(0, 3, 500)}, 2.5)
    assert not res.steady and res.failing == ["b"]
    assert "b drift" in res.summary()
    assert steady_test({"a": flat}, 2.5).steady
    d = res.to_dict()
    assert d["steady"] is False and d["b"]["result"] == "drift" and d["a"]["n"] == 500


def test_constant_series_use_their_floor():
    assert halves("x", np.full(100, 3.0), 2.5, floor=1e-3).ok
    r = halves("x", np.r_[np.full(50, 3.0), np.full(50, 3.0 + 1e-2)], 2.5, floor=1e-3)
    assert not r.ok


def test_tolerance_must_be_positive():
    with pytest.raises(ValueError, match="steady_tolerance = 0"):
        steady_test({"a": np.ones(10)}, 0)


def test_interface_height_interpolates_the_last_crossing_from_the_top():
    y = np.arange(10) + 0.5
    rho = np.array([1, 1, 1, 0.9, 0.8, 0.6, 0.4, 0.2, 0.1, np.nan])
    assert interface_heights(y, rho) == pytest.approx(5.5 + 0.5)
    assert np.isnan(interface_heights(y, np.full(10, 0.1)))
    assert interface_heights(y, np.ones(10)) == pytest.approx(9.5)


def test_a_vanishing_series_is_judged_by_its_mean():
    from grainflow.reduce.steady import vanishes

    rng = np.random.default_rng(8)
    trials, n = 200, 400
    passed = {"zero": 0, "offset": 0}
    for _ in range(trials):
        x = ar1(rng, n, 0.8)
        passed["zero"] += vanishes("x", x, 2.5).ok
        # an offset of 1 sd: eight times the mean's error sd sqrt(tau / n) at tau = 9
        passed["offset"] += vanishes("x", x + 1.0, 2.5).ok
    assert passed["zero"] > 0.9 * trials, passed
    assert passed["offset"] < 0.05 * trials, passed
    # a constant offset inside its floor is no imbalance; one above it is
    assert vanishes("x", np.full(100, 0.01), 2.5, floor=0.01).ok
    assert vanishes("x", np.full(100, 0.1), 2.5, floor=0.01).reason == "drift"
    assert vanishes("x", ar1(rng, 400, 0.8), 2.5, min_tau=40.0).reason == "too short"


def test_the_steady_test_asks_the_vanishing_series_for_a_zero_mean():
    rng = np.random.default_rng(9)
    offset = 1.0 + ar1(rng, 500, 0.5)  # its halves agree, its mean is far from zero
    assert steady_test({"m": offset}, 2.5).steady
    res = steady_test({"m": offset}, 2.5, vanishing=("m",))
    assert res.failing == ["m"] and res.to_dict()["m"]["first"] == pytest.approx(offset.mean())
