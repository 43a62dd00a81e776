"""Synthetic trajectories (interfaces.md section 2) for the reduction tests.

Files are written with ``grainflow.io.TrajectoryWriter`` from plain namespaces
that look like engine samples, so the tests exercise the real file format.
"""

import json
from types import SimpleNamespace

import numpy as np

from grainflow.io import TrajectoryWriter


def frame(x, y, vx=None, vy=None, time=0.0, contacts=None, plate=None):
    """One sample: positions (N,), velocities (default 0), contacts
    ``(ci, cj, fn, ft, solid)`` arrays, ``plate`` a dict of (2,) plate arrays."""
    n = len(x)
    zeros = np.zeros(n)
    ci, cj, fn, ft, solid = contacts if contacts is not None else ([], [], [], [], [])
    solid = np.asarray(solid, dtype=bool)
    s = SimpleNamespace(time=time, step=int(round(time * 1e4)), x=np.asarray(x, float),
                        y=np.asarray(y, float), vx=zeros if vx is None else np.asarray(vx, float),
                        vy=zeros if vy is None else np.asarray(vy, float), omega=zeros,
                        ci=np.asarray(ci, np.int32), cj=np.asarray(cj, np.int32),
                        fn=np.asarray(fn, float), ft=np.asarray(ft, float), solid=solid,
                        stuck=solid, age=np.ones(len(solid)))
    plate = plate or {}
    for name in ("plate_x", "plate_y", "plate_vx", "plate_vy", "plate_fx", "plate_fy"):
        setattr(s, name, np.asarray(plate.get(name, np.zeros(2)), float))
    for name in ("plate_fx", "plate_fy"):  # a force constant between frames: its mean is itself
        setattr(s, name + "_mean", np.asarray(plate.get(name + "_mean", getattr(s, name)), float))
    return s


#: the scene a synthetic file carries unless a test gives its own
DEFAULT_SCENE = {"protocol": {"steady_tolerance": 2.5}}

#: the global attributes of a steady deep run (grainflow.scenes.protocols.DeepRun)
DEEP_ATTRS = {"run": "P10V5", "P_e": 10.0, "drive": "velocity", "V": 5.0, "steady": 1, "steady_reached": 1,
              "window_steady": 1, "runaway": 0,
              "steady_test": json.dumps({part: {"steady": True, "sigma_yx_plate": {"result": "agree"},
                                                "bed_velocity": {"result": "agree"}}
                                         for part in ("transient", "window")})}


def write_trajectory(path, radius, body, Lx, frames, labels=None, scene=None, attrs=None):
    """Write ``frames`` (from :func:`frame`) with per-frame ``labels`` (list of dicts)
    and extra global ``attrs``; ``scene`` defaults to the one key the deep
    reduction reads (its force-balance tolerance)."""
    radius = np.asarray(radius, float)
    state = SimpleNamespace(radius=radius, mass=(2 * radius) ** 2,
                            body=np.asarray(body, np.int8), Lx=float(Lx))
    names = tuple(labels[0]) if labels else ()
    scene = DEFAULT_SCENE if scene is None else scene
    attrs = {"title": "synthetic", "scene": json.dumps(scene), "material": "{}",
             "engine": "{}", "seed": 0, "code_hash": "test", "t_c": 5e-3, **(attrs or {})}
    w = TrajectoryWriter(str(path), state, attrs, labels=names)
    for k, f in enumerate(frames):
        w.append(f, labels[k] if labels else None)
    w.close()
    return str(path)


def square_lattice(nx, ny, d=1.0):
    """Touching disks of diameter ``d`` on a square lattice, rows from y = d/2.

    Returns x, y (nx*ny,) and the horizontal and vertical neighbour pairs
    (i, j) with i to the right of / above j (periodic in x, Lx = nx d).
    """
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny))
    ix, iy = ix.ravel(), iy.ravel()
    x = (ix + 0.5) * d
    y = (iy + 0.5) * d
    idx = iy * nx + ix
    right = iy * nx + (ix + 1) % nx
    horiz = np.stack([right, idx], axis=1)
    up = iy < ny - 1
    vert = np.stack([idx[up] + nx, idx[up]], axis=1)
    return x, y, horiz, vert


def plate_layer(Lx, H, rows_y):
    """A thin-layer geometry: bottom plate grains (diameter 2) at y = 1, top plate
    at y = H, free grains (diameter 1) in rows at heights ``rows_y``.

    Returns x, y, radius, body and the index arrays of the free grains per row.
    """
    npl = int(Lx // 2)
    xs = [np.arange(npl) * 2.0 + 1.0, np.arange(npl) * 2.0 + 1.0]
    ys = [np.full(npl, 1.0), np.full(npl, float(H))]
    rs = [np.ones(npl), np.ones(npl)]
    bs = [np.full(npl, 1), np.full(npl, 2)]
    rows = []
    start = 2 * npl
    for yr in rows_y:
        nfree = int(Lx)
        xs.append(np.arange(nfree) + 0.5)
        ys.append(np.full(nfree, float(yr)))
        rs.append(np.full(nfree, 0.5))
        bs.append(np.zeros(nfree, int))
        rows.append(np.arange(start, start + nfree))
        start += nfree
    order = [0, 1] + list(range(2, 2 + len(rows_y)))
    x = np.concatenate([xs[k] for k in order])
    y = np.concatenate([ys[k] for k in order])
    r = np.concatenate([rs[k] for k in order])
    b = np.concatenate([bs[k] for k in order])
    return x, y, r, b, rows
