"""How big and how long each knob of the study runs, per fidelity preset.

One table, :data:`SCALES`: ``SCALES[preset][knob]`` is a dict of sizes and
times (dimensionless units of docs/physics.md).  smoke runs each knob in seconds on tiny
systems (it checks that the study runs, its numbers say little); quick takes a
few minutes per knob on 2 cores; paper uses the paper's thin-layer size and
long averages.  ``tiny`` is the scale of the unit tests (smaller than smoke).
"""

import copy

#: dt = t_c / ratio for the collision, drift and thin-layer parts of the timestep knob
DT_RATIOS = (10, 20, 25, 50, 100, 200)


def _thin(n_grains, Lx, prep, settle, sample, interval, delta_step=0.1, P=40.0):
    """A thin-layer size and ramp (Ly = n_grains / Lx, the paper's density of one grain
    per unit area; delta ramped 0.1 -> 0.5 -> 0.1 in steps of delta_step)."""
    return {"n_grains": n_grains, "Lx": float(Lx), "Ly": n_grains / Lx, "P": P, "prep_time": prep,
            "delta_start": 0.1, "delta_max": 0.5, "delta_min": 0.1, "delta_step": delta_step,
            "settle_time": settle, "sample_time": sample, "sample_interval": interval}


def _probe(n_grains, Lx, prep, settle, sample, interval, delta=0.5, P=40.0):
    """A short thin-layer measurement at one delta above yield.

    delta = 0.5 is well above both thresholds (quick measured delta_1 = 0.36
    at P = 40).  At the quick scale (250 grains) neither delta resolves a dt
    bias: at 0.4 the layer flowed intermittently (block errors 30-60 %); at 0.5
    it keeps speeding up (gamma_dot 1.9 after 40 time units, 2.7 after 200), so
    its block errors are 30-300 % and a longer average does not help.  The dt
    choice then rests on the collision, the drift and the engine's t_c/20 rule."""
    return {"n_grains": n_grains, "Lx": float(Lx), "Ly": n_grains / Lx, "P": P, "prep_time": prep,
            "delta": delta, "settle_time": settle, "sample_time": sample,
            "sample_interval": interval}


def _extremes(n_grains, Lx, prep, settle, sample, interval, far_below_settle, pressure_settle,
              pressures=(1.0, 10.0, 100.0, 1000.0)):
    """The extremes knob: a thin layer (Ly = n_grains / Lx) at P = 40 and its cases' times;
    ``pressures``: the unsheared layers whose overlaps are measured."""
    return {"n_grains": n_grains, "Lx": float(Lx), "P": 40.0, "prep_time": prep,
            "settle_time": settle, "sample_time": sample, "sample_interval": interval,
            "delta_flow": 0.4, "delta_far_above": 3.0, "far_above_settle": 1.0,
            "far_above_sample": 0.5, "far_above_run_on": 20.0, "delta_far_below": 0.05,
            "far_below_settle": far_below_settle, "pressures": tuple(pressures),
            "pressure_settle": pressure_settle}


