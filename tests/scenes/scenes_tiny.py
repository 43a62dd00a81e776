"""Tiny valid scenes for the scene tests (Lx = 10, a few dozen grains, short times)."""

import copy

MATERIAL = {"mu": 0.5, "e": 0.92, "k_n": 2e5, "kt_over_kn": 1 / 3, "clamp_fn": True}
ENGINE = {"integrator": "verlet", "dt": 1e-4, "skin": 0.3, "max_overlap": 0.1}
THIN = {"n_grains": 40, "Lx": 10, "Ly": 4, "polydispersity": 0.2, "P": 40}
DEEP = {"n_grains": 100, "Lx": 10, "Ly": 10, "polydispersity": 0.2, "P_e": 10, "run": "P10V5"}
PROTOCOLS = {
    "thin_prep": {"time": 4.0},
    "thin_ramp": {"delta_start": 0.1, "delta_max": 0.5, "delta_step": 0.2, "delta_min": 0.1,
                  "settle_time": 0.1, "sample_time": 0.2, "sample_interval": 0.05,
                  "checkpoint_interval": 0.3},
    "relax": {"sigma_target": 12.0, "approach_steps": 2, "approach_time": 0.2, "kick_fraction": 0.1,
              "kick_amplitudes": [0.5, 3.0], "record_time": 0.2, "sample_interval": 0.05,
              "pre_kick_time": 0.1, "checkpoint_interval": 0.3},
    "deep_prep": {"time": 4.0},
    "deep": {"block_time": 0.2, "max_time": 1.0, "window": 0.4, "sample_interval": 0.05,
             "steady_window": 0.8, "steady_tolerance": 2.0, "checkpoint_interval": 0.3},
}


def make_scene(kind, **protocol):
    """A valid tiny scene of ``kind`` with protocol overrides."""
    if kind in ("thin_prep", "thin_ramp", "relax"):
        geometry = dict(THIN)
    else:
        geometry = dict(DEEP)
        if kind == "deep":
            geometry.update(drive="velocity", V=2.0)
    return {"kind": kind, "seed": 11, "geometry": geometry, "material": copy.deepcopy(MATERIAL),
            "engine": dict(ENGINE), "protocol": {**PROTOCOLS[kind], **protocol}}
