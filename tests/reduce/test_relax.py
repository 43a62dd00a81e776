"""Relaxation: single-frame rho(t) and gamma_dot(t) per branch on time_since_kick."""

import numpy as np
import pytest

from grainflow.reduce import reduce_relaxation

LX, H = 10, 10.0


def test_single_frame_rho_and_strain_rate_per_branch(synth, tmp_path):
    x, y, r, body, rows = synth.plate_layer(LX, H, np.arange(2.5, H - 1.0, 1.0))
    pairs = np.concatenate([np.stack([rows[k + 1], rows[k]], 1) for k in range(len(rows) - 1)])
    column = (x[pairs[:, 1]] - 0.5).astype(int)
    frames, labels, expect = [], [], {}
    nt = 12
    for b in range(2):
        for k in range(nt):
            tsk = 0.1 * (k - 2)
            n_solid = (k + 3 * b) % (LX + 1)  # columns 0..n_solid-1 solid: rho = n_solid / Lx
            gd = 0.05 * k * (1 + b)
            vx = gd * (y - 2.0)
            vx[body == 1] = 0.0
            frames.append(synth.frame(x, y, vx, None, time=5.0 * b + tsk + 1.0, contacts=(
                pairs[:, 0], pairs[:, 1], np.ones(len(pairs)), np.zeros(len(pairs)),
                column < n_solid), plate={"plate_y": [1.0, H]}))
            labels.append({"branch": b, "time_since_kick": tsk})
            expect[b, round(tsk, 9)] = (n_solid / LX, gd)
    scene = {"protocol": {"kick_amplitudes": [0.5, 3.0]}}
    path = synth.write(tmp_path / "relax.nc", r, body, LX, frames, labels, scene=scene)
    ds = reduce_relaxation(path, {"bulk_margin": 1.5, "chunk_frames": 5})
    assert ds["rho"].dims == ("branch", "time") and ds.sizes["time"] == nt
    assert np.allclose(ds["kick_amplitude"], [0.5, 3.0])
    for (b, t), (rho, gd) in expect.items():
        assert ds["rho"].sel(branch=b, time=t, method="nearest").item() == pytest.approx(rho)
        assert ds["gamma_dot"].sel(branch=b, time=t, method="nearest").item() == pytest.approx(gd)
    assert ds["time"].min() == pytest.approx(-0.2)
