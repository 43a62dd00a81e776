"""Yield thresholds of the thin Couette ramps (the paper's Fig. 3): ``thin_thresholds.json``.

Rule, per pressure P, on the steps of each branch in time order (thresholds as
|sigma_yx| = applied_delta * P, the applied F/L_x):

- sigma_1 (flow starts, up branch): midpoint between the step that starts the
  last run of "flowing" steps and the (non-flowing) step before it; stderr =
  half their difference (the bracket).  Flowing steps at the very start of the
  ramp, before the layer first jams, are settling and are noted, not used.
- sigma_2 (flow stops, down branch): midpoint between the last "flowing" step
  of the first flowing run and the step after it; stderr likewise.
- "intermittent" steps are not "flowing": they are counted separately per branch
  (n_intermittent_up/down), and sigma_1_onset is the midpoint before the first
  step after a "jammed" one that is not "jammed" (flow onset including
  intermittent flow), when that differs from sigma_1.
- gamma_dot_jump, rho_jump: values at the first flowing up step (just above
  yield), with their reduced standard errors and a block bootstrap;
  gamma_dot_change, rho_change: the change across the yield bracket.
- gamma_dot_stop, rho_stop: values at the last flowing down step.

The thresholds come from categorical flow states, so they have no block
bootstrap (bootstrap_stderr is null); the bracket is their uncertainty.
"""

import numpy as np

from grainflow.fit.common import pressure_key
from grainflow.fit.data import RATE_UNITS, STRESS_UNITS, arr, se, thin_steps
from grainflow.fit.driver import Core, Value, finite_range

__all__ = ["core", "METHOD", "PARAMS", "GROUPS", "branch_thresholds"]

#: the groups of reduced files this fit reads
GROUPS = ("thin",)
PARAMS = {}

METHOD = ("sigma_1/sigma_2: midpoint of the applied |sigma_yx| = delta P between the last non-flowing and "
          "first flowing up step / last flowing and first non-flowing down step, stderr = half the step; "
          "intermittent steps counted separately; values at yield with reduced se and block bootstrap")


def branch_thresholds(state):
    """Indices (into one up branch, in time order) of the yield step and of the flow onset.

    The yield step starts the last run of consecutive "flowing" steps that is
    preceded by a non-flowing step (flow at the very first steps, before the
    layer has jammed once, is settling, not yield); the onset is the first step
    after a "jammed" one that is not "jammed".  None where there is none.
    state: str array of flow_state.
    """
    flowing = state == "flowing"
    starts = [i for i in range(1, state.size) if flowing[i] and not flowing[i - 1]]
    i_start = starts[-1] if starts else None
    onsets = [i for i in range(1, state.size) if state[i] != "jammed" and state[i - 1] == "jammed"]
    if i_start is not None:
        onsets = [i for i in onsets if i <= i_start]
    i_onset = onsets[-1] if onsets else None
    return i_start, i_onset


def flowing_before_jam(state):
    """True if the branch starts with "flowing" steps (before any non-flowing one)."""
    return bool(state.size and state[0] == "flowing")


def _bracket(delta, i, j, P):
    """Midpoint and half-difference of applied stresses at steps i, j."""
    a, b = delta[i] * P, delta[j] * P
    return 0.5 * (a + b), 0.5 * abs(b - a)


def core(thin, deep, params):
    """Thresholds and yield values for every thin file (the deep group is unused)."""
    values, residuals, ranges = {}, {}, {}
    n_points = {}
    for ds in thin:
        lab = thin_steps(ds)
        P, key = lab["P"], pressure_key(lab["P"])
        gd, gd_se = arr(ds, "gamma_dot"), se(ds, "gamma_dot")
        rho, rho_se = arr(ds, "rho"), se(ds, "rho")
        up = np.flatnonzero(lab["direction"] == "up")
        down = np.flatnonzero(lab["direction"] == "down")
        ranges[f"P{key}"] = {"applied_sigma": finite_range(lab["delta"] * P), "n_up": int(up.size),
                             "n_down": int(down.size)}
        n_points[f"P{key}"] = int(up.size + down.size)
        st_up, st_down = lab["state"][up], lab["state"][down]
        values[f"n_intermittent_up_P{key}"] = Value(int(np.sum(st_up == "intermittent")), None, "1",
                                                    "intermittent steps on the up branch", boot=False)
        values[f"n_intermittent_down_P{key}"] = Value(int(np.sum(st_down == "intermittent")), None, "1",
                                                      "intermittent steps on the down branch", boot=False)
        i_start, i_onset = branch_thresholds(st_up)
        notes = []
        if flowing_before_jam(st_up):
            notes.append("flow at the first up step(s) before the layer jammed (settling); not yield")
        if i_start is None:
            notes.append("no flowing step after a non-flowing one on the up branch: sigma_1 not reached")
        else:
            a, b = up[i_start - 1], up[i_start]
            s1, h1 = _bracket(lab["delta"], a, b, P)
            values[f"sigma_1_P{key}"] = Value(s1, h1, STRESS_UNITS,
                                              f"|sigma_yx| where flow starts on the up branch at P = {key}", False)
            values[f"gamma_dot_jump_P{key}"] = Value(gd[b], gd_se[b], RATE_UNITS,
                                                     "gamma_dot at the first flowing up step (just above yield)")
            values[f"rho_jump_P{key}"] = Value(rho[b], rho_se[b], "1",
                                               "rho at the first flowing up step (just above yield)")
            values[f"gamma_dot_change_P{key}"] = Value(gd[b] - gd[a], np.hypot(gd_se[a], gd_se[b]), RATE_UNITS,
                                                       "change of gamma_dot across the yield bracket")
            values[f"rho_change_P{key}"] = Value(rho[b] - rho[a], np.hypot(rho_se[a], rho_se[b]), "1",
                                                 "change of rho across the yield bracket")
        if i_onset is not None and i_onset > 0 and i_onset != i_start:
            s0, h0 = _bracket(lab["delta"], up[i_onset - 1], up[i_onset], P)
            values[f"sigma_1_onset_P{key}"] = Value(s0, h0, STRESS_UNITS,
                                                    "|sigma_yx| of the first non-jammed up step (intermittent)",
                                                    False)
        fl = st_down == "flowing"
        if fl.any():
            first = int(np.argmax(fl))
            after = np.flatnonzero(~fl[first:])
            if after.size:
                j = first + int(after[0])
                a, b = down[j - 1], down[j]
                s2, h2 = _bracket(lab["delta"], a, b, P)
                values[f"sigma_2_P{key}"] = Value(s2, h2, STRESS_UNITS,
                                                  f"|sigma_yx| where flow stops on the down branch at P = {key}",
                                                  False)
                values[f"gamma_dot_stop_P{key}"] = Value(gd[a], gd_se[a], RATE_UNITS,
                                                         "gamma_dot at the last flowing down step")
                values[f"rho_stop_P{key}"] = Value(rho[a], rho_se[a], "1", "rho at the last flowing down step")
            else:
                notes.append("the down branch never jams: sigma_2 below the ramp end")
        else:
            notes.append("no flowing step on the down branch")
        residuals[f"P{key}"] = {"notes": notes, "flow_state_up": st_up.tolist(),
                                "flow_state_down": st_down.tolist()}
    if not thin:
        raise ValueError("fit thresholds needs at least one --thin file")
    return Core(values, ranges, residuals, n_points)
