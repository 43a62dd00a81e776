"""The scene protocols on tiny systems: labels, controls, kicks, steady-state detection."""

import json
import math

import numpy as np
import pytest
from scenes_tiny import make_scene

from grainflow.io import open_trajectory
from grainflow.scenes.protocols import prep_notes, ramp_deltas
from grainflow.scenes.run import simulate


def test_ramp_deltas_go_up_to_delta_max_and_down_to_delta_min():
    d = ramp_deltas({"delta_start": 0.1, "delta_max": 0.5, "delta_step": 0.02, "delta_min": 0.1})
    up = [x for x, k in d if k == 1]
    down = [x for x, k in d if k == -1]
    assert len(up) == 21 and up[0] == 0.1 and up[-1] == 0.5
    assert len(down) == 20 and down[0] == 0.48 and down[-1] == 0.1
    d = ramp_deltas({"delta_start": 0.2, "delta_max": 0.45, "delta_step": 0.1, "delta_min": 0.15})
    assert d == [(0.2, 1), (0.3, 1), (0.4, 1), (0.3, -1), (0.2, -1)]


def test_thin_ramp_frames_are_labelled_and_carry_contacts(tmp_path, thin_prep):
    scene = make_scene("thin_ramp")
    out = simulate(scene, str(tmp_path / "P40_ramp.nc"), prep=thin_prep)
    ds = open_trajectory(out)
    steps = ds["ramp_step"].values
    assert list(np.unique(steps)) == [0, 1, 2, 3, 4] and np.all(np.diff(steps) >= 0)
    assert np.all(np.bincount(steps) == 4)  # sample_time / sample_interval frames per step
    deltas = np.array([0.1, 0.3, 0.5, 0.3, 0.1])
    np.testing.assert_allclose(ds["applied_delta"].values, deltas[steps])
    np.testing.assert_array_equal(ds["ramp_direction"].values, np.where(steps <= 2, 1, -1))
    F = deltas[steps] * 40 * 10
    np.testing.assert_allclose(ds["applied_fx"].values, np.c_[-F, F])
    np.testing.assert_allclose(ds["applied_fy"].values[:, 1], -400.0)
    np.testing.assert_allclose(np.diff(ds["time"].values[:4]), 0.05, rtol=1e-9)
    # settle_time passes between ramp steps: a frame gap of settle + interval
    assert ds["time"].values[4] - ds["time"].values[3] == pytest.approx(0.15)
    assert np.all(ds["contact_count"].values > 0)
    # the bottom plate is fixed in y, the top plate is free in x and y
    assert np.ptp(ds["plate_y"].values[:, 0]) == 0 and np.ptp(ds["plate_y"].values[:, 1]) > 0
    assert np.ptp(ds["plate_x"].values[:, 1]) > 0
    assert ds.attrs["P"] == 40 and '"kind": "thin_ramp"' in ds.attrs["scene"] and ds.attrs["seed"] == 11
    assert len(ds.attrs["code_hash"]) == 64 and ds.attrs["t_c"] == pytest.approx(4.97e-3, rel=1e-2)
    ds.close()


