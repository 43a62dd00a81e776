"""Steady-state test of a run: the two halves of a candidate window must agree.

For each observable x_t (a time series sampled at a fixed interval, already
time-averaged over each interval where the engine allows it, such as the plate
force), the candidate window of n samples is cut into its first and second
halves a and b.  The fluctuations are the residuals about each half's own
mean (so that a step between the halves does not inflate the error it is
judged against); their integrated autocorrelation time tau (samples,
:func:`grainflow.reduce.blocking.autocorr_time`, on both halves' residuals)
and each half's standard deviation sd(a) give the half mean the error

    se(a) = sd(a) sqrt(tau / n_a),

and the halves agree when

    z = |mean(b) - mean(a)| / sqrt(se(a)^2 + se(b)^2 + floor^2) <= tolerance.

A half shorter than ``min_tau`` correlation times cannot tell a drift from a
fluctuation: the test then fails with the reason "too short" (a window that is
too short is never called steady).  The window is steady when every observable
agrees.  ``floor`` is an absolute resolution per observable (so that a series
that is constant up to round-off, or a velocity far below the drive, is not
judged on a vanishing error).

A series that must vanish in a steady state, such as the momentum a sheared
bed takes up (the sum of the x forces of its two plates), is judged by
:func:`vanishes` instead: its window mean against its error,
z = |mean(x)| / sqrt(se^2 + floor^2) with se = sd(x) sqrt(tau / n).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from grainflow.reduce.blocking import autocorr_time

#: half-window length needed, in correlation times
MIN_TAU = 4.0


@dataclass
class HalvesResult:
    """The outcome for one observable: z-score, halves' means and their errors, tau [samples]."""

    name: str
    z: float
    mean_first: float
    mean_second: float
    se_first: float
    se_second: float
    tau: float
    n: int
    reason: str

    @property
    def ok(self):
        return self.reason == "agree"

    def to_dict(self):
        return {"z": _num(self.z), "first": _num(self.mean_first), "second": _num(self.mean_second),
                "se_first": _num(self.se_first), "se_second": _num(self.se_second),
                "tau_samples": _num(self.tau), "n": self.n, "result": self.reason}


@dataclass
class SteadyResult:
    """Every observable's :class:`HalvesResult`; ``steady`` when all agree."""

    results: list = field(default_factory=list)

    @property
    def steady(self):
        return bool(self.results) and all(r.ok for r in self.results)

    @property
    def failing(self):
        return [r.name for r in self.results if not r.ok]

    def summary(self):
        """One line: steady or which observables fail, with their z."""
        if self.steady:
            return "steady (" + ", ".join(f"{r.name} z = {r.z:.2f}" for r in self.results) + ")"
        return "not steady: " + ", ".join(f"{r.name} {r.reason} (z = {r.z:.2f})" for r in self.results
                                          if not r.ok)

    def to_dict(self):
        return {"steady": self.steady, **{r.name: r.to_dict() for r in self.results}}


def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


def halves(name, x, tolerance, floor=0.0, min_tau=MIN_TAU):
    """Compare the halves of series ``x`` (1-D, samples at a fixed interval).

    Returns a :class:`HalvesResult`; its reason is "agree", "drift" (z above
    ``tolerance``), "too short" (a half holds fewer than ``min_tau``
    correlation times) or "not finite".
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.size
    if n < 8 or not np.all(np.isfinite(x)):
        return HalvesResult(name, math.inf, math.nan, math.nan, math.nan, math.nan, math.nan, n,
                            "not finite" if n >= 8 else "too short")
    h = n // 2
    a, b = x[:h], x[n - h:]
    da, db = a - a.mean(), b - b.mean()
    tau = float(autocorr_time(np.concatenate([da, db])))
    se_a = float(np.std(da, ddof=1) * math.sqrt(tau / h))
    se_b = float(np.std(db, ddof=1) * math.sqrt(tau / h))
    diff = abs(float(b.mean() - a.mean()))
    err = math.sqrt(se_a ** 2 + se_b ** 2 + float(floor) ** 2)
    z = diff / err if err > 0 else (0.0 if diff == 0 else math.inf)
    if h < min_tau * tau:
        reason = "too short"
    else:
        reason = "agree" if z <= tolerance else "drift"
    return HalvesResult(name, z, float(a.mean()), float(b.mean()), se_a, se_b, tau, n, reason)


def vanishes(name, x, tolerance, floor=0.0, min_tau=MIN_TAU):
    """Test that series ``x`` (1-D, samples at a fixed interval) has mean zero.

    Returns a :class:`HalvesResult` whose two means are both the window's mean
    (and se its error); its reason is "agree" (z within ``tolerance``), "drift",
    "too short" (the window holds fewer than ``2 min_tau`` correlation times, the
    halves test's minimum) or "not finite".
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.size
    if n < 8 or not np.all(np.isfinite(x)):
        return HalvesResult(name, math.inf, math.nan, math.nan, math.nan, math.nan, math.nan, n,
                            "not finite" if n >= 8 else "too short")
    mean = float(x.mean())
    tau = float(autocorr_time(x - mean))
    se = float(np.std(x, ddof=1) * math.sqrt(tau / n))
    err = math.sqrt(se ** 2 + float(floor) ** 2)
    z = abs(mean) / err if err > 0 else (0.0 if mean == 0 else math.inf)
    if n < 2 * min_tau * tau:
        reason = "too short"
    else:
        reason = "agree" if z <= tolerance else "drift"
    return HalvesResult(name, z, mean, mean, se, se, tau, n, reason)


def steady_test(series, tolerance, floors=None, min_tau=MIN_TAU, vanishing=()):
    """Halves test of every series in ``series`` (name -> 1-D array, all over the same window).

    ``floors``: name -> absolute resolution of that observable (default 0);
    ``vanishing``: the names whose window mean must be zero (:func:`vanishes`)
    rather than agree between the halves.  Returns a :class:`SteadyResult`.
    """
    if tolerance <= 0:
        raise ValueError(f"steady_tolerance = {tolerance} out of range: allowed > 0")
    floors = floors or {}
    return SteadyResult([(vanishes if name in vanishing else halves)(
        name, x, tolerance, floors.get(name, 0.0), min_tau) for name, x in series.items()])


def is_not_steady(flag):
    """True if a ``steady`` flag (bool, 0/1, or the text of a netCDF attribute) says not
    steady; an absent flag (None) is not a "not steady"."""
    if isinstance(flag, str):
        return flag.strip().lower() in ("false", "0", "no")
    return flag is not None and not bool(flag)


def interface_heights(y_bins, rho, level=0.5):
    """Height where the order parameter profile ``rho`` (over bins ``y_bins``)
    first falls below ``level`` coming down from the top [d]; NaN when no bin
    is above ``level``.  Bins with NaN rho (no contacts) are skipped."""
    rho = np.asarray(rho, dtype=np.float64)
    y = np.asarray(y_bins, dtype=np.float64)
    ok = np.flatnonzero(np.isfinite(rho))
    if ok.size == 0:
        return math.nan
    above = ok[rho[ok] >= level]
    if above.size == 0:
        return math.nan
    k = above[-1]  # the highest bin still solid
    later = ok[ok > k]
    if later.size == 0:
        return float(y[k])
    j = later[0]
    r0, r1 = rho[k], rho[j]
    return float(y[k] + (y[j] - y[k]) * (r0 - level) / (r0 - r1)) if r0 != r1 else float(y[k])
