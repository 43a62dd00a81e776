"""Block averaging: the standard error of an AR(1) series with known correlation time."""

import numpy as np
import pytest

from grainflow.reduce.blocking import (SeriesStore, autocorr_time, block_means, block_se,
                                       plan_blocks)


def ar1(n, phi, rng, m=1):
    """AR(1) x_t = phi x_{t-1} + e_t, unit innovations, stationary start; m columns."""
    e = rng.standard_normal((n, m))
    x = np.empty((n, m))
    x[0] = e[0] / np.sqrt(1 - phi * phi)
    for t in range(1, n):
        x[t] = phi * x[t - 1] + e[t]
    return x


def test_autocorr_time_of_ar1():
    phi = 0.8
    tau = (1 + phi) / (1 - phi)  # 9
    x = ar1(100_000, phi, np.random.default_rng(2))[:, 0]
    assert autocorr_time(x) == pytest.approx(tau, rel=0.1)
    assert autocorr_time(np.ones(50)) == 1.0


def test_block_se_of_ar1_matches_theory_and_ensemble():
    phi, n, reps = 0.8, 8000, 200
    tau = (1 + phi) / (1 - phi)
    sigma2 = 1 / (1 - phi * phi)
    x = ar1(n, phi, np.random.default_rng(3), m=reps)
    taus = autocorr_time(x)
    assert taus.mean() == pytest.approx(tau, rel=0.05)
    ses = []
    for r in range(reps):
        plan = plan_blocks(n, taus[r], block_factor=5.0, min_blocks=8)
        assert plan.reliable and plan.length >= 5 * taus[r]
        ses.append(block_se(block_means(x[:, r], plan), plan))
    ses = np.array(ses)
    theory = np.sqrt(sigma2 * tau / n)
    # the mean block error estimates the analytic one ...
    assert ses.mean() == pytest.approx(theory, rel=0.1)
    # ... and the actual scatter of the means of independent series
    assert x.mean(axis=0).std(ddof=1) == pytest.approx(theory, rel=0.15)
    # a naive error ignoring correlation would be sqrt(tau) = 3 times too small
    assert ses.mean() > 2 * np.sqrt(sigma2 / n)


def test_too_few_frames_is_flagged_and_conservative():
    rng = np.random.default_rng(4)
    x = ar1(60, 0.95, rng)[:, 0]  # tau ~ 39 frames: not even two blocks of 5 tau
    tau = autocorr_time(x)
    plan = plan_blocks(x.size, tau, 5.0, 8)
    assert not plan.reliable and plan.count == 8
    bm = block_means(x, plan)
    se = block_se(bm, plan, frame_values=x)
    assert se >= x.std(ddof=1) / np.sqrt(max(1, plan.fit)) - 1e-15
    assert se >= block_se(bm, plan)
    single = plan_blocks(1, 1.0, 5.0, 8)
    assert single.count == 1 and np.isnan(block_se(np.zeros(1), single))


def test_series_store_compacts_but_keeps_exact_means():
    rng = np.random.default_rng(5)
    x = rng.standard_normal((1003, 3))
    store = SeriesStore((3,), capacity=64)
    for a in range(0, 1003, 37):
        store.push(x[a:a + 37])
    assert store.nframes == 1003
    assert np.allclose(store.mean, x.mean(axis=0))
    m = store.m
    assert store.nrows <= 64 and m == 16
    full = store.nrows * m
    assert np.allclose(store.series, x[:full].reshape(-1, m, 3).mean(axis=1))
    with pytest.raises(ValueError, match="frame shape"):
        store.push(np.zeros((2, 4)))
