"""Geometry snapshots (paper Figs. 1 and 12): grains coloured by speed and by solid contacts.

Reads one frame of an AMBER-convention trajectory (interfaces.md section 2)
with netCDF4 directly, so only that frame's data are loaded.
"""

import json
from pathlib import Path

import netCDF4
import numpy as np
from matplotlib.collections import EllipseCollection

from grainflow.plots.style import FigureResult, new_figure, no_data


def read_snapshot(path, frame=None):
    """One frame of a trajectory: dict of x, y, vx, vy, radius, body (N,), Lx, time,
    solid_count (N,) or None when the file has no contacts, and the scene attrs.

    frame: index; None picks the frame with the largest ``applied_delta`` (a
    flowing state of a thin ramp) if that label exists, else the last frame.
    """
    path = Path(path)
    with netCDF4.Dataset(path) as nc:
        nframes = len(nc.dimensions["frame"])
        if nframes == 0:
            raise ValueError(f"trajectory {path} has no frames")
        if frame is None:
            if "applied_delta" in nc.variables:
                frame = int(np.nanargmax(np.asarray(nc["applied_delta"][:], dtype=float)))
            else:
                frame = nframes - 1
        if not -nframes <= frame < nframes:
            raise ValueError(f"frame {frame} out of range [0, {nframes}) in {path}")
        frame = frame % nframes
        xyz = np.asarray(nc["coordinates"][frame], dtype=float)
        vel = np.asarray(nc["velocities"][frame], dtype=float)
        snap = {
            "x": xyz[:, 0], "y": xyz[:, 1], "vx": vel[:, 0], "vy": vel[:, 1],
            "radius": np.asarray(nc["radius"][:], dtype=float),
            "body": np.asarray(nc["body"][:], dtype=np.int8),
            "Lx": float(nc["cell_lengths"][frame][0]),
            "time": float(nc["time"][frame]),
            "frame": frame,
            "attrs": {k: nc.getncattr(k) for k in nc.ncattrs()},
            "solid_count": None,
        }
        if "contact_start" in nc.variables and "contact_solid" in nc.variables:
            start = int(nc["contact_start"][frame])
            count = int(nc["contact_count"][frame])
            ci = np.asarray(nc["contact_i"][start:start + count], dtype=np.int64)
            cj = np.asarray(nc["contact_j"][start:start + count], dtype=np.int64)
            solid = np.asarray(nc["contact_solid"][start:start + count]).astype(bool)
            n = snap["radius"].size
            snap["solid_count"] = (np.bincount(ci[solid], minlength=n) + np.bincount(cj[solid], minlength=n))
    return snap


def _scene_pressure(path):
    """The thin-layer pressure of a trajectory: global attribute P, else the scene's, else None."""
    with netCDF4.Dataset(path) as nc:
        if "P" in nc.ncattrs():
            return float(nc.getncattr("P"))
        scene = nc.getncattr("scene") if "scene" in nc.ncattrs() else "{}"
    try:
        scene = json.loads(scene)
    except (TypeError, json.JSONDecodeError):
        scene = {}
    for where in (scene, scene.get("geometry", {}) if isinstance(scene, dict) else {}):
        if isinstance(where, dict) and where.get("P") is not None:
            return float(where["P"])
    return None


