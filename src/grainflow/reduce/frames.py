"""Reading trajectory files (interfaces.md section 2) in bounded chunks of frames.

Files are opened and checked by :func:`grainflow.io.open_trajectory` (lazy
xarray; truncated, incomplete or corrupt files raise ``TrajectoryError``, a
ValueError).  Only what the reductions need is read: per-atom radius and body
once, the small per-frame variables (time, labels, plate state) once, and
coordinates, velocities and the contacts of at most ``chunk_frames`` frames at a
time, for any subset of frames (unlike :func:`grainflow.io.iter_frames`, which
loads every variable of every frame).
"""

import json
from dataclasses import dataclass, field

import numpy as np

from grainflow.io import open_trajectory

#: per-frame label variables a trajectory may carry (read when present)
LABELS = ("ramp_step", "ramp_direction", "applied_delta", "branch", "time_since_kick", "phase")
#: per-frame plate variables, shape (frame, plate)
PLATE_VARS = ("plate_x", "plate_y", "plate_vx", "plate_vy", "plate_fx", "plate_fy",
              "plate_fx_mean", "plate_fy_mean", "applied_fx", "applied_fy")
#: contact variables of the ragged array
CONTACT_VARS = ("contact_i", "contact_j", "contact_fn", "contact_ft", "contact_solid")


@dataclass
class Header:
    """Everything about a trajectory except the per-frame atom and contact data.

    ``radius``, ``mass`` (N,) float64, ``body`` (N,) int8, ``Lx`` (d), ``time``
    (F,), ``labels`` and ``plates`` dicts of per-frame arrays (plates (F, 2),
    bottom then top), ``attrs`` the global attributes, ``scene`` the parsed
    scene JSON (empty dict when absent), ``contact_start``/``contact_count`` (F,).
    """

    path: str
    radius: np.ndarray
    mass: np.ndarray
    body: np.ndarray
    Lx: float
    time: np.ndarray
    labels: dict
    plates: dict
    attrs: dict
    scene: dict
    contact_start: np.ndarray
    contact_count: np.ndarray
    y_first: np.ndarray = field(repr=False)

    @property
    def n_frames(self):
        """Number of frames."""
        return int(self.time.shape[0])

    @property
    def n_atoms(self):
        """Number of atoms (plate grains included)."""
        return int(self.radius.shape[0])


@dataclass
class Chunk:
    """Frames ``start .. start + k - 1``: positions/velocities (k, N) float64,
    contacts flattened over the chunk with ``cframe`` (index of the frame in the
    chunk), ``ci, cj`` (atom ids), ``fn, ft`` (float64), ``solid`` (bool)."""

    start: int
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    cframe: np.ndarray
    ci: np.ndarray
    cj: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    solid: np.ndarray


def read_header(path):
    """Read the :class:`Header` of the trajectory at ``path``.

    Raises ValueError naming the file when it is incomplete (``complete`` != 1)
    or misses a variable the reductions need.
    """
    with open_trajectory(path) as ds:
        attrs = dict(ds.attrs)
        need = ("radius", "body", "time", "coordinates", "velocities", "cell_lengths",
                "contact_count", "contact_start") + CONTACT_VARS
        missing = [v for v in need if v not in ds.variables]
        if missing:
            raise ValueError(f"trajectory {path} lacks the variables {missing} "
                             "(reductions need velocities and contacts)")
        radius = ds["radius"].values.astype(np.float64)
        mass = ds["mass"].values.astype(np.float64)
        body = ds["body"].values.astype(np.int8)
        time = ds["time"].values.astype(np.float64)
        nf = time.shape[0]
        cell = ds["cell_lengths"].values.astype(np.float64)
        if nf == 0:
            raise ValueError(f"trajectory {path} has no frames")
        Lx = float(cell[0, 0])
        if not np.allclose(cell[:, 0], Lx, rtol=1e-6):
            raise ValueError(f"trajectory {path}: cell length Lx changes between frames; "
                             "the reductions need a constant Lx")
        labels = {k: ds[k].values for k in LABELS if k in ds.variables}
        plates = {k: ds[k].values.astype(np.float64) for k in PLATE_VARS if k in ds.variables}
        start = ds["contact_start"].values.astype(np.int64)
        count = ds["contact_count"].values.astype(np.int64)
        y_first = ds["coordinates"][0, :, 1].values.astype(np.float64)
    scene = attrs.get("scene", "{}")
    try:
        scene = json.loads(scene) if isinstance(scene, str) else {}
    except json.JSONDecodeError as err:
        raise ValueError(f"trajectory {path}: global attribute scene is not JSON: {err}") from err
    return Header(path, radius, mass, body, Lx, time, labels, plates, attrs, scene,
                  start, count, y_first)


def iter_chunks(header, frames, chunk_frames):
    """Yield :class:`Chunk` s for the sorted frame indices ``frames``.

    Consecutive runs of frame indices are read as contiguous slices of at most
    ``chunk_frames`` frames, so memory is bounded by the chunk size.
    """
    frames = np.asarray(frames, dtype=np.int64)
    if frames.size == 0:
        return
    breaks = np.flatnonzero(np.diff(frames) != 1) + 1
    runs = np.split(frames, breaks)
    with open_trajectory(header.path) as ds:
        for run in runs:
            for a in range(0, run.size, chunk_frames):
                f0 = int(run[a])
                f1 = int(run[min(a + chunk_frames, run.size) - 1]) + 1
                yield _read_chunk(ds, header, f0, f1)


def _read_chunk(ds, header, f0, f1):
    xy = ds["coordinates"][f0:f1, :, 0:2].values.astype(np.float64)
    v = ds["velocities"][f0:f1, :, 0:2].values.astype(np.float64)
    counts = header.contact_count[f0:f1]
    c0 = int(header.contact_start[f0])
    c1 = int(header.contact_start[f1 - 1] + counts[-1])
    if c1 > c0:
        ci = ds["contact_i"][c0:c1].values.astype(np.int64)
        cj = ds["contact_j"][c0:c1].values.astype(np.int64)
        fn = ds["contact_fn"][c0:c1].values.astype(np.float64)
        ft = ds["contact_ft"][c0:c1].values.astype(np.float64)
        solid = ds["contact_solid"][c0:c1].values != 0
        cframe = np.repeat(np.arange(f1 - f0), counts)  # the ragged index is contiguous
    else:
        ci = cj = cframe = np.zeros(0, dtype=np.int64)
        fn = ft = np.zeros(0)
        solid = np.zeros(0, dtype=bool)
    n = header.n_atoms
    if ci.size and (ci.min() < 0 or cj.min() < 0 or ci.max() >= n or cj.max() >= n):
        raise ValueError(f"trajectory {header.path}: contact atom ids out of range 0..{n - 1} "
                         f"in frames {f0}..{f1 - 1}")
    return Chunk(f0, xy[..., 0], xy[..., 1], v[..., 0], v[..., 1], cframe, ci, cj, fn, ft, solid)
