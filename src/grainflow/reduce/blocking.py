"""Standard errors of time averages by block averaging.

The integrated autocorrelation time of a series x_t (in samples) is

    tau = 1 + 2 sum_{k=1}^{M} rho_k ,

with rho_k the normalised autocorrelation and Sokal's automatic window M: the
smallest M with M >= c tau(M), c = 5.  Then var(mean) ~ var(x) tau / N.  The
block length is ``block_factor * tau`` samples, so blocks are several
correlation times long and their means are nearly independent; the standard
error is std(block means) / sqrt(n_blocks).

When there are fewer than ``min_blocks`` such blocks the estimate is not
trusted: the window is still cut into ``min_blocks`` (shorter) blocks for the
block values, but the standard error is the larger of their block error and the
conservative std(x) / sqrt(max(1, N // block)) (the frame-to-frame spread, which
is never smaller than the spread of block means, over the number of blocks that
do fit), and ``reliable`` is False.
"""

import warnings
from dataclasses import dataclass

import numpy as np

#: Sokal's window constant
SOKAL_C = 5.0


def autocorr_time(x, c=SOKAL_C):
    """Integrated autocorrelation time (in samples) of each column of ``x``.

    ``x`` has shape (n,) or (n, ...); the time axis is 0.  Returns an array of
    the trailing shape (a float for 1-D input): tau >= 1, 1 for constant (spread below 1e-10 of
    the largest value: round-off) or too short (n < 4) series.
    """
    x = np.asarray(x, dtype=np.float64)
    scalar = x.ndim == 1
    x2 = x.reshape(x.shape[0], -1)
    n = x2.shape[0]
    out = np.ones(x2.shape[1])
    if n >= 4:
        d = x2 - x2.mean(axis=0)
        var = (d * d).mean(axis=0)
        # a series whose spread is at round-off level counts as constant (tau = 1)
        scale = np.abs(x2).max(axis=0)
        good = np.isfinite(var) & (np.sqrt(var) > 1e-10 * scale) & (var > 0)
        if np.any(good):
            d = d[:, good]
            nfft = 1 << int(np.ceil(np.log2(2 * n)))
            f = np.fft.rfft(d, n=nfft, axis=0)
            acf = np.fft.irfft(f * np.conj(f), n=nfft, axis=0)[:n] / n
            acf = acf / acf[0]
            taus = 1.0 + 2.0 * np.cumsum(acf[1:], axis=0)  # tau(M) for M = 1..n-1
            M = np.arange(1, n)[:, None]
            ok = M >= c * taus
            first = np.where(ok.any(axis=0), ok.argmax(axis=0), n - 2)
            tau = taus[first, np.arange(taus.shape[1])]
            out[good] = np.maximum(tau, 1.0)
    out = out.reshape(x.shape[1:])
    return float(out) if scalar else out


@dataclass(frozen=True)
class BlockPlan:
    """How a window of ``n`` samples is cut into blocks.

    ``length`` samples per block, ``count`` blocks (the first ``count * length``
    samples are used), ``fit`` how many blocks of the wanted length fit,
    ``tau`` the autocorrelation time it was planned from (samples),
    ``reliable`` whether ``fit >= min_blocks``.
    """

    n: int
    length: int
    count: int
    fit: int
    tau: float
    reliable: bool


