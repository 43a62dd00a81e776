"""Reduction time and memory of a realistic file (slow: run with -m slow).

5000 grains x 200 frames, 2.5 contacts per grain, plates, deep-layer labels.
"""

import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest

from reduce_helpers import DEEP_ATTRS, frame, plate_layer, write_trajectory


def realistic_file(path, n_free=5000, nframes=200, contacts_per_grain=2.5, Lx=100, seed=0):
    """A deep-like trajectory: random free grains between two plates, random contact pairs."""
    rng = np.random.default_rng(seed)
    H = n_free / Lx + 3.0
    x, y, r, body, _ = plate_layer(Lx, H, [])
    n_pl = len(x)
    xf = rng.uniform(0, Lx, n_free)
    yf = rng.uniform(2.5, H - 1.5, n_free)
    rf = rng.uniform(0.45, 0.55, n_free)
    x, y, r = np.r_[x, xf], np.r_[y, yf], np.r_[r, rf]
    body = np.r_[body, np.zeros(n_free, int)]
    nc = int(contacts_per_grain * n_free)
    frames, labels = [], []
    for k in range(nframes):
        ci = rng.integers(n_pl, n_pl + n_free, nc)
        cj = np.where(rng.random(nc) < 0.05, rng.integers(0, n_pl, nc), rng.integers(n_pl, n_pl + n_free, nc))
        cj = np.where(cj == ci, (ci + 1 - n_pl) % n_free + n_pl, cj)
        vx = 0.1 * (y - 2.0) + rng.normal(0, 0.05, len(y))
        frames.append(frame(x, y + rng.normal(0, 0.01, len(y)), vx, rng.normal(0, 0.05, len(y)),
                            time=0.1 * k, contacts=(ci, cj, rng.uniform(0, 50, nc), rng.uniform(-5, 5, nc),
                                                    rng.random(nc) < 0.5),
                            plate={"plate_y": [1.0, H], "plate_fx": [0.0, -5.0 * Lx]}))
        labels.append({"phase": 1})
    return write_trajectory(path, r, body, Lx, frames, labels, attrs=DEEP_ATTRS)


@pytest.mark.slow
def test_realistic_file_reduces_fast_in_bounded_memory(tmp_path):
    path = realistic_file(tmp_path / "big.nc")
    code = ("import resource, sys, time, json; from grainflow.reduce import reduce_deep; "
            "t = time.perf_counter(); ds = reduce_deep(sys.argv[1], {'chunk_frames': 64}); "
            "print(json.dumps({'s': time.perf_counter() - t, "
            "'rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 'ny': ds.sizes['y']}))")
    out = subprocess.run([sys.executable, "-c", code, path], capture_output=True, text=True,
                         check=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    res = json.loads(out.stdout.strip().splitlines()[-1])
    print(f"5000 grains x 200 frames: {res['s']:.1f} s, peak RSS {res['rss_mb']:.0f} MB")
    assert res["rss_mb"] < 1000 and res["s"] < 120


if __name__ == "__main__":
    t0 = time.perf_counter()
    p = realistic_file(sys.argv[1])
    print(f"wrote {p} in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
