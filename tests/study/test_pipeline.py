"""The study's pipeline helpers: a short thin ramp through simulate, and frame subsetting."""

import numpy as np
import pytest

from grainflow.io.trajectory import frame_contacts, open_trajectory
from grainflow.study import pipeline, window

MAT = {"mu": 0.5, "e": 0.92, "k_n": 2.0e5, "kt_over_kn": 1 / 3, "clamp_fn": True}
ENGINE = {"integrator": "verlet", "dt": 1e-4, "skin": 0.3, "max_overlap": 0.1}


@pytest.fixture(scope="module")
def ramp(tmp_path_factory):
    wd = str(tmp_path_factory.mktemp("pipe"))
    geometry = pipeline.thin_geometry(42, 6.0, 7.0, 40.0, 0.2)
    prep, cost = pipeline.prepare_thin(wd, "p", geometry, MAT, ENGINE, 0.2, 3)
    protocol = pipeline.ramp_protocol({"delta_start": 0.1, "delta_max": 0.3, "delta_step": 0.2,
                                       "delta_min": 0.1, "settle_time": 0.0, "sample_time": 0.05,
                                       "sample_interval": 0.01})
    traj, ramp_cost = pipeline.ramp_thin(wd, "p", prep, geometry, MAT, ENGINE, protocol, 3)
    return wd, traj, cost, ramp_cost


def test_costs_count_particle_steps(ramp):
    _, _, cost, ramp_cost = ramp
    grains = 42 + 6 // 2 * 2  # free grains + two plates of Lx/2 grains
    assert cost.particle_steps == grains * 2000
    assert ramp_cost.particle_steps == grains * 3 * 500  # 3 ramp steps (0.1, 0.3, 0.1)
    assert ramp_cost.cpu_s > 0


def test_subset_keeps_the_chosen_frames_and_their_contacts(ramp):
    wd, traj, _, _ = ramp
    since = window.step_clock(traj)
    keep = since < 0.025
    sub = pipeline.subset_trajectory(traj, f"{wd}/sub.nc", keep)
    with open_trajectory(traj) as a, open_trajectory(sub) as b:
        kept = np.flatnonzero(keep)
        assert b.sizes["frame"] == kept.size < a.sizes["frame"]
        np.testing.assert_array_equal(b["time"].values, a["time"].values[kept])
        np.testing.assert_array_equal(b["coordinates"].values, a["coordinates"].values[kept])
        assert b.attrs["scene"] == a.attrs["scene"]
        for new, old in enumerate(kept):
            ca, cb = frame_contacts(a, old), frame_contacts(b, new)
            np.testing.assert_array_equal(ca["contact_i"].values, cb["contact_i"].values)
            np.testing.assert_array_equal(ca["contact_fn"].values, cb["contact_fn"].values)


def test_subset_rejects_a_wrong_mask(ramp):
    wd, traj, _, _ = ramp
    with pytest.raises(ValueError, match="keep has shape"):
        pipeline.subset_trajectory(traj, f"{wd}/bad.nc", np.ones(3, bool))


def _workflow_study():
    """The config, the quick preset and the study's --params as common.smk builds them."""
    from pathlib import Path

    import yaml

    from grainflow import config as gc

    root = Path(__file__).resolve().parents[2]
    config = yaml.safe_load((root / "config" / "config.yaml").read_text())
    preset = gc.load_preset("quick", root=root)
    params = {"preset": "quick", "engine": preset["engine"], "material": config["material"],
              "seed": config["seed"]}
    return config, preset, params


def _differences(a, b):
    return {(section, key) for section in ("geometry", "material", "engine", "protocol")
            for key in set(a[section]) | set(b[section]) if a[section].get(key) != b[section].get(key)}


@pytest.mark.parametrize("kind", ["thin_prep", "thin_ramp"])
def test_study_scenes_differ_from_the_presets_only_by_what_they_state(kind):
    from grainflow import config as gc
    from grainflow.study import scale
    from grainflow.study.common import parse_params

    config, preset, params = _workflow_study()
    params = parse_params(params)
    t = scale("quick", "window")["thin"]
    geometry = pipeline.thin_geometry(t["n_grains"], t["Lx"], t["Ly"], t["P"],
                                      params["material"]["thin"]["polydispersity"])
    protocol = (pipeline.prep_protocol(t["prep_time"]) if kind == "thin_prep"
                else pipeline.ramp_protocol(t))
    for engine_change in ({}, {"dt": 1e-4, "integrator": "gear"}):
        engine = pipeline.engine_section(params["engine"], **engine_change)
        study = pipeline.thin_scene(kind, geometry, params["material"]["thin"], engine, protocol, 1)
        workflow = gc.thin_scene(config, preset, t["P"], kind)
        stated = ({("geometry", k) for k in geometry} | {("protocol", k) for k in protocol}
                  | {("engine", k) for k in engine_change})
        assert _differences(study, workflow) <= stated
        assert study["engine"] == {**workflow["engine"], **engine_change}
        assert study["material"] == workflow["material"]


def test_study_params_carry_the_whole_engine():
    from grainflow.study.common import parse_params

    _, _, params = _workflow_study()
    short = {**params, "engine": {"integrator": "verlet", "dt": 1e-4}}
    with pytest.raises(ValueError, match=r"engine = .*must give the preset's engine keys \['dt', 'integrator', "
                                         r"'max_overlap', 'skin'\], optionally \['solid_age'\]"):
        parse_params(short)
    bare = {**params, "material": {"thin": MAT, "deep": MAT}}
    with pytest.raises(ValueError, match=r"material\.thin = .*with its polydispersity"):
        parse_params(bare)


def test_study_deep_scenes_differ_from_the_presets_only_by_size_and_protocol():
    from grainflow import config as gc
    from grainflow.study import scale
    from grainflow.study.deep_length import deep_scenes, table1_row

    config, preset, params = _workflow_study()
    sc = scale("quick", "deep_length")
    prep, run = deep_scenes(params, sc)
    row = table1_row(sc["run"])
    for study, kind in ((prep, "deep_prep"), (run, "deep")):
        workflow = gc.deep_scene(config, preset, row, kind)
        assert _differences(study, workflow) <= (
            {("geometry", k) for k in ("n_grains", "Lx", "Ly", "F_t")}
            | {("protocol", k) for k in study["protocol"]})
