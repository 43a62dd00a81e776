"""Deep layer: vertical profiles over the steady production window (frames with phase = 1).

Every field of :mod:`grainflow.reduce.fields` per bin, time-averaged over the
window (ratios of averages, kinetic part against each bin's mean velocity),
with standard errors and block values.  gamma_dot(y) = du/dy of the mean
profile by central differences (np.gradient), NaN outside the bulk (bins closer
than bulk_margin to a plate surface).  The plate shear stress is
sigma_yx_plate = <plate_fx_mean(top)> / Lx, the x force on the top plate from
the grains per length averaged over every step of the window: negative when
the top plate is dragged in +x, like sigma_yx.  Force balance makes sigma_yx
uniform in y in a steady state, so the bed average over the bulk bins
(sigma_yx_bed) must agree with it: both are reported with their difference and
its error, and ``sigma_yx_best`` is the one with the smaller error.  The plate
reading's error comes from blocks of its own correlation time
(``sigma_yx_plate_tau``, ``sigma_yx_plate_se_reliable``), and so does every bin
of every profile (``{X}_se`` from ``{X}_tau``, flagged by ``{X}_se_reliable``):
the stresses of a sheared bin decorrelate within a time unit where the packing
of the creeping bed below drifts over the window.  The block values
(``{X}_blocks``) share one plan, the slowest bulk bin's (``n_blocks``,
``block_frames``, ``tau_int``).  The
trajectory's run attributes (run, P_e, drive, V or F_t) and its steady-state
verdict (steady, steady_reached, window_steady, steady_test) are copied; a file
without them is refused.
"""

import json

import numpy as np
import xarray as xr

from grainflow.reduce.blocking import autocorr_time, block_means, block_se, plan_blocks
from grainflow.reduce.estimate import column_errors, estimate
from grainflow.reduce.fields import FIELD_NAMES, META, fields, fluctuate, mean_velocity
from grainflow.reduce.frames import read_header
from grainflow.reduce.layout import (EXTRA_META, EXTRA_NAMES, accumulate, common_attrs, plate_extras,
                                     frame_interval, make_layout, split)
from grainflow.reduce.output import put_estimate
from grainflow.reduce.params import parse_params

PROFILE_NAMES = FIELD_NAMES + ("gamma_dot",)
TAU_KEYS = ("nu", "u", "rho", "Z", "sigma_yx", "sigma_yy")

#: global attributes every deep trajectory carries (written by scenes.protocols.DeepRun)
RUN_ATTRS = ("run", "P_e", "drive")
#: the steadiness attributes a deep trajectory carries
STEADY_ATTRS = ("steady", "steady_reached", "window_steady", "steady_test", "runaway")
#: what a stress claim rests on: the plate stress, the bed's force balance (no momentum
#: taken up) and, for a force drive, the plate's velocity
STRESS_OBSERVABLES = ("sigma_yx_plate", "momentum_uptake", "plate_vx")


def unsteady_observables(steady_test):
    """The observables that failed the run's last transient test or its window test
    (``steady_test``: the trajectory's JSON attribute), sorted; a missing test fails all."""
    tests = json.loads(steady_test)
    failed = set()
    for part in ("transient", "window"):
        result = tests.get(part)
        if not result:
            return ["(no " + part + " test)"]
        failed |= {k for k, v in result.items() if isinstance(v, dict) and v.get("result") != "agree"}
    return sorted(failed)


def stress_steady(steady_test, runaway):
    """1 when the plate stress (and a force-driven plate's velocity) agreed in both of the
    run's halves tests and the run did not run away, else 0: a claim on the stress rests on
    the stress's own steadiness, even where the bed below still creeps."""
    blocking = [name for name in unsteady_observables(steady_test)
                if name in STRESS_OBSERVABLES or name.startswith("(no ")]
    return int(not runaway and not blocking)


def run_attr(hdr, name):
    """The global attribute ``name`` of a deep trajectory; a missing one is an error naming the file."""
    if name not in hdr.attrs:
        raise ValueError(f"deep trajectory {hdr.path} lacks the global attribute {name!r} "
                         f"(every deep run writes {RUN_ATTRS + STEADY_ATTRS})")
    return hdr.attrs[name]


def bed_average_fields(layout, bulk, u_fixed):
    """The field function of the bed average of sigma_yx over the ``bulk`` bins
    (force balance makes sigma_yx uniform in y in a steady state, so this must
    equal the top plate's reading) [m g / d]."""
    nb = layout.bins.n

    def g(vec):
        mom, _ = split(vec, nb)
        syx = fields(fluctuate(mom, u_fixed), layout.bins.area)["sigma_yx"][..., bulk]
        with np.errstate(invalid="ignore"):
            return {"sigma_yx_bed": np.nanmean(syx, axis=-1) if syx.shape[-1] else
                    np.full(syx.shape[:-1], np.nan)}

    return g