def _disks(ax, snap, values, cmap, vmin, vmax):
    """Draw free grains coloured by values and plate grains in grey, with periodic images."""
    x, y, R, body, Lx = snap["x"], snap["y"], snap["radius"], snap["body"], snap["Lx"]
    x = np.mod(x, Lx)
    free = body == 0
    img = free & ((x < R) | (x > Lx - R))
    xs = np.concatenate([x, np.where(x[img] < R[img], x[img] + Lx, x[img] - Lx)])
    ys = np.concatenate([y, y[img]])
    Rs = np.concatenate([R, R[img]])
    vs = np.concatenate([values, values[img]])
    fr = np.concatenate([free, np.ones(np.count_nonzero(img), bool)])
    coll = EllipseCollection(2 * Rs[fr], 2 * Rs[fr], 0.0, units="xy", offsets=np.column_stack([xs[fr], ys[fr]]),
                             offset_transform=ax.transData, cmap=cmap, edgecolors="none")
    coll.set_array(vs[fr])
    coll.set_clim(vmin, vmax)
    ax.add_collection(coll)
    pl = ~fr
    ax.add_collection(EllipseCollection(2 * Rs[pl], 2 * Rs[pl], 0.0, units="xy",
                                        offsets=np.column_stack([xs[pl], ys[pl]]), offset_transform=ax.transData,
                                        facecolors="0.45", edgecolors="0.2", linewidths=0.3))
    ax.set_xlim(0, Lx)
    ax.set_ylim(np.min(y - R) - 0.5, np.max(y + R) + 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel(r"$x$ [$d$]")
    ax.set_ylabel(r"$y$ [$d$]")
    return coll


def snapshot_figure(snap, title):
    """Two panels of one snapshot: speed |v| and number of solid contacts per grain.

    A wide box (L_x more than twice its height) stacks the panels, a tall one puts
    them side by side; panel sizes follow the box's aspect ratio.
    """
    height = float(np.ptp(snap["y"]) + 2 * snap["radius"].max())
    aspect = snap["Lx"] / max(height, 1e-9)
    if aspect > 2.0:
        w = 9.0
        fig, axes = new_figure(1, 2, width=w, height=max(1.5, w / aspect) + 0.8)
    else:
        h = 6.0
        fig, axes = new_figure(2, 1, width=max(2.0, h * aspect) + 1.6, height=h)
    res = FigureResult(fig)
    speed = np.hypot(snap["vx"], snap["vy"])
    free = snap["body"] == 0
    vmax = float(np.percentile(speed[free], 98)) if np.any(free) else 1.0
    c = _disks(axes[0], snap, speed, "magma", 0.0, max(vmax, 1e-12))
    fig.colorbar(c, ax=axes[0], label=r"$|v|$ [$\sqrt{gd}$]", shrink=0.8, pad=0.02)
    if snap["solid_count"] is None:
        no_data(axes[1], "trajectory holds no contacts")
        res.notes.append("The trajectory records no contacts: solid-contact panel empty.")
    else:
        n = snap["solid_count"].astype(float)
        c = _disks(axes[1], snap, n, "viridis", 0.0, max(float(n[free].max()) if np.any(free) else 1.0, 1.0))
        fig.colorbar(c, ax=axes[1], label="solid contacts per grain", shrink=0.8, pad=0.02)
        res.facts["mean_solid_contacts"] = float(n[free].mean()) if np.any(free) else None
    res.facts.update(time=snap["time"], frame=snap["frame"], N=int(np.count_nonzero(free)))
    fig.suptitle(f"{title}, t = {snap['time']:.4g} (frame {snap['frame']})", fontsize=10)
    return res


def plot_geometry_thin(inp):
    """Snapshot of the thin layer at P = 40 (else the highest P) in its most sheared frame."""
    if not inp.trajectories:
        fig, (ax,) = new_figure(1)
        no_data(ax, "no thin-layer trajectory")
        return FigureResult(fig, notes=["No thin-layer trajectory available."])
    by_p = {p: t for t in inp.trajectories if (p := _scene_pressure(t)) is not None}
    path = by_p.get(40.0) or (by_p[max(by_p)] if by_p else inp.trajectories[-1])
    snap = read_snapshot(path)
    P = _scene_pressure(path)
    res = snapshot_figure(snap, f"Thin Couette layer{f', P = {P:g}' if P is not None else ''} ({Path(path).name})")
    res.facts["trajectory"] = str(path)
    return res


def plot_geometry_deep(inp):
    """Snapshot of a deep layer (P10V50 if present, else the first run) in its last frame."""
    if not inp.trajectories:
        fig, (ax,) = new_figure(1)
        no_data(ax, "no deep-layer trajectory")
        return FigureResult(fig, notes=["No deep-layer trajectory available."])
    named = {Path(t).stem: t for t in inp.trajectories}
    path = named.get("P10V50", inp.trajectories[0])
    snap = read_snapshot(path, frame=-1)
    res = snapshot_figure(snap, f"Deep layer {Path(path).stem}")
    res.facts["trajectory"] = str(path)
    return res