def test_relaxation_branches_restart_from_one_jammed_state(tmp_path, thin_prep):
    scene = make_scene("relax")
    out = simulate(scene, str(tmp_path / "P40_relax.nc"), prep=thin_prep)
    ds = open_trajectory(out)
    branch = ds["branch"].values
    tsk = ds["time_since_kick"].values
    n = 2 + 1 + 4  # pre-kick frames, the kick frame, recorded frames
    np.testing.assert_array_equal(branch, np.repeat([0, 1], n))
    np.testing.assert_allclose(tsk[:n], np.arange(-2, 5) * 0.05, atol=1e-12)
    coords = ds["coordinates"].values
    vel = ds["velocities"].values.astype(float)
    # before the kick both branches are the same jammed state, bitwise
    np.testing.assert_array_equal(coords[:3], coords[n:n + 3])
    np.testing.assert_array_equal(vel[:2], vel[n:n + 2])
    # the kick frame of each branch is the same jammed state plus that branch's kick:
    # v_1 - v_0 = kick_1 - kick_0 is zero except on the kicked grains (4 per branch,
    # round(0.1 * 40)); the 4 kicked with A = 3 differ by at least 3 - 0.5
    dv = np.linalg.norm(vel[n + 2] - vel[2], axis=1)
    assert 4 <= np.count_nonzero(dv) <= 8
    assert np.count_nonzero(dv >= 2.5 - 1e-5) == 4 and dv.max() <= 3.5 + 1e-5
    assert np.all(ds["body"].values[np.flatnonzero(dv)] == 0)  # only free grains are kicked
    np.testing.assert_allclose(ds["applied_fx"].values[:, 1], 12.0 * 10)
    assert ds.attrs["delta_target"] == pytest.approx(0.3) and len(json.loads(ds.attrs["kick_seeds"])) == 2
    assert not (tmp_path / "P40_relax.nc.jammed.npz").exists()
    ds.close()


def test_deep_run_has_a_transient_then_a_production_window(tmp_path, deep_prep):
    scene = make_scene("deep")
    out = simulate(scene, str(tmp_path / "P10V5.nc"), prep=deep_prep)
    ds = open_trajectory(out)
    phase = ds["phase"].values
    assert phase[0] == 0 and phase[-1] == 1 and np.all(np.diff(phase) >= 0)
    assert np.sum(phase == 1) == 8  # window / sample_interval
    n0 = int(np.sum(phase == 0))
    assert n0 == 5  # one frame per block; 0.8 of steady_window cannot hold 4 tau per half of 1.0
    t = ds["time"].values
    t0 = ds.attrs["drive_start_time"]
    np.testing.assert_allclose(t[:n0] - t0, 0.2 * np.arange(1, n0 + 1), atol=1e-9)
    assert ds.attrs["steady_time"] == pytest.approx(t[n0 - 1])
    assert ds.attrs["transient_blocks"] == n0 and ds.attrs["steady_reached"] == 0  # max_time ended it
    test = json.loads(ds.attrs["steady_test"])
    assert set(test) == {"transient", "window"} and isinstance(test["window"]["steady"], bool)
    assert ds.attrs["steady"] == 0  # not steady by its cap: the file says so, whatever the window gave
    assert set(test["transient"]) >= {"sigma_yx_plate", "plate_height", "bed_velocity", "fluid_thickness",
                                      "interface_height"}
    series = json.loads(ds.attrs["window_series"])
    assert len(series["sigma_yx_plate"]) == 8
    # the window's plate stress is the time average of the frames' averaged plate forces
    np.testing.assert_allclose(series["sigma_yx_plate"], ds["plate_fx_mean"].values[phase == 1, 1] / 10)
    notes = json.loads(ds.attrs["prep_notes"])
    assert set(notes) >= {"settled", "settled_time", "criterion", "final"}
    np.testing.assert_allclose(ds["plate_vx"].values[:, 1], 2.0)  # velocity drive
    np.testing.assert_allclose(ds["applied_fy"].values[:, 1], -10.0 * 10)
    assert np.all(ds["plate_y"].values[:, 0] == ds["plate_y"].values[0, 0])
    assert np.all(ds["contact_count"].values > 0)
    ds.close()