def series_error(series, block_factor, min_blocks):
    """Standard error of the mean of a scalar series (one value per frame), from
    blocks of its own correlation time: a scalar such as the plate force or the bed
    average decorrelates far faster than the slowest bin of the profiles, whose time
    sets the blocks of every profile.  Returns (se, tau in frames, reliable)."""
    x = np.asarray(series, dtype=float)
    tau = float(autocorr_time(x))
    plan = plan_blocks(x.size, tau, block_factor, min_blocks)
    se = float(block_se(block_means(x, plan), plan, frame_values=x))
    return se, tau, bool(plan.reliable)


def scene_tolerance(hdr):
    """The steady-state tolerance (z) of the run's scene (protocol.steady_tolerance),
    which the force balance is judged against too; a trajectory without it is refused."""
    try:
        return float(hdr.scene["protocol"]["steady_tolerance"])
    except (KeyError, TypeError):
        raise ValueError(f"deep trajectory {hdr.path}: its scene attribute has no "
                         "protocol.steady_tolerance (every deep scene sets it)") from None


def force_balanced(z, tolerance):
    """True when the plate and bed readings of sigma_yx agree: their difference is
    within ``tolerance`` combined standard errors (``z``); a z that is not finite
    (no error to judge by) is not a balance."""
    return bool(np.isfinite(z) and z <= tolerance)


def profile_fields(layout, bulk, u_fixed):
    """The field function g(x) of a profile window."""
    nb = layout.bins.n
    yc = layout.bins.centres

    def g(vec):
        mom, extra = split(vec, nb)
        out = fields(fluctuate(mom, u_fixed), layout.bins.area)
        gd = np.gradient(mean_velocity(mom)[..., 0], yc, axis=-1) if nb > 1 else np.full(
            mom.shape[:-1], np.nan)
        out["gamma_dot"] = np.where(bulk, gd, np.nan)
        for k, name in enumerate(EXTRA_NAMES):
            out[name] = extra[..., k]
        return out

    return g


def reduce_deep(path, params=None):
    """Reduce a deep-layer trajectory to vertical profiles (xarray.Dataset).

    ``path`` a trajectory with the ``phase`` label; the profiles average the
    frames with phase = 1.  Output layout: interfaces.md section 3.
    """
    p = parse_params(params)
    hdr = read_header(path)
    if "phase" not in hdr.labels:
        raise ValueError(f"trajectory {path} lacks the phase label")
    window = np.where(hdr.labels["phase"].astype(np.int64) == 1, 0, -1)
    frames = np.flatnonzero(window == 0)
    if frames.size == 0:
        raise ValueError(f"trajectory {path} has no frame with phase = 1 (steady window)")
    layout = make_layout(hdr, p.bin_height, frames)
    (store,) = accumulate(hdr, layout, window, 1, p.chunk_frames)
    bulk = layout.bulk(frames, p.bulk_margin)
    mom, _ = split(store.mean, layout.bins.n)
    g = profile_fields(layout, bulk, mean_velocity(mom))
    tau_cols = {name: bulk for name in TAU_KEYS}
    tau_cols["sigma_yx_plate"] = None
    est = estimate(store, g, tau_cols, p.block_factor, p.min_blocks)
    columns = column_errors(store, g, p.block_factor, p.min_blocks)
    plate = series_error(plate_extras(hdr)[frames, 0], p.block_factor, p.min_blocks)
    bed_est = estimate(store, bed_average_fields(layout, bulk, mean_velocity(mom)),
                       {"sigma_yx_bed": None}, p.block_factor, p.min_blocks)
    bed = (float(bed_est.mean["sigma_yx_bed"]), float(bed_est.se["sigma_yx_bed"]))
    return _assemble(hdr, layout, p, est, columns, frames, bulk, plate, bed)


