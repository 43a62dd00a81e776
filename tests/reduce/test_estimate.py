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
