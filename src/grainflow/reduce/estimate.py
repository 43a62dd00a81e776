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


def estimate(store, g, tau_columns, block_factor, min_blocks):
    """Evaluate the fields ``g`` over the window in ``store``.

    ``g(x)`` maps moment vectors (n, D) to a dict name -> (n, ...) arrays.
    ``tau_columns`` maps the names whose autocorrelation times decide the block
    length to a boolean mask over their trailing shape (None: all columns);
    the longest time found is used.
    """
    mean = store.mean
    rows = store.series
    X = {k: v[0] for k, v in g(mean[None]).items()}
    d = rows - mean
    plus = g(mean + _EPS * d)
    minus = g(mean - _EPS * d)
    lin = {k: X[k] + (plus[k] - minus[k]) / (2 * _EPS) for k in X}
    taus = []
    for name, mask in tau_columns.items():
        series = lin[name].reshape(rows.shape[0], -1)
        if mask is not None:
            series = series[:, np.asarray(mask).ravel()]
        series = series[:, np.all(np.isfinite(series), axis=0)]
        if series.size:
            taus.append(np.max(np.atleast_1d(autocorr_time(series))))
    tau_rows = max(taus) if taus else 1.0
    plan = plan_blocks(rows.shape[0], tau_rows, block_factor, min_blocks)
    blocks = g(block_means(rows, plan))
    se = {k: block_se(blocks[k], plan, lin[k]) for k in X}
    return Estimate(X, se, blocks, plan, store.m, tau_rows * store.m, store.nframes)