def _assemble(hdr, layout, p, est, columns, frames, bulk, plate, bed):
    yc = layout.bins.centres
    y_bottom = float(np.mean(layout.bottom[frames]))
    y_top = float(np.mean(layout.top[frames]))
    coords = {
        "y": ("y", yc, {"units": "d", "long_name": "bin centre height"}),
        "height": ("y", yc - y_bottom, {"units": "d",
                                        "long_name": "height above the bottom plate surface"}),
    }
    ds = xr.Dataset(coords=coords)
    col_se, col_tau, col_reliable = columns
    # each bin's own error; where its series is not finite throughout, the common plan's
    se = {k: np.where(np.isfinite(col_se[k]), col_se[k], est.se[k]) for k in est.se}
    put_estimate(ds, PROFILE_NAMES, META, est.mean, se, est.blocks, ("y",), ("block", "y"))
    dt = frame_interval(hdr.time)
    for name in PROFILE_NAMES:
        long_name = META[name][1]
        ds[f"{name}_tau"] = ("y", col_tau[name] * dt, {
            "units": "sqrt(d/g)", "long_name": f"integrated autocorrelation time of: {long_name}"})
        ds[f"{name}_se_reliable"] = ("y", col_reliable[name].astype(np.int8), {
            "units": "1", "long_name": f"1 where {name}_se comes from at least min_blocks blocks of "
            "block_factor correlation times, 0 where it is the conservative bound"})
    ds["bulk"] = ("y", bulk.astype(np.int8), {"units": "1", "long_name": "1 for bulk bins "
                                              "(at least bulk_margin from both plate surfaces)"})
    ds.attrs.update(common_attrs(hdr, p, layout))
    drive = str(run_attr(hdr, "drive"))
    attrs = {
        "title": "deep layer: vertical profiles over the steady window (phase = 1)",
        "run": str(run_attr(hdr, "run")),
        "P_e": float(run_attr(hdr, "P_e")),
        "drive": drive,
        "V": float(run_attr(hdr, "V")) if drive == "velocity" else float("nan"),
        "F": float(run_attr(hdr, "F_t")) if drive == "force" else float("nan"),
        "steady_start": float(hdr.time[frames[0]]),
        "window": float(hdr.time[frames[-1]] - hdr.time[frames[0]]),
        "n_frames": int(est.n_frames),
        "n_blocks": int(est.plan.count),
        "block_frames": int(est.plan.length * est.m),
        "tau_int": float(est.tau * dt),
        # every bulk bin of the fields that set the blocks has an error from enough blocks
        "se_reliable": int(all(col_reliable[k][bulk].all() for k in TAU_KEYS)),
        "y_bottom_surface": y_bottom,
        "y_top_surface": y_top,
    }
    for name in TAU_KEYS:
        attrs[f"se_reliable_fraction_{name}"] = float(col_reliable[name][bulk].mean()) if bulk.any() else 0.0
    for name in STEADY_ATTRS:
        value = run_attr(hdr, name)
        attrs[name] = str(value) if name == "steady_test" else int(value)
    attrs["unsteady_observables"] = ", ".join(unsteady_observables(attrs["steady_test"]))
    attrs["steady_stress"] = stress_steady(attrs["steady_test"], attrs["runaway"])
    pl = hdr.plates
    attrs["P_e_applied"] = (float(abs(np.mean(pl["applied_fy"][frames, 1])) / hdr.Lx)
                            if "applied_fy" in pl else float("nan"))
    attrs["F_applied"] = float(np.mean(pl["applied_fx"][frames, 1])) if "applied_fx" in pl else float("nan")
    for name in EXTRA_NAMES:
        attrs[name] = float(est.mean[name])
        attrs[f"{name}_se"] = float(est.se[name])
    attrs["sigma_yx_plate_se"], tau_plate, reliable = plate
    attrs["sigma_yx_plate_tau"] = tau_plate * dt
    attrs["sigma_yx_plate_se_reliable"] = int(reliable)
    bed, bed_se = bed
    plate, plate_se = attrs["sigma_yx_plate"], attrs["sigma_yx_plate_se"]
    diff_se = float(np.hypot(plate_se, bed_se))
    z = abs(plate - bed) / diff_se if diff_se > 0 else float("nan")
    balanced = force_balanced(z, scene_tolerance(hdr))
    if not balanced:  # a bed still taking up momentum is not a steady state, nor its stress
        attrs["steady"] = attrs["steady_stress"] = 0
        attrs["unsteady_observables"] = ", ".join(
            [n for n in attrs["unsteady_observables"].split(", ") if n] + ["force balance"])
    attrs.update({
        "sigma_yx_bed": bed, "sigma_yx_bed_se": bed_se,
        "sigma_yx_plate_minus_bed": plate - bed, "sigma_yx_plate_minus_bed_se": diff_se,
        "sigma_yx_balance_z": z, "force_balanced": int(balanced),
        # the better-determined of the two readings of the same stress (force balance)
        # (a bed error of 0 means no contact or velocity fluctuation was seen: not a measurement)
        "sigma_yx_best_source": "bed" if 0 < bed_se < plate_se else "plate",
    })
    attrs["sigma_yx_best"] = plate if attrs["sigma_yx_best_source"] == "plate" else bed
    attrs["sigma_yx_best_se"] = plate_se if attrs["sigma_yx_best_source"] == "plate" else bed_se
    ds.attrs.update(attrs)
    for name in EXTRA_NAMES:
        units, long_name = EXTRA_META[name]
        ds[f"{name}_blocks"] = ("block", est.blocks[name], {"units": units, "long_name": long_name
                                                            + ": mean over each time block"})
    return ds
