"""The periodic boundary in x (period Lx, in units of d): the one place that
wraps a position and takes the minimum image of a separation."""

from grainflow._numba import jit


@jit
def wrap(x, Lx):
    """Position x brought back into [0, Lx) (x at most one period outside)."""
    if x >= Lx:
        return x - Lx
    if x < 0.0:
        return x + Lx
    return x


@jit
def minimum_image(dx, Lx):
    """Separation dx in x (|dx| < 1.5 Lx) as its nearest periodic image, in [-Lx/2, Lx/2]."""
    if dx > 0.5 * Lx:
        return dx - Lx
    if dx < -0.5 * Lx:
        return dx + Lx
    return dx
