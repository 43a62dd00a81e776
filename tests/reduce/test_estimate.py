"""Window estimates: ratio fields, block values, conservative errors, batching."""

import numpy as np
import pytest

import grainflow.reduce.estimate as estimate_mod
from grainflow.reduce.blocking import SeriesStore, block_means, plan_blocks
from grainflow.reduce.estimate import estimate


def g(x):
    return {"a": x[..., 0], "ratio": x[..., 1] / x[..., 2]}


def make_store(n, rng):
    x = np.column_stack([rng.normal(0, 1, n), rng.normal(3, 0.1, n), rng.normal(2, 0.1, n)])
    store = SeriesStore((3,), capacity=1 << 12)
    store.push(x)
    return x, store


def test_estimate_means_blocks_and_reliable_se():
    x, store = make_store(2000, np.random.default_rng(0))
    est = estimate(store, g, {"a": None, "ratio": None}, 5.0, 8)
    assert est.plan.reliable and est.plan.count >= 8
    assert est.mean["ratio"] == pytest.approx(x[:, 1].mean() / x[:, 2].mean())
    bm = block_means(x, est.plan)
    assert np.allclose(est.blocks["ratio"], bm[:, 1] / bm[:, 2])
    assert est.se["a"] == pytest.approx(bm[:, 0].std(ddof=1) / np.sqrt(est.plan.count))
    assert est.se["a"] == pytest.approx(1 / np.sqrt(2000), rel=0.3)


def test_unreliable_window_gets_the_conservative_error(monkeypatch):
    x, store = make_store(30, np.random.default_rng(1))
    est = estimate(store, g, {"a": None}, 5.0, 8)  # 30 frames: fewer than 8 blocks of 5
    assert not est.plan.reliable
    assert est.se["a"] >= x[:, 0].std(ddof=1) / np.sqrt(max(1, est.plan.fit)) * (1 - 1e-9)
    monkeypatch.setattr(estimate_mod, "BATCH_ENTRIES", 7)  # two rows per batch
    again = estimate(store, g, {"a": None}, 5.0, 8)
    assert again.se["a"] == pytest.approx(est.se["a"]) and again.se["ratio"] == pytest.approx(est.se["ratio"])
    assert plan_blocks(30, est.plan.tau, 5.0, 8) == est.plan


def test_each_column_gets_blocks_of_its_own_correlation_time():
    """A white-noise column beside a slowly drifting one: the common plan takes the slow
    column's time for both; the per-column errors give the white column its own, reliable
    error (sd / sqrt(n)) and leave the slow one on its conservative bound."""
    rng = np.random.default_rng(3)
    n = 400
    slow = np.cumsum(rng.normal(0, 1, n))  # a random walk: correlated over the whole window
    x = np.column_stack([rng.normal(0, 1, n), slow])
    store = SeriesStore((2,), capacity=1 << 12)
    store.push(x)

    def cols(v):
        return {"pair": v[..., :2]}

    common = estimate(store, cols, {"pair": None}, 5.0, 16)
    assert not common.plan.reliable  # the walk sets one plan for both columns
    se, tau, reliable = estimate_mod.column_errors(store, cols, 5.0, 16)
    assert reliable["pair"].tolist() == [True, False]
    assert tau["pair"][0] < 2 < tau["pair"][1]
    assert se["pair"][0] == pytest.approx(1 / np.sqrt(n), rel=0.3)
    assert se["pair"][0] < 0.5 * common.se["pair"][0]
    # the slow column keeps the conservative bound: its frame spread over the blocks that fit
    plan = plan_blocks(n, tau["pair"][1], 5.0, 16)
    assert se["pair"][1] >= slow.std(ddof=1) / np.sqrt(max(1, plan.fit)) * (1 - 1e-9)
    # the white column alone under estimate(): the same plan, the same error
    alone = estimate(store, lambda v: {"a": v[..., 0]}, {"a": None}, 5.0, 16)
    assert alone.plan.reliable and se["pair"][0] == pytest.approx(alone.se["a"], rel=1e-6)


def test_a_column_not_finite_throughout_has_no_own_error():
    store = SeriesStore((2,), capacity=64)
    store.push(np.random.default_rng(4).normal(1, 0.1, (40, 2)))
    se, tau, reliable = estimate_mod.column_errors(
        store, lambda v: {"f": np.stack([v[..., 0], np.full(v.shape[:-1], np.nan)], axis=-1)}, 5.0, 4)
    assert np.isfinite(se["f"][0]) and np.isnan(se["f"][1]) and np.isnan(tau["f"][1])
    assert reliable["f"].tolist() == [True, False]
