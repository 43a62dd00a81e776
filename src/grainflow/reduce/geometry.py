"""Horizontal bins and the exact area fraction of a disk inside each bin.

A bin ``b`` is the horizontal strip ``y0 + b h <= y < y0 + (b + 1) h`` spanning
the whole periodic length ``Lx``.  A disk of radius ``R`` centred at ``yc``
contributes to bin ``b`` with the fraction ``w`` of its area that lies inside the
strip, from the circular-segment area (not from the position of its centre).
"""

from dataclasses import dataclass

import numpy as np


def area_below(s, R):
    """Area of a disk of radius ``R`` below a horizontal line at height ``s``.

    ``s`` is measured from the disk centre (any shape, broadcast with ``R``);
    values outside ``[-R, R]`` are clipped, so the result runs from 0 to pi R^2:

        F(s) = R^2 (pi/2 + asin(s/R)) + s sqrt(R^2 - s^2),   dF/ds = 2 sqrt(R^2 - s^2).
    """
    R = np.asarray(R, dtype=np.float64)
    s = np.clip(np.asarray(s, dtype=np.float64), -R, R)
    ratio = np.clip(s / R, -1.0, 1.0)
    return R * R * (0.5 * np.pi + np.arcsin(ratio)) + s * np.sqrt(np.maximum(R * R - s * s, 0.0))


@dataclass(frozen=True)
class Bins:
    """Horizontal bins of height ``h`` starting at ``y0``; ``n`` of them; period ``Lx``."""

    y0: float
    h: float
    n: int
    Lx: float

    def __post_init__(self):
        if not (np.isfinite(self.h) and self.h > 0):
            raise ValueError(f"bin_height = {self.h} out of range: allowed > 0")
        if self.n < 1:
            raise ValueError(f"number of bins = {self.n} out of range: allowed >= 1")
        if not (np.isfinite(self.Lx) and self.Lx > 0):
            raise ValueError(f"Lx = {self.Lx} out of range: allowed > 0")

    @property
    def edges(self):
        """Bin edges, shape (n + 1,)."""
        return self.y0 + self.h * np.arange(self.n + 1)

    @property
    def centres(self):
        """Bin centres, shape (n,)."""
        return self.y0 + self.h * (np.arange(self.n) + 0.5)

    @property
    def area(self):
        """Area of one bin, Lx h (d^2)."""
        return self.Lx * self.h

    @classmethod
    def covering(cls, y_lo, y_hi, h, Lx):
        """The bins of height ``h`` from ``y_lo`` that cover ``[y_lo, y_hi]``."""
        if not y_hi > y_lo:
            raise ValueError(f"bin range [{y_lo}, {y_hi}] is empty: need y_hi > y_lo")
        n = int(np.ceil((y_hi - y_lo) / h - 1e-9))
        return cls(float(y_lo), float(h), max(n, 1), float(Lx))


def max_span(bins, r_max):
    """How many bins a disk of radius at most ``r_max`` can touch."""
    return int(np.ceil(2.0 * r_max / bins.h)) + 1


def area_fractions(y, R, bins, span=None):
    """Area fraction of each disk in each bin it overlaps.

    Arguments: ``y`` centres (..., N) in d, ``R`` radii broadcast with ``y`` (d),
    ``bins`` a :class:`Bins`, ``span`` the number of bins per disk (default from
    the largest radius).  Returns ``(index, w)`` of shape (..., N, span): the bin
    index of each overlap (clipped into ``0..n-1``) and the fraction

        w = (F(top - yc) - F(bottom - yc)) / (pi R^2)

    of the disk's area inside that bin (0 where the bin is outside the range or
    not touched).  Area outside the binned range is dropped, so sum(w) < 1 only
    for disks sticking out of the range.
    """
    y = np.asarray(y, dtype=np.float64)
    R = np.broadcast_to(np.asarray(R, dtype=np.float64), y.shape)
    if span is None:
        span = max_span(bins, float(np.max(R)) if R.size else 0.5)
    first = np.floor((y - R - bins.y0) / bins.h).astype(np.int64)
    k = np.arange(span)
    idx = first[..., None] + k
    lower = bins.y0 + idx * bins.h
    rel_lo = lower - y[..., None]
    Rb = R[..., None]
    w = (area_below(rel_lo + bins.h, Rb) - area_below(rel_lo, Rb)) / (np.pi * Rb * Rb)
    outside = (idx < 0) | (idx >= bins.n)
    w = np.where(outside, 0.0, w)
    return np.clip(idx, 0, bins.n - 1), w