def test_a_force_driven_plate_past_max_plate_speed_stops_as_a_runaway(tmp_path, deep_prep):
    scene = make_scene("deep", max_plate_speed=0.5, window=0.8)
    del scene["geometry"]["V"]
    scene["geometry"].update(drive="force", F_t=400.0)  # delta = 4 at the plate: it must slide
    out = simulate(scene, str(tmp_path / "P10F40.nc"), prep=deep_prep)
    ds = open_trajectory(out)
    phase = ds["phase"].values
    assert ds.attrs["runaway"] == 1 and ds.attrs["steady"] == 0
    assert int(np.sum(phase == 0)) == 1  # stopped at the first block, not at max_time (5 blocks)
    assert int(np.sum(phase == 1)) == 8  # two blocks of samples, not the window's 16
    assert abs(ds["plate_vx"].values[0, 1]) > 0.5
    ds.close()
    calm = make_scene("deep", max_plate_speed=1e5)
    del calm["geometry"]["V"]
    calm["geometry"].update(drive="force", F_t=400.0)
    ds = open_trajectory(simulate(calm, str(tmp_path / "calm.nc"), prep=deep_prep))
    assert ds.attrs["runaway"] == 0 and int(np.sum(ds["phase"].values == 0)) == 5
    ds.close()


def test_top_plate_mass_reaches_the_engine(tmp_path, deep_prep):
    from grainflow.dem.simulation import PlateControl
    from grainflow.scenes.config import validate_scene
    from grainflow.scenes.protocols import TOP, DeepRun, Preparation

    scene = make_scene("deep")
    scene["geometry"]["top_plate_mass"] = 50.0
    run = DeepRun(validate_scene(scene), str(tmp_path / "heavy.nc"), prep=deep_prep)
    sim = run.build()
    control = sim._controls[TOP]
    assert isinstance(control, PlateControl) and control.mass == 50.0
    assert sim._pinvm[TOP - 1] == pytest.approx(1 / 50.0)
    assert control.y_value == pytest.approx(10.0 * 10)  # the load stays P_e L_x: plates feel no gravity
    light = DeepRun(validate_scene(make_scene("deep")), str(tmp_path / "light.nc"), prep=deep_prep).build()
    assert light._controls[TOP].mass is None
    assert light._pinvm[TOP - 1] == pytest.approx(1 / light._plate_mass_default[TOP])
    prep_scene = make_scene("deep_prep")
    prep_scene["geometry"]["top_plate_mass"] = 50.0
    prep = Preparation(validate_scene(prep_scene), str(tmp_path / "prep.npz"))
    assert prep._plates("load")[TOP].mass == 50.0


def test_solid_age_threshold_is_an_engine_setting():
    from grainflow.dem.simulation import SOLID_AGE, EngineSettings
    from grainflow.scenes.config import validate_scene
    from grainflow.scenes.protocols import make_settings

    scene = validate_scene(make_scene("deep"))
    assert scene["engine"]["solid_age"] == SOLID_AGE == 1.1
    scene["engine"]["solid_age"] = 2.2
    assert make_settings(validate_scene(scene), 1, 1.0).solid_age == 2.2
    with pytest.raises(ValueError, match="solid_age = 0.0 out of range"):
        EngineSettings(solid_age=0.0)


def test_a_sample_classifies_solid_contacts_by_the_settings_threshold(deep_prep):
    import dataclasses

    from grainflow.dem import Simulation

    sim = Simulation.from_checkpoint(deep_prep)
    s = sim.sample(contacts=True)
    t_c = sim.collision_time()
    assert np.any(s.solid)
    np.testing.assert_array_equal(s.solid, s.stuck & (s.age > 1.1 * t_c))
    age = float(np.max(s.age[s.solid])) / t_c
    sim.settings = dataclasses.replace(sim.settings, solid_age=age + 1.0)
    assert not np.any(sim.sample(contacts=True).solid)


