"""Cosine (DCT-II) pseudo-spectral tools on [0, H] with no-flux ends.

A field on the N cell-centred nodes y_j = (j + 1/2) H / N is the cosine series

    f(y) = sum_{k=0}^{N-1} a_k cos(k pi y / H),

whose derivative vanishes at y = 0 and y = H for every truncation, so the
no-flux condition holds exactly.  The coefficients come from scipy's
orthonormal DCT-II: a_k = c_k w_k with w_0 = sqrt(1/N), w_k = sqrt(2/N).
"""

import numpy as np
from scipy.fft import dct, idct

__all__ = ["cosine_grid", "wavenumbers", "forward", "inverse", "coefficients",
           "evaluate", "integrate", "second_derivative"]


def _check_grid(H, N):
    H = float(H)
    if not (H > 0 and np.isfinite(H)):
        raise ValueError(f"H = {H!r} out of range: the domain height must be finite and > 0")
    N = int(N)
    if N < 2:
        raise ValueError(f"modes = {N!r} out of range: at least 2 cosine modes")
    return H, N


def cosine_grid(H, N):
    """Cell-centred nodes y_j = (j + 1/2) H/N, shape (N,), for a domain of height H [d]."""
    H, N = _check_grid(H, N)
    return (np.arange(N) + 0.5) * H / N


def wavenumbers(H, N):
    """Wavenumbers k pi / H of the N cosine modes [1/d]."""
    H, N = _check_grid(H, N)
    return np.pi * np.arange(N) / H


def forward(f):
    """Orthonormal DCT-II of nodal values (the space in which diffusion is diagonal)."""
    return dct(np.asarray(f, dtype=float), type=2, norm="ortho")


def inverse(c):
    """Nodal values from orthonormal DCT-II coefficients."""
    return idct(np.asarray(c, dtype=float), type=2, norm="ortho")


def coefficients(f):
    """Cosine-series amplitudes a_k of nodal values f (shape (N,))."""
    c = forward(f)
    N = c.size
    w = np.full(N, np.sqrt(2.0 / N))
    w[0] = np.sqrt(1.0 / N)
    return c * w


def evaluate(a, y, H):
    """The cosine series sum_k a_k cos(k pi y/H) at points y (any shape) [spectral interpolation]."""
    a = np.asarray(a, dtype=float)
    y = np.asarray(y, dtype=float)
    k = wavenumbers(H, a.size)
    return np.cos(np.multiply.outer(y, k)) @ a


def integrate(a, y, H):
    """int_0^y of the cosine series: a_0 y + sum_{k>=1} a_k sin(k pi y/H)/(k pi/H), exactly."""
    a = np.asarray(a, dtype=float)
    y = np.asarray(y, dtype=float)
    k = wavenumbers(H, a.size)
    kk = k[1:]
    return a[0] * y + np.sin(np.multiply.outer(y, kk)) @ (a[1:] / kk)


def second_derivative(f, H):
    """d2f/dy2 at the nodes, spectrally (-(k pi/H)^2 on each mode)."""
    f = np.asarray(f, dtype=float)
    k = wavenumbers(H, f.size)
    return inverse(-(k * k) * forward(f))
