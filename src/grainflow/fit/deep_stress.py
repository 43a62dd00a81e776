"""Deep-layer shear stress per run vs Table 1, and the Bagnold exponent: ``deep_stress.json``.

- sigma_yx_{run} = -sigma_yx_best (positive): the better determined of the top
  plate's time-averaged x force per length and the bed average of sigma_yx
  (force balance makes them the same stress; the reduced file says which it
  is), beside Table 1's last column (the ``table1`` entry: paper value,
  difference, z = difference / se, the source, the plate and bed values and
  their difference in combined standard errors, and whether the run is
  steady).  ``steady_runs`` lists each run's steadiness: a value of a run that is
  not steady is kept, but the claims do not call it established.
- sigma_yx_profile_{run}: weighted mean of -sigma_yx(y) over the bed bins (the
  momentum balance makes it constant in y); profile_rel_spread_{run}: rms
  deviation of the profile from that mean relative to it.
- bagnold_exponent(_{run}): slope b of ln R = ln c + b ln gamma_dot, R the Reynolds
  (kinetic) shear stress sigma_k_yx with the sign of the total shear stress,
  over bed bins with gamma_dot > 2 se and R > 2 se (errors in both coordinates);
  Bagnold scaling is b = 2.
"""

import numpy as np

from grainflow.fit.common import skipping, weighted_fit
from grainflow.fit.data import STRESS_UNITS, arr, deep_bins, deep_run, se
from grainflow.fit.driver import Core, Value, finite_range

__all__ = ["core", "METHOD", "PARAMS", "GROUPS", "read_table1", "reynolds_points"]

METHOD = ("-sigma_yx from the top plate force per run vs Table 1; profile mean of -sigma_yx; "
          "log-log weighted fit of the Reynolds shear stress vs gamma_dot (Bagnold exponent)")
#: the groups of reduced files this fit reads
GROUPS = ("deep",)
#: the note of a run stopped as a runaway (grainflow.scenes.protocols.DeepRun, max_plate_speed)
RUNAWAY_NOTE = ("it ran away: the force-driven plate passed max_plate_speed and kept accelerating, "
                "so no steady state exists at this drive; the run was stopped")
PARAMS = {"table": None}


def read_table1(path):
    """Table 1 (config/table1.tsv, through :func:`grainflow.config.read_table1`): dict run ->
    minus_sigma_yx (float)."""
    from grainflow.config import read_table1 as read_rows

    try:
        rows = read_rows(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"Table 1 file not found: {path}") from None
    for col in ("run", "minus_sigma_yx"):
        if rows and col not in rows[0]:
            raise ValueError(f"{path}: column {col!r} missing (have {list(rows[0])})")
    return {str(row["run"]): float(row["minus_sigma_yx"]) for row in rows}


def reynolds_points(ds):
    """(ln gamma_dot, its se, ln R, its se) of the usable bed bins of one deep run."""
    gd, gd_se = arr(ds, "gamma_dot"), se(ds, "gamma_dot")
    bed = deep_bins(ds)
    sign = np.sign(np.nanmedian(arr(ds, "sigma_yx")[bed])) or -1.0
    R, R_se = arr(ds, "sigma_k_yx") * sign, se(ds, "sigma_k_yx")
    ok = bed & (gd > 2 * gd_se) & (gd > 0) & (R > 2 * R_se) & (R > 0)
    return np.log(gd[ok]), gd_se[ok] / gd[ok], np.log(R[ok]), R_se[ok] / R[ok]


def _bagnold(x, sx, y, sy):
    return weighted_fit(lambda v, a, b: a + b * v, x, y, sy, [0.0, 2.0], sx=sx, min_points=3)


