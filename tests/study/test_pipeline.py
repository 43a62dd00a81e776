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
