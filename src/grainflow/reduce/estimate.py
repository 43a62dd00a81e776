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


def column_errors(store, g, block_factor, min_blocks):
    """Standard error of every column of every field of ``g``, each from blocks of that
    column's own autocorrelation time, where :func:`estimate` cuts all columns by the slowest
    one's: in a profile the stress of a sheared bin decorrelates within a time unit while the
    packing of the creeping bed below drifts over the whole window.

    Per column (a bin of a field) the linearised series (module docstring) gives tau, the
    plan of :func:`~grainflow.reduce.blocking.plan_blocks` and the error of
    :func:`~grainflow.reduce.blocking.block_se` (the conservative frame-spread bound where
    fewer than ``min_blocks`` blocks of ``block_factor`` tau fit).  Returns dicts name ->
    array of the field's shape: ``se`` (NaN where the series is not finite throughout),
    ``tau`` (frames, NaN there too) and ``reliable`` (bool).
    """
    mean = store.mean
    rows = store.series
    n = rows.shape[0]
    X = {k: v[0] for k, v in g(mean[None]).items()}
    parts = {k: [] for k in X}
    for lin in _linearised(g, mean, rows, X):
        for k in X:
            parts[k].append(lin[k].reshape(lin[k].shape[0], -1))
    se, tau, reliable = {}, {}, {}
    for k, shape in ((k, np.shape(v)) for k, v in X.items()):
        series = np.concatenate(parts[k])
        cols = series.shape[1]
        s_k, t_k, r_k = np.full(cols, np.nan), np.full(cols, np.nan), np.zeros(cols, bool)
        ok = np.flatnonzero(np.all(np.isfinite(series), axis=0))
        if ok.size:
            t_k[ok] = np.atleast_1d(autocorr_time(series[:, ok]))
            plans = [plan_blocks(n, t, block_factor, min_blocks) for t in t_k[ok]]
            for key in {(p.length, p.count, p.fit) for p in plans}:  # columns sharing a plan at once
                idx = [c for c, p in zip(ok, plans) if (p.length, p.count, p.fit) == key]
                plan = plans[list(ok).index(idx[0])]
                s_k[idx] = block_se(block_means(series[:, idx], plan), plan, frame_values=series[:, idx])
                r_k[idx] = plan.reliable
        se[k], tau[k], reliable[k] = (a.reshape(shape) for a in (s_k, t_k * store.m, r_k))
    return se, tau, reliable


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