def test_a_preparation_stops_once_settled_and_says_so(tmp_path):
    from grainflow.scenes.protocols import prep_notes

    # a generous cap: the tiny layer comes to rest long before it
    out = simulate(make_scene("thin_prep", time=30.0, settle_min_time=1.0), str(tmp_path / "p.npz"))
    notes = prep_notes(out)
    assert notes["settled"] is True and notes["settled_time"] < 30.0
    assert notes["final"]["ke_per_grain"] < notes["criterion"]["settle_ke"]
    assert notes["prep_time"] == pytest.approx(notes["settled_time"])
    # a criterion no layer meets: the preparation runs to its cap and says it did not settle
    out = simulate(make_scene("thin_prep", time=3.0, settle_ke=1e-300), str(tmp_path / "q.npz"))
    notes = prep_notes(out)
    assert notes["settled"] is False and notes["settled_time"] is None
    assert notes["prep_time"] == pytest.approx(3.0, abs=1e-3)


def _creeping_bed(rng, flux_step, n=400, V=5.0, H=100.0):
    """Synthetic deep-run series: a creeping bed whose mean velocity steps by
    ``flux_step`` bins of flux thickness (int u dy / V) between the halves."""
    bed = 0.1 + 0.005 * rng.standard_normal(n)
    bed[n // 2:] += flux_step * V / H
    return {"bed_velocity": bed, "plate_height": H + 0.01 * rng.standard_normal(n),
            "sigma_yx_plate": -5.0 + 0.1 * rng.standard_normal(n)}


def test_bed_velocity_is_resolved_to_one_bin_of_flux_thickness():
    from grainflow.reduce.steady import steady_test
    from grainflow.scenes.protocols import steady_floors

    rng = np.random.default_rng(3)
    series = _creeping_bed(rng, 0.0)
    floors = steady_floors(series, 5.0, 1.0)
    assert floors["bed_velocity"] == pytest.approx(5.0 / np.mean(series["plate_height"]))
    assert floors["sigma_yx_plate"] == pytest.approx(0.01 * abs(np.mean(series["sigma_yx_plate"])))
    # force-driven: the plate's own mean speed sets the scale
    forced = {**series, "plate_vx": np.full(400, -12.0)}
    assert steady_floors(forced, None, 2.0)["bed_velocity"] == pytest.approx(
        24.0 / np.mean(series["plate_height"]))
    # a change of half a bin of flux thickness is below the resolution; five bins are a drift
    small = _creeping_bed(rng, 0.5)
    assert steady_test(small, 2.5, steady_floors(small, 5.0, 1.0)).steady
    drifting = _creeping_bed(rng, 5.0)
    res = steady_test(drifting, 2.5, steady_floors(drifting, 5.0, 1.0))
    assert res.failing == ["bed_velocity"]


def test_a_series_with_no_value_has_no_floor_and_no_warning():
    """A run whose interface is never found (an all-NaN interface_height series)
    gets a NaN floor for it, quietly; the steady test calls it not finite."""
    import warnings

    from grainflow.scenes.protocols import steady_floors

    series = {**_creeping_bed(np.random.default_rng(4), 0.0), "interface_height": np.full(400, np.nan)}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        floors = steady_floors(series, 5.0, 1.0)
    assert math.isnan(floors["interface_height"])
    assert np.isfinite(floors["sigma_yx_plate"]) and np.isfinite(floors["bed_velocity"])


def test_the_momentum_uptake_is_resolved_like_the_plate_stress():
    from grainflow.reduce.steady import steady_test
    from grainflow.scenes.protocols import VANISHING, steady_floors

    rng = np.random.default_rng(4)
    series = _creeping_bed(rng, 0.0)
    series["momentum_uptake"] = 0.3 * rng.standard_normal(400)
    floors = steady_floors(series, 5.0, 1.0)
    assert floors["momentum_uptake"] == pytest.approx(0.01 * abs(np.mean(series["sigma_yx_plate"])))
    assert steady_test(series, 2.5, floors, vanishing=VANISHING).steady
    # a bed still speeding up takes up a fifth of the plate's stress: no force balance
    series["momentum_uptake"] = series["momentum_uptake"] + 1.0
    assert steady_test(series, 2.5, floors, vanishing=VANISHING).failing == ["momentum_uptake"]
