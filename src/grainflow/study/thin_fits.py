"""The thin-layer constants the study compares: sigma_1, sigma_2, jumps, mu_f, q.

Runs ``grainflow fit thresholds | viscosity | q-exponents`` on reduced ramp
files and returns the constants as (value, stderr) pairs; a fit that cannot
be made on the data (too few points) gives NaN with its reason, so a row is
never silently missing.
"""

import math
import os

from grainflow.config import fmt_pressure
from grainflow.study import pipeline

#: (fit command, constant key with {P}, observable name, units)
CONSTANTS = (
    ("thresholds", "sigma_1_P{P}", "sigma_1", "m g / d"),
    ("thresholds", "sigma_2_P{P}", "sigma_2", "m g / d"),
    ("thresholds", "gamma_dot_jump_P{P}", "gamma_dot_jump", "sqrt(g/d)"),
    ("thresholds", "rho_jump_P{P}", "rho_jump", "1"),
    ("thresholds", "n_intermittent_up_P{P}", "n_intermittent_up", "1"),
    ("thresholds", "n_intermittent_down_P{P}", "n_intermittent_down", "1"),
    ("viscosity", "mu_f_P{P}", "mu_f", "m / (d sqrt(g d))"),
    ("q-exponents", "alpha_thin", "q_exponent", "1"),
)


def thin_constants(reduced, P, workdir, tag, which=None):
    """Fit the constants of one reduced ramp file at pressure ``P``.

    which: observable names to keep (None: all of :data:`CONSTANTS`).
    Returns {observable: (value, stderr, units, outcome)}.
    """
    wanted = [c for c in CONSTANTS if which is None or c[2] in which]
    out, fits = {}, {}
    for cmd in dict.fromkeys(c[0] for c in wanted):
        path = os.path.join(workdir, f"{tag}_{cmd}.json")
        try:
            fits[cmd] = (pipeline.fit(cmd, [reduced], path), "ok")
        except (ValueError, RuntimeError) as err:
            fits[cmd] = ({}, f"fit failed: {err}")
    for cmd, key, name, units in wanted:
        constants, outcome = fits[cmd]
        v, se = pipeline.constant(constants, key.format(P=fmt_pressure(P)))
        if outcome == "ok" and not math.isfinite(v):
            outcome = "not in fit output (no such transition in this ramp)"
        out[name] = (v, se, units, outcome)
    return out
