"""Thin ramp: per-step layer averages, strain rate from the bulk profile, flow states."""

import numpy as np
import pytest

from grainflow.reduce import flow_state, reduce_thin_ramp

LX, H, NF = 10, 10.0, 80
ROWS = np.arange(2.5, H - 1.0, 1.0)


def step_frames(synth, rng, x, y, body, rows, rates, solid_p, t0, sigma):
    """Frames whose free grains shear at rate rates[k] with velocity noise 0.05 when
    flowing; vertical contacts between rows, solid with probability solid_p."""
    pairs = np.concatenate([np.stack([rows[k + 1], rows[k]], 1) for k in range(len(rows) - 1)])
    frames = []
    for k, gd in enumerate(rates):
        noise = 0.05 if gd else 0.0
        vx = gd * (y - 2.0) + rng.normal(0, noise, len(y))
        vy = rng.normal(0, noise, len(y))
        vx[body == 1], vy[body != 0] = 0.0, 0.0
        vx[body == 2] = gd * (H - 2.0)
        solid = rng.random(len(pairs)) < solid_p
        plate = {"plate_y": [1.0, H], "plate_fx": [-sigma * LX, sigma * LX], "plate_vx": [0, gd * (H - 2)]}
        frames.append(synth.frame(x, y, vx, vy, time=t0 + 0.05 * k, plate=plate, contacts=(
            pairs[:, 0], pairs[:, 1], np.full(len(pairs), 40.0), np.zeros(len(pairs)), solid)))
    return frames


def ramp_file(synth, path, seed=0):
    rng = np.random.default_rng(seed)
    x, y, r, body, rows = synth.plate_layer(LX, H, ROWS)
    plan = [  # (direction, delta, rates per frame, solid probability)
        (1, 0.1, np.zeros(NF), 1.0),
        (1, 0.4, np.full(NF, 0.35), 0.2),
        (-1, 0.25, np.r_[np.full(NF // 2, 0.3), np.zeros(NF // 2)], 0.5),
    ]
    frames, labels = [], []
    for k, (direction, delta, rates, p) in enumerate(plan):
        frames += step_frames(synth, rng, x, y, body, rows, rates, p, 10.0 * k, -delta * 40)
        labels += [{"applied_fx": [delta * 400, -delta * 400], "applied_fy": [0.0, -400.0],
                    "ramp_step": k, "ramp_direction": direction, "applied_delta": delta}] * NF
    return synth.write(path, r, body, LX, frames, labels, attrs={"P": 40.0})


def test_ramp_steps_layer_averages_and_flow_states(synth, tmp_path):
    ds = reduce_thin_ramp(ramp_file(synth, tmp_path / "ramp.nc"), {"bulk_margin": 1.5})
    assert list(ds["direction"].values) == ["up", "up", "down"]
    assert np.allclose(ds["applied_delta"], [0.1, 0.4, 0.25])
    assert list(ds["flow_state"].values) == ["jammed", "flowing", "intermittent"]
    gd, se = ds["gamma_dot"].values, ds["gamma_dot_se"].values
    assert gd[0] == pytest.approx(0.0, abs=1e-9)
    assert abs(gd[1] - 0.35) < 4 * se[1] and 0 < se[1] < 0.01
    assert gd[2] == pytest.approx(0.15, abs=0.01)  # half the step at 0.3, half jammed
    rho, rse = ds["rho"].values, ds["rho_se"].values
    assert rho[0] == pytest.approx(1.0) and abs(rho[1] - 0.2) < 4 * rse[1]
    assert np.allclose(ds["Z"], 2.0)  # two vertical contacts per grain of the bulk rows
    # T = <v~.v~>/2 with velocity noise 0.05 per component
    assert ds["T"].values[1] == pytest.approx(0.05 ** 2, rel=0.15)
    assert ds["T"].values[0] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(ds["sigma_yx_plate"], [-4.0, -16.0, -10.0])
    assert np.allclose(ds["nu"], np.pi / 4, rtol=1e-6)  # one row of touching unit disks per bin
    assert ds.attrs["P"] == 40.0
    assert ds["rho_blocks"].dims == ("step", "block") and ds["n_blocks"].min() >= 8
    assert np.all(ds["n_bulk_bins"] == 3)


def test_settle_time_drops_the_start_of_each_step(synth, tmp_path):
    path = ramp_file(synth, tmp_path / "ramp.nc")
    ds = reduce_thin_ramp(path, {"settle_time": 0.05 * NF / 2})
    assert list(ds["flow_state"].values) == ["jammed", "flowing", "jammed"]
    assert np.all(ds["n_frames"] == NF // 2)
    with pytest.raises(ValueError, match="settle_time"):
        reduce_thin_ramp(path, {"settle_time": 100.0})
    with pytest.raises(ValueError, match="bulk_margin"):
        reduce_thin_ramp(path, {"bulk_margin": 4.0})


def test_flow_state_rules():
    assert flow_state([0.0, 0.001, -0.005], 0.02) == "jammed"
    assert flow_state([0.3, 0.2, 0.4], 0.02) == "flowing"
    assert flow_state([0.0, 0.0, 0.3, 0.3], 0.02) == "flowing"  # flow starts within the step
    assert flow_state([0.3, 0.0, 0.3], 0.02) == "intermittent"
    assert flow_state([0.3, 0.3, 0.0], 0.02) == "intermittent"
