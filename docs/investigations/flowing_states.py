"""Investigation: which flowing state does a thin layer reach at a fixed stress ratio?

The paper preset's P = 40 ramp (5 + 10 time units per step) finds, at the same
applied delta, rho of 0.15-0.3 on the way up and about 0.01 on the way down.  This
script holds the paper's thin layer (500 grains, P = 40, the thin material) at a
fixed delta in two ways and follows rho and gamma_dot in 5-unit windows:

- ``rest``: from the relaxed preparation, a sudden load to delta (as the first
  flowing up step of a ramp, but held for 100 units);
- ``above``: from the preparation to delta = 0.5 (5 + SAMPLE units), then down to
  delta (as a down step of a ramp after the layer has flowed fast), held for 100.

Run from the repository root:  .venv/bin/python docs/investigations/flowing_states.py
(about 2 CPU minutes; prints one line per case and seed; docs/investigations/flowing_states.md
records the output and what it shows).
"""

import json
import os
import sys
import tempfile

import numpy as np
import xarray as xr
import yaml

from grainflow.config import load_preset, thin_scene
from grainflow.study import pipeline

SEEDS = (1, 2, 3, 4)
P = 40.0
HOLD, WINDOW = 100.0, 5.0  # held time and averaging window [sqrt(d/g)]


def scene(kind, seed, **protocol):
    """The paper preset's thin scene at P = 40 with ``protocol`` overrides and ``seed``."""
    cfg = yaml.safe_load(open("config/config.yaml"))
    s = thin_scene(cfg, load_preset("paper", "."), P, kind)
    s["seed"] = seed
    s["protocol"].update(protocol)
    return s


def simulate(kind, sc, out, prep=None):
    argv = ["simulate", kind, "--scene", json.dumps(sc), "--threads", 1, "--out", out]
    pipeline.cli(argv + (["--prep", prep] if prep else []))


def series(reduced, first=0):
    """(rho, gamma_dot) of the ramp steps of a reduced file from step ``first`` on."""
    with xr.open_dataset(reduced) as ds:
        return ds["rho"].values[first:], ds["gamma_dot"].values[first:]


def hold_protocol(delta, n):
    """A 'ramp' of n steps of 1e-4 around delta with no settling: a time series at delta."""
    half = n // 2
    return {"delta_start": delta, "delta_max": delta + 1e-4 * half, "delta_step": 1e-4, "delta_min": delta,
            "settle_time": 0.0, "sample_time": WINDOW}


def main(deltas=(0.42, 0.39)):
    work = tempfile.mkdtemp(prefix="flowing_states_")
    n = int(HOLD / WINDOW)
    for seed in SEEDS:
        prep = os.path.join(work, f"s{seed}_prep.npz")
        simulate("thin-prep", scene("thin_prep", seed), prep)
        for delta in deltas:
            out = os.path.join(work, f"rest_{delta}_s{seed}.nc")
            simulate("thin-ramp", scene("thin_ramp", seed, **hold_protocol(delta, n)), out, prep)
            rho, gd = series(pipeline.reduce_thin(out))
            print(f"rest  delta {delta} seed {seed}: rho first 5 units {rho[0]:.2f}, "
                  f"last 50 units {np.mean(rho[-10:]):.3f} +- {np.std(rho[-10:]) / np.sqrt(10):.3f}; gamma_dot "
                  f"last 50 {np.mean(gd[-10:]):.2f}, 50-25 units before {np.mean(gd[-15:-10]):.2f}", flush=True)
            out = os.path.join(work, f"above_{delta}_s{seed}.nc")
            simulate("thin-ramp", scene("thin_ramp", seed, delta_start=0.5, delta_max=0.5,
                                        delta_step=round(0.5 - delta, 6), delta_min=delta, settle_time=5.0,
                                        sample_time=HOLD), out, prep)
            rho, gd = series(pipeline.reduce_thin(out))
            print(f"above delta {delta} seed {seed}: at 0.5 (5 + {HOLD:g} units) rho {rho[0]:.3f} gamma_dot "
                  f"{gd[0]:.2f}; then at {delta} ({HOLD:g} units) rho {rho[1]:.3f} gamma_dot {gd[1]:.2f}",
                  flush=True)


if __name__ == "__main__":
    sys.exit(main())