def plan_blocks(n, tau, block_factor, min_blocks):
    """Choose block length and count for ``n`` samples with correlation time ``tau``."""
    if n < 1:
        raise ValueError(f"number of samples = {n} out of range: allowed >= 1")
    want = max(1, int(np.ceil(block_factor * max(float(tau), 1.0))))
    fit = n // want
    if fit >= min_blocks:
        return BlockPlan(n, want, fit, fit, float(tau), True)
    count = min(min_blocks, n)
    return BlockPlan(n, max(1, n // count), count, fit, float(tau), False)


def block_means(x, plan):
    """Means of the blocks of ``plan`` along axis 0 of ``x``: shape (count, ...)."""
    x = np.asarray(x, dtype=np.float64)
    used = x[: plan.count * plan.length]
    return used.reshape((plan.count, plan.length) + x.shape[1:]).mean(axis=1)


def block_se(values, plan, frame_values=None, frame_sd=None):
    """Standard error from per-block values (count, ...) under ``plan``.

    ``frame_values`` (n, ...) are the per-sample values, or ``frame_sd`` their
    standard deviation, used for the conservative error when the plan is not
    reliable (see module docstring).  NaN where fewer than 2 blocks exist.
    """
    values = np.asarray(values, dtype=np.float64)
    if plan.count < 2:
        return np.full(values.shape[1:], np.nan)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns stay NaN
        se = np.nanstd(values, axis=0, ddof=1) / np.sqrt(plan.count)
    if not plan.reliable and frame_sd is None and frame_values is not None:
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            frame_sd = np.nanstd(np.asarray(frame_values, dtype=np.float64), axis=0, ddof=1)
    if not plan.reliable and frame_sd is not None:
        se = np.fmax(se, np.asarray(frame_sd) / np.sqrt(max(1, plan.fit)))
    return se


class SeriesStore:
    """Per-frame vectors of one averaging window, kept in bounded memory.

    Frames are pushed in order (``push``, shape (k, ...)).  The exact sum over
    all frames is kept (``mean``); the series itself is kept as rows that are
    means over ``m`` consecutive frames.  When the rows fill ``capacity``,
    neighbouring rows are merged and ``m`` doubles, so memory stays at
    ``capacity`` rows whatever the number of frames.  Block means built from
    whole rows are exact; the autocorrelation time is estimated on the rows.
    """

    def __init__(self, shape, capacity):
        if capacity < 4:
            raise ValueError(f"capacity = {capacity} out of range: allowed >= 4")
        self.shape = tuple(shape)
        self.capacity = int(capacity) & ~1
        self.rows = np.zeros((self.capacity,) + self.shape)
        self.nrows = 0
        self.m = 1
        self.total = np.zeros(self.shape)
        self.nframes = 0
        self._part = np.zeros(self.shape)
        self._npart = 0

    def push(self, frames):
        """Append frames of shape (k,) + shape."""
        frames = np.asarray(frames, dtype=np.float64)
        if frames.shape[1:] != self.shape:
            raise ValueError(f"frame shape {frames.shape[1:]} does not match store shape {self.shape}")
        self.total += frames.sum(axis=0)
        self.nframes += frames.shape[0]
        pos = 0
        k = frames.shape[0]
        while pos < k:
            if self._npart or k - pos < self.m:
                take = min(self.m - self._npart, k - pos)
                self._part += frames[pos:pos + take].sum(axis=0)
                self._npart += take
                pos += take
                if self._npart == self.m:
                    self._append(self._part[None] / self.m)
                    self._part = np.zeros(self.shape)
                    self._npart = 0
                continue
            room = self.capacity - self.nrows
            nfull = min((k - pos) // self.m, room)
            used = nfull * self.m
            block = frames[pos:pos + used]
            pos += used  # before _append, which may double m
            self._append(block.reshape((nfull, self.m) + self.shape).mean(axis=1))

    def _append(self, rows):
        n = rows.shape[0]
        self.rows[self.nrows:self.nrows + n] = rows
        self.nrows += n
        if self.nrows == self.capacity:
            self.rows[: self.capacity // 2] = 0.5 * (self.rows[0::2] + self.rows[1::2])
            self.nrows = self.capacity // 2
            self.m *= 2

    @property
    def mean(self):
        """Exact mean over all pushed frames."""
        if self.nframes == 0:
            raise ValueError("no frames in this averaging window")
        return self.total / self.nframes

    @property
    def series(self):
        """The kept rows (each the mean of ``m`` frames), shape (nrows,) + shape."""
        return self.rows[: self.nrows]
