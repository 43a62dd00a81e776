"""Means, standard errors and block values of the fields of one averaging window.

A window's frames are kept in a :class:`~grainflow.reduce.blocking.SeriesStore`
of flat moment vectors.  A field is any smooth function ``g`` of the
time-averaged moments (ratios of averages, profile slopes, ...).  Its value is
g(mean moments); its block values are g(block-mean moments); its per-sample
series, for the autocorrelation time and the conservative error, is the
linearisation g(mean) + Dg(mean) . (x_t - mean) (central differences), which
stays finite where a single frame has, say, no contacts in a bin.
"""

from dataclasses import dataclass

import numpy as np

from grainflow.reduce.blocking import autocorr_time, block_means, block_se, plan_blocks

_EPS = 1e-4


@dataclass
class Estimate:
    """Result for one window: dicts name -> array of ``mean``, ``se``, ``blocks``
    (count, ...), the :class:`BlockPlan` ``plan`` (in rows), frames per row ``m``
    and the autocorrelation time ``tau`` in frames."""

    mean: dict
    se: dict
    blocks: dict
    plan: object
    m: int
    tau: float
    n_frames: int


#: moment-vector entries handled per batch of rows (bounds the temporaries of g)
BATCH_ENTRIES = 1 << 20


def _linearised(g, mean, rows, X):
    """Yield the linearised per-row values dict name -> (batch, ...) in row batches."""
    batch = max(1, BATCH_ENTRIES // max(1, mean.size))
    for a in range(0, rows.shape[0], batch):
        d = rows[a:a + batch] - mean
        plus = g(mean + _EPS * d)
        minus = g(mean - _EPS * d)
        yield {k: X[k] + (plus[k] - minus[k]) / (2 * _EPS) for k in X}


def estimate(store, g, tau_columns, block_factor, min_blocks):
    """Evaluate the fields ``g`` over the window in ``store``.

    ``g(x)`` maps moment vectors (n, D) to a dict name -> (n, ...) arrays.
    ``tau_columns`` maps the names whose autocorrelation times decide the block
    length to a boolean mask over their trailing shape (None: all columns);
    the longest time found is used.  Rows are linearised in batches, and only
    the ``tau_columns`` series are kept whole, so memory stays bounded.
    """
    mean = store.mean
    rows = store.series
    n = rows.shape[0]
    X = {k: v[0] for k, v in g(mean[None]).items()}
    parts = {name: [] for name in tau_columns}
    for lin in _linearised(g, mean, rows, X):
        for name, mask in tau_columns.items():
            series = lin[name].reshape(lin[name].shape[0], -1)
            parts[name].append(series if mask is None else series[:, np.asarray(mask).ravel()])
    taus = []
    for name in tau_columns:
        series = np.concatenate(parts[name])
        series = series[:, np.all(np.isfinite(series), axis=0)]
        if series.size:
            taus.append(np.max(np.atleast_1d(autocorr_time(series))))
    del parts
    tau_rows = max(taus) if taus else 1.0
    plan = plan_blocks(n, tau_rows, block_factor, min_blocks)
    blocks = g(block_means(rows, plan))
    frame_sd = None
    if not plan.reliable:
        frame_sd = _row_sd(_linearised(g, mean, rows, X), X)
    se = {k: block_se(blocks[k], plan, frame_sd=None if frame_sd is None else frame_sd[k]) for k in X}
    return Estimate(X, se, blocks, plan, store.m, tau_rows * store.m, store.nframes)


def _row_sd(batches, X):
    """Sample std over rows (NaN-aware) of each field, from batches of values."""
    cnt = {k: np.zeros(np.shape(v)) for k, v in X.items()}
    s1 = {k: np.zeros(np.shape(v)) for k, v in X.items()}
    s2 = {k: np.zeros(np.shape(v)) for k, v in X.items()}
    for lin in batches:
        for k, v in lin.items():
            ok = np.isfinite(v)
            dv = np.where(ok, v - np.nan_to_num(X[k]), 0.0)
            cnt[k] += ok.sum(axis=0)
            s1[k] += dv.sum(axis=0)
            s2[k] += (dv * dv).sum(axis=0)
    out = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        for k in X:
            var = (s2[k] - s1[k] ** 2 / cnt[k]) / (cnt[k] - 1)
            out[k] = np.where(cnt[k] > 1, np.sqrt(np.maximum(var, 0.0)), np.nan)
    return out