SCALES = {
    "tiny": {
        "timestep": {"ratios": (10, 20, 50), "integrators": ("verlet", "gear"),
                     "drift": {"n_grains": 12, "Lx": 8.0, "Ly": 5.0, "time": 0.3, "v_rms": 1.0},
                     "probe": _probe(42, 6, 0.3, 0.05, 0.05, 0.01), "probe_ratios": (20, 30)},
        "skin": {"skins": (0.1, 0.4), "n_grains": 42, "Lx": 6.0, "prep_time": 0.3, "steps": 300},
        "window": {"thin": _thin(42, 6, 0.3, 0.05, 0.2, 0.01, delta_step=0.2),
                   "windows": (0.1, 0.2), "settles": (0.0, 0.05)},
        "size": {"Lxs": (6, 8), "thin": _thin(42, 6, 0.3, 0.05, 0.1, 0.01, delta_step=0.2)},
        "protocol": {"thin": _thin(42, 6, 0.3, 0.05, 0.1, 0.01, delta_step=0.2),
                     "delta_steps": (0.2, 0.4), "settle_factors": (1.0, 2.0), "seeds": 2,
                     "dt_factors": (0.5,), "dt_seeds": 1},
        "deep_length": {"run": "P10V5", "size_scale": 0.0144, "prep_time": 0.2, "transient": 0.1,
                        "window": 0.2, "sample_interval": 0.02, "fractions": (0.5, 1.0)},
        "contact_model": {"probe": _probe(42, 6, 0.3, 0.05, 0.05, 0.01)},
        "extremes": _extremes(60, 6, 1.5, 0.3, 0.3, 0.05, 2.0, 0.5),
    },
    "smoke": {
        "timestep": {"ratios": DT_RATIOS, "integrators": ("verlet", "gear"),
                     "drift": {"n_grains": 30, "Lx": 10.0, "Ly": 6.0, "time": 0.5, "v_rms": 0.5},
                     "probe": _probe(100, 10, 2.0, 0.3, 0.3, 0.02), "probe_ratios": (10, 20, 50)},
        "skin": {"skins": (0.1, 0.3, 0.6), "n_grains": 100, "Lx": 10.0, "prep_time": 1.0,
                 "steps": 5000},
        "window": {"thin": _thin(100, 10, 2.0, 0.5, 2.0, 0.05, delta_step=0.1),
                   "windows": (0.5, 2.0), "settles": (0.0, 0.5)},
        "size": {"Lxs": (10, 20), "thin": _thin(100, 10, 2.0, 0.5, 1.0, 0.05)},
        "protocol": {"thin": _thin(100, 10, 2.0, 0.5, 1.0, 0.05),
                     "delta_steps": (0.1, 0.05), "settle_factors": (1.0, 2.0), "seeds": 2},
        "deep_length": {"run": "P10V5", "size_scale": 0.04, "prep_time": 2.0, "transient": 1.0,
                        "window": 4.0, "sample_interval": 0.1, "fractions": (0.125, 0.25, 0.5, 1.0)},
        "contact_model": {"probe": _probe(100, 10, 2.0, 0.3, 0.5, 0.02)},
        "extremes": _extremes(100, 10, 2.0, 0.5, 0.5, 0.05, 3.0, 1.0),
    },
    "quick": {
        "timestep": {"ratios": DT_RATIOS, "integrators": ("verlet", "gear"),
                     "drift": {"n_grains": 120, "Lx": 20.0, "Ly": 10.0, "time": 5.0, "v_rms": 0.5},
                     # 10 units: at this size the probe resolves no dt bias at any length (its
                     # block errors are 30-300 %, see _probe), so it only checks that each dt runs
                     "probe": _probe(250, 24, 10.0, 2.0, 10.0, 0.05), "probe_ratios": DT_RATIOS[:5]},
        "skin": {"skins": (0.1, 0.2, 0.3, 0.5, 0.8), "n_grains": 500, "Lx": 50.0, "prep_time": 10.0,
                 "steps": 20000},
        # delta_step 0.025 as the quick preset: one ramp step (1.0 in sigma at P = 40, 9 % of
        # sigma_2) must be finer than the 10 % threshold budget; at 0.05 (18 %) one step of
        # chance decided the window verdict (the quick preset's basis records the runs)
        "window": {"thin": _thin(250, 24, 10.0, 3.0, 12.0, 0.1, delta_step=0.025),
                   "windows": (1.5, 3.0, 6.0, 12.0), "settles": (0.0, 1.0, 3.0)},
        "size": {"Lxs": (24, 50, 100), "thin": _thin(240, 24, 10.0, 2.0, 4.0, 0.1, delta_step=0.025)},
        "protocol": {"thin": _thin(240, 24, 10.0, 2.0, 4.0, 0.1, delta_step=0.05),
                     "delta_steps": (0.05, 0.025), "settle_factors": (1.0, 2.0), "seeds": 4},
        "deep_length": {"run": "P10V5", "size_scale": 0.25, "prep_time": 20.0, "transient": 20.0,
                        "window": 80.0, "sample_interval": 0.5,
                        "fractions": (0.0625, 0.125, 0.25, 0.5, 1.0)},
        "contact_model": {"probe": _probe(250, 24, 10.0, 2.0, 20.0, 0.05)},
        "extremes": _extremes(240, 24, 4.0, 2.0, 4.0, 0.05, 4.0, 2.0,
                              pressures=(1.0, 10.0, 100.0, 1000.0, 4000.0)),
    },
    # paper: the paper's thin-layer size (500 grains, L_x = 50) and the full deep bed, each knob
    # sized so that the whole study costs under an hour of one core (the preset's budget is 4
    # core-hours, docs/benchmark.md); the protocol knob takes the preset's own ramp as its base,
    # runs it for the seeds the threshold claims are the mean of (docs/paper-preset.md) and adds
    # the time-step test on it (two seeds at dt / 2).
    "paper": {
        "timestep": {"ratios": DT_RATIOS, "integrators": ("verlet", "gear"),
                     "drift": {"n_grains": 500, "Lx": 50.0, "Ly": 10.0, "time": 10.0, "v_rms": 0.5},
                     "probe": _probe(500, 50, 20.0, 5.0, 40.0, 0.1), "probe_ratios": DT_RATIOS[:5]},
        "skin": {"skins": (0.1, 0.2, 0.3, 0.5, 0.8), "n_grains": 500, "Lx": 50.0, "prep_time": 20.0,
                 "steps": 50000},
        "window": {"thin": _thin(500, 50, 20.0, 5.0, 20.0, 0.1, delta_step=0.025),
                   "windows": (2.5, 5.0, 10.0, 20.0), "settles": (0.0, 2.0, 5.0)},
        "size": {"Lxs": (24, 50, 100), "thin": _thin(500, 50, 20.0, 5.0, 10.0, 0.1, delta_step=0.025)},
        "protocol": {"thin": _thin(500, 50, 20.0, 5.0, 10.0, 0.1, delta_step=0.02),
                     "delta_steps": (0.02, 0.01), "settle_factors": (1.0, 2.0), "seeds": 12,
                     "dt_factors": (0.5,), "dt_seeds": 2},
        "deep_length": {"run": "P10V5", "size_scale": 1.0, "prep_time": 40.0, "transient": 60.0,
                        "window": 160.0, "sample_interval": 0.5,
                        "fractions": (0.03125, 0.0625, 0.125, 0.25, 0.5, 1.0)},
        "contact_model": {"probe": _probe(500, 50, 20.0, 5.0, 20.0, 0.1)},
        "extremes": _extremes(500, 50, 10.0, 2.0, 5.0, 0.05, 10.0, 5.0,
                              pressures=(1.0, 10.0, 100.0, 1000.0, 4000.0)),
    },
}

PRESETS = tuple(SCALES)


def scale(preset, knob):
    """The scale dict of ``knob`` at ``preset`` (a copy); ValueError names the choices."""
    if preset not in SCALES:
        raise ValueError(f"preset = {preset!r}: no study scale for it; allowed {list(SCALES)}")
    if knob not in SCALES[preset]:
        raise ValueError(f"knob = {knob!r}: allowed {list(SCALES[preset])}")
    return copy.deepcopy(SCALES[preset][knob])
