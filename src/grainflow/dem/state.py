"""Particle state as a structure of arrays, and rough-plate builders.

Units (docs/physics.md): lengths in d, masses m_i = d_i^2 = (2 R_i)^2, inertia
I_i = m_i R_i^2 / 2.  ``body`` is 0 for a free grain, 1 for a grain of the
bottom plate, 2 for a grain of the top plate.  x is periodic in [0, Lx).
"""

import math
from dataclasses import dataclass, field

import numpy as np

FREE, BOTTOM, TOP = 0, 1, 2
_FLOAT_FIELDS = ("x", "y", "vx", "vy", "omega", "radius", "mass", "inertia")


@dataclass
class State:
    """Grains as float64 arrays of shape (N,) plus ``body`` (int8, N), the
    periodic length ``Lx``, the time and the step count."""

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    body: np.ndarray
    Lx: float
    time: float = 0.0
    step: int = 0
    theta: np.ndarray = field(default=None)

    def __post_init__(self):
        n = None
        for name in _FLOAT_FIELDS:
            arr = np.ascontiguousarray(getattr(self, name), dtype=np.float64)
            if arr.ndim != 1:
                raise ValueError(f"State.{name} must be 1-D, got shape {arr.shape}")
            if n is None:
                n = arr.shape[0]
            elif arr.shape[0] != n:
                raise ValueError(f"State.{name} has {arr.shape[0]} entries, expected {n}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"State.{name} has non-finite values")
            setattr(self, name, arr)
        self.theta = (np.zeros(n) if self.theta is None
                      else np.ascontiguousarray(self.theta, dtype=np.float64))
        if self.theta.shape != (n,):
            raise ValueError(f"State.theta has shape {self.theta.shape}, expected ({n},)")
        body = np.asarray(self.body)
        if body.shape != (n,):
            raise ValueError(f"State.body has shape {body.shape}, expected ({n},)")
        if body.size and (body.min() < 0 or body.max() > 2):
            raise ValueError(f"State.body values {sorted(set(body.tolist()))} out of range: allowed 0, 1, 2")
        self.body = body.astype(np.int8)
        if n == 0:
            raise ValueError("State has no grains (N = 0)")
        if not (math.isfinite(self.Lx) and self.Lx > 0):
            raise ValueError(f"State.Lx = {self.Lx} out of range: allowed > 0")
        self.Lx = float(self.Lx)
        for name in ("radius", "mass", "inertia"):
            if np.any(getattr(self, name) <= 0):
                raise ValueError(f"State.{name} must be > 0 for every grain "
                                 f"(min {getattr(self, name).min()})")
        self.x = np.mod(self.x, self.Lx)
        self.x[self.x >= self.Lx] = 0.0
        self.time = float(self.time)
        self.step = int(self.step)

    @property
    def n(self):
        """Number of grains (plate grains included)."""
        return self.x.shape[0]

    def copy(self):
        """Deep copy."""
        return State(**{name: getattr(self, name).copy() for name in _FLOAT_FIELDS},
                     body=self.body.copy(), Lx=self.Lx, time=self.time, step=self.step,
                     theta=self.theta.copy())


def make_state(x, y, radius, Lx, body=None, vx=None, vy=None, omega=None, mass=None,
               inertia=None, time=0.0, step=0):
    """State from positions and radii (arrays of shape (N,)); velocities default
    to 0, ``body`` to 0 (free), ``mass`` to (2R)^2 and ``inertia`` to m R^2 / 2."""
    radius = np.asarray(radius, dtype=np.float64)
    n = radius.shape[0]
    zeros = np.zeros(n)
    mass = (2.0 * radius) ** 2 if mass is None else np.asarray(mass, dtype=np.float64)
    inertia = 0.5 * mass * radius ** 2 if inertia is None else inertia
    return State(x=np.array(x, dtype=np.float64), y=np.array(y, dtype=np.float64),
                 vx=zeros.copy() if vx is None else vx, vy=zeros.copy() if vy is None else vy,
                 omega=zeros.copy() if omega is None else omega, radius=radius.copy(),
                 mass=mass, inertia=inertia,
                 body=np.zeros(n, np.int8) if body is None else body, Lx=Lx, time=time, step=step)


def plate_chain(Lx, y, body, diameter=2.0):
    """The Lx/diameter touching grains of a rough plate at height ``y``.

    Returns ``(x, y, radius, body)`` arrays; grain k sits at x = (k + 1/2) d.
    Lx must be a multiple of ``diameter``; ``body`` is 1 (bottom) or 2 (top).
    """
    if body not in (BOTTOM, TOP):
        raise ValueError(f"plate body = {body} out of range: allowed 1 (bottom) or 2 (top)")
    if not (diameter > 0):
        raise ValueError(f"plate diameter = {diameter} out of range: allowed > 0")
    count = Lx / diameter
    if not (Lx > 0 and abs(count - round(count)) < 1e-9 and round(count) >= 1):
        raise ValueError(f"Lx = {Lx} must be a positive multiple of the plate grain diameter {diameter}")
    count = int(round(count))
    xs = (np.arange(count) + 0.5) * diameter
    return (xs, np.full(count, float(y)), np.full(count, 0.5 * diameter),
            np.full(count, body, dtype=np.int8))