def core(thin, deep, params):
    """Per-run stresses and Bagnold exponents of the deep files."""
    if not deep:
        raise ValueError("fit deep-stress needs at least one --deep file")
    table = read_table1(params["table"]) if params.get("table") else {}
    values, residuals, ranges, n_points = {}, {}, {}, {}
    comparison, skipped, steady = {}, {}, {}
    pool = []
    for ds in deep:
        run = deep_run(ds)
        a = ds.attrs
        v, e, source = -float(a["sigma_yx_best"]), float(a["sigma_yx_best_se"]), str(a["sigma_yx_best_source"])
        steady[run] = bool(int(a["steady"]))
        runaway = bool(int(a["runaway"]))
        # the stress is judged on its own steadiness (the plate stress, and a force-driven plate's
        # velocity, agreed in both halves tests, and the bed is in force balance), even where
        # the bed below still creeps
        stress_ok = bool(int(a["steady_stress"]))
        note = RUNAWAY_NOTE if runaway else (
            f"the run is not steady in {a['unsteady_observables']}, but its stress is (the plate stress "
            "agrees in both halves tests and the bed is in force balance), so the stress is judged"
            if stress_ok and not steady[run] else "")
        values[f"sigma_yx_{run}"] = Value(v, e, STRESS_UNITS, f"-sigma_yx ({source} reading, the better "
                                          f"determined), {run}", boot=source == "plate" and "sigma_yx_plate_blocks" in ds,
                                          steady=stress_ok, note=note)
        paper = table.get(run)
        comparison[run] = {"paper": paper, "ours": v, "se": e, "source": source, "steady": steady[run],
                           "runaway": runaway, "stress_steady": stress_ok,
                           "plate": -float(a["sigma_yx_plate"]), "plate_se": float(a["sigma_yx_plate_se"]),
                           "bed": -float(a["sigma_yx_bed"]), "bed_se": float(a["sigma_yx_bed_se"]),
                           "plate_minus_bed_z": float(a["sigma_yx_balance_z"]),
                           "difference": None if paper is None else v - paper,
                           "z": None if paper is None or not e > 0 else (v - paper) / e}
        bed = deep_bins(ds)
        s, s_se = -arr(ds, "sigma_yx")[bed], se(ds, "sigma_yx")[bed]
        ok = np.isfinite(s)
        if ok.sum() >= 2:
            w = 1.0 / np.maximum(s_se[ok], 1e-3 * np.abs(s[ok]).max()) ** 2
            mean = float(np.sum(w * s[ok]) / np.sum(w))
            values[f"sigma_yx_profile_{run}"] = Value(mean, float(1 / np.sqrt(np.sum(w))), STRESS_UNITS,
                                                      f"weighted mean of -sigma_yx(y) over the bed, {run}")
            values[f"profile_rel_spread_{run}"] = Value(float(np.sqrt(np.mean((s[ok] - mean) ** 2)) / abs(mean)),
                                                        None, "1", f"rms deviation of -sigma_yx(y) / mean, {run}")
        pts = reynolds_points(ds)
        pool.append(pts)
        with skipping(skipped, f"bagnold_exponent_{run}"):
            fit = _bagnold(*pts)
            values[f"bagnold_exponent_{run}"] = Value(fit.params[1], fit.stderr[1], "1",
                                                      f"d ln sigma^R_yx / d ln gamma_dot, {run}")
            n_points[f"bagnold_exponent_{run}"] = fit.n
            residuals[f"bagnold_{run}"] = {"ln_gamma_dot": pts[0][fit.mask].tolist(),
                                           "ln_R": pts[2][fit.mask].tolist(),
                                           "data_minus_fit": (-fit.residuals).tolist(), "birge_ratio": fit.birge}
    x, sx, y, sy = (np.concatenate([p[i] for p in pool]) for i in range(4))
    with skipping(skipped, "bagnold_exponent"):
        fit = _bagnold(x, sx, y, sy)
        values["bagnold_exponent"] = Value(fit.params[1], fit.stderr[1], "1",
                                           "d ln sigma^R_yx / d ln gamma_dot, all runs together (Bagnold: 2)")
        values["bagnold_prefactor"] = Value(float(np.exp(fit.params[0])), float(np.exp(fit.params[0]) * fit.stderr[0]),
                                            STRESS_UNITS, "c of sigma^R_yx = c gamma_dot^b")
        n_points["bagnold_exponent"] = fit.n
        ranges["bagnold"] = {"gamma_dot": finite_range(np.exp(x)), "sigma_R": finite_range(np.exp(y))}
    return Core(values, ranges, residuals, n_points, extra={"table1": comparison, "skipped": skipped,
                                                            "steady_runs": steady})
