"""Trajectory files: round trip, ragged contacts, formats, atomicity, error handling."""

import os
import warnings
from types import SimpleNamespace

import numpy as np
import pytest

from grainflow.io.trajectory import PLATE_NAMES
from grainflow.io import (TrajectoryError, TrajectoryWriter, convert_trajectory, frame_contacts,
                          iter_frames, open_trajectory)

N = 12
LX = 10.0


def make_state():
    rng = np.random.default_rng(0)
    radius = np.r_[np.full(2, 1.0), rng.uniform(0.45, 0.55, N - 4), np.full(2, 1.0)]
    body = np.r_[[1, 1], np.zeros(N - 4, int), [2, 2]].astype(np.int8)
    return SimpleNamespace(radius=radius, mass=(2 * radius) ** 2, body=body, Lx=LX)


def make_sample(k, contacts=True):
    """A synthetic engine Sample whose values encode the frame index k."""
    rng = np.random.default_rng(100 + k)
    s = SimpleNamespace(time=0.25 * k + 1.0, step=2500 * k, x=rng.uniform(0, LX, N),
                        y=rng.uniform(0, 8, N), vx=rng.normal(size=N), vy=rng.normal(size=N),
                        omega=rng.normal(size=N))
    for name in PLATE_NAMES:
        setattr(s, name, rng.normal(size=2))
    if contacts:
        m = k % 4  # ragged: 0..3 contacts, including empty frames
        s.ci = rng.integers(0, N, m).astype(np.int32)
        s.cj = rng.integers(0, N, m).astype(np.int32)
        s.fn, s.ft, s.age = rng.uniform(0, 50, m), rng.normal(size=m), rng.uniform(0, 3, m)
        s.stuck = rng.random(m) < 0.5
        s.solid = s.stuck & (s.age > 1)
    return s


def labels(k):
    return {"ramp_step": k // 3, "ramp_direction": 1 if k < 5 else -1, "applied_delta": 0.1 + 0.02 * k,
            "applied_fx": [-k, k], "applied_fy": [0.0, -400.0]}


LABEL_NAMES = ("applied_fx", "applied_fy", "ramp_step", "ramp_direction", "applied_delta")


def write(path, n, fmt="netcdf4", flush_every=3):
    w = TrajectoryWriter(path, make_state(), {"scene": {"kind": "thin_ramp"}, "seed": 7},
                         labels=LABEL_NAMES, format=fmt)
    for k in range(n):
        w.append(make_sample(k), labels(k))
        if (k + 1) % flush_every == 0:
            w.flush()
    w.close()
    return path


@pytest.mark.parametrize("fmt", ["netcdf4", "amber"])
def test_round_trip_with_ragged_contacts(tmp_path, fmt):
    path = write(str(tmp_path / "t.nc"), 10, fmt)
    assert not os.path.exists(path + ".part")
    ds = open_trajectory(path)
    assert ds.sizes["frame"] == 10 and ds.sizes["atom"] == N and ds.sizes["spatial"] == 3
    assert ds.attrs["complete"] == 1 and ds.attrs["Conventions"] == "AMBER" and ds.attrs["seed"] == 7
    assert '"kind": "thin_ramp"' in ds.attrs["scene"]
    for k in range(10):
        s = make_sample(k)
        assert ds["time"].values[k] == s.time and ds["step"].values[k] == s.step
        np.testing.assert_allclose(ds["coordinates"].values[k, :, 0], s.x, rtol=1e-6)
        np.testing.assert_allclose(ds["coordinates"].values[k, :, 1], s.y, rtol=1e-6)
        assert np.all(ds["coordinates"].values[k, :, 2] == 0)
        np.testing.assert_allclose(ds["velocities"].values[k, :, 1], s.vy, rtol=1e-6)
        np.testing.assert_allclose(ds["spin"].values[k], s.omega, rtol=1e-6)
        np.testing.assert_array_equal(ds["plate_fx"].values[k], s.plate_fx)
        assert ds["ramp_step"].values[k] == k // 3 and ds["applied_delta"].values[k] == 0.1 + 0.02 * k
        assert ds["ramp_direction"].values[k] == (1 if k < 5 else -1)
        np.testing.assert_array_equal(ds["applied_fx"].values[k], [-k, k])
        c = frame_contacts(ds, k)
        assert c.sizes["contact"] == k % 4
        np.testing.assert_array_equal(c["contact_i"].values, s.ci)
        np.testing.assert_array_equal(c["contact_j"].values, s.cj)
        np.testing.assert_allclose(c["contact_fn"].values, s.fn, rtol=1e-6)
        np.testing.assert_array_equal(c["contact_solid"].values.astype(bool), s.solid)
        np.testing.assert_array_equal(c["contact_stuck"].values.astype(bool), s.stuck)
    np.testing.assert_array_equal(ds["radius"].values, make_state().radius)
    np.testing.assert_array_equal(ds["body"].values, make_state().body)
    assert ds["coordinates"].dtype == np.float32 and ds["contact_fn"].dtype == np.float32
    ds.close()


def test_iter_frames_blocks_carry_their_own_contacts(tmp_path):
    path = write(str(tmp_path / "t.nc"), 10)
    blocks = list(iter_frames(path, chunk=4))
    assert [b.sizes["frame"] for b in blocks] == [4, 4, 2]
    for b in blocks:
        for j in range(b.sizes["frame"]):
            k = b.attrs["frame_offset"] + j
            s = make_sample(k)
            a, n = int(b["contact_start"][j]), int(b["contact_count"][j])
            np.testing.assert_array_equal(b["contact_i"].values[a:a + n], s.ci)
            np.testing.assert_allclose(b["coordinates"].values[j, :, 0], s.x, rtol=1e-6)
    with pytest.raises(ValueError, match="chunk"):
        next(iter_frames(path, chunk=0))


def test_mdanalysis_reads_positions_and_times(tmp_path):
    mda = pytest.importorskip("MDAnalysis")
    src = write(str(tmp_path / "t.nc"), 6)
    dst = convert_trajectory(src, str(tmp_path / "amber.nc"), format="amber")
    top = mda.Universe.empty(N, trajectory=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(top._topology, dst, format="NCDF")
    assert u.trajectory.n_frames == 6
    for ts in u.trajectory:
        s = make_sample(ts.frame)
        assert ts.time == pytest.approx(s.time)
        np.testing.assert_allclose(ts.positions[:, 0], s.x, rtol=1e-5)
        np.testing.assert_allclose(ts.positions[:, 1], s.y, rtol=1e-5)
        np.testing.assert_allclose(ts.velocities[:, 0], s.vx, rtol=1e-5)
        assert ts.dimensions[0] == pytest.approx(LX)
    # the converted file holds the same data for grainflow's own reader
    a, b = open_trajectory(src), open_trajectory(dst)
    for name in ("coordinates", "contact_fn", "contact_i", "ramp_step", "plate_fy"):
        np.testing.assert_array_equal(a[name].values, b[name].values)


def test_unfinished_run_leaves_only_a_part_file(tmp_path):
    path = str(tmp_path / "t.nc")
    w = TrajectoryWriter(path, make_state(), {}, labels=LABEL_NAMES)
    for k in range(4):
        w.append(make_sample(k), labels(k))
    w.flush()
    w.append(make_sample(4), labels(4))
    assert not os.path.exists(path) and os.path.exists(path + ".part")
    with pytest.raises(FileNotFoundError, match=r"\.part"):
        open_trajectory(path)
    with pytest.raises(TrajectoryError, match="incomplete"):
        open_trajectory(path + ".part")
    part = open_trajectory(path + ".part", require_complete=False)
    assert part.sizes["frame"] == 4  # the buffered frame was never committed
    part.close()


def test_resume_drops_frames_after_the_checkpoint(tmp_path):
    path = str(tmp_path / "t.nc")
    w = TrajectoryWriter(path, make_state(), {}, labels=LABEL_NAMES)
    for k in range(7):
        w.append(make_sample(k), labels(k))
    w.flush()
    del w  # "killed": checkpoint was taken at frame 5, frames 5, 6 are stale
    w = TrajectoryWriter(path, make_state(), {}, labels=LABEL_NAMES, resume_frames=5)
    for k in range(5, 10):
        w.append(make_sample(k), labels(k))
    w.close()
    ref = write(str(tmp_path / "ref.nc"), 10, flush_every=5)
    a, b = open_trajectory(path), open_trajectory(ref)
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.sizes == b.sizes
    with pytest.raises(TrajectoryError, match="frame 20"):
        TrajectoryWriter(str(tmp_path / "t2.nc"), make_state(), {}, resume_frames=20)


def test_truncated_and_corrupt_files_raise_trajectory_error(tmp_path):
    path = write(str(tmp_path / "t.nc"), 10)
    data = open(path, "rb").read()
    cut = str(tmp_path / "cut.nc")
    open(cut, "wb").write(data[: len(data) // 2])
    with pytest.raises(TrajectoryError, match="cut.nc"):
        open_trajectory(cut)
    junk = str(tmp_path / "junk.nc")
    open(junk, "wb").write(b"not a netcdf file at all" * 10)
    with pytest.raises(TrajectoryError, match="junk.nc"):
        open_trajectory(junk)
    amber = convert_trajectory(path, str(tmp_path / "a.nc"), format="amber")
    data = open(amber, "rb").read()
    cut3 = str(tmp_path / "cut3.nc")
    open(cut3, "wb").write(data[: int(len(data) * 0.8)])
    with pytest.raises(TrajectoryError, match="cut3.nc"):
        open_trajectory(cut3)


def test_bad_layout_and_labels_raise_value_error(tmp_path):
    with pytest.raises(ValueError, match="fields"):
        TrajectoryWriter(str(tmp_path / "x.nc"), make_state(), {}, fields=("forces",))
    with pytest.raises(ValueError, match="labels"):
        TrajectoryWriter(str(tmp_path / "x.nc"), make_state(), {}, labels=("colour",))
    with pytest.raises(ValueError, match="format"):
        TrajectoryWriter(str(tmp_path / "x.nc"), make_state(), {}, format="hdf5")
    w = TrajectoryWriter(str(tmp_path / "x.nc"), make_state(), {}, labels=("phase",))
    with pytest.raises(ValueError, match="missing"):
        w.append(make_sample(0), {})
    with pytest.raises(ValueError, match="contacts"):
        w.append(make_sample(0, contacts=False), {"phase": 0})


def test_fields_subset_is_all_that_is_written(tmp_path):
    path = str(tmp_path / "x.nc")
    w = TrajectoryWriter(path, make_state(), {}, fields=("velocities",), labels=("phase",))
    w.append(make_sample(0, contacts=False), {"phase": 1})
    w.close()
    ds = open_trajectory(path)
    assert "velocities" in ds and "spin" not in ds and "plate_x" not in ds and "contact_i" not in ds
    assert "contact" not in ds.sizes
    ds.close()


def test_failed_flush_leaves_previous_part_intact(tmp_path, monkeypatch):
    import grainflow.io.trajectory as traj

    path = str(tmp_path / "t.nc")
    w = TrajectoryWriter(path, make_state(), {}, labels=LABEL_NAMES)
    for k in range(3):
        w.append(make_sample(k), labels(k))
    w.flush()
    before = open(path + ".part", "rb").read()
    real = traj._write_file

    def crash(dst, *args, **kwargs):
        real(dst, *args, **kwargs)  # the temporary file is complete ...
        raise KeyboardInterrupt("killed before the rename")  # ... but never renamed

    monkeypatch.setattr(traj, "_write_file", crash)
    w.append(make_sample(3), labels(3))
    with pytest.raises(KeyboardInterrupt):
        w.flush()
    assert open(path + ".part", "rb").read() == before
    assert not os.path.exists(path + ".part.tmp") and not os.path.exists(path)


def _lattice_trajectory(path, fmt="netcdf4", rows=6, per_row=10):
    """One frame of free grains on a triangular lattice of spacing 1, periodic in x (L_x = per_row):
    6 neighbours within 1.3 in the bulk, 4 in the bottom and top rows, unless y is taken as periodic."""
    n = rows * per_row
    k = np.arange(n)
    x = (k % per_row) + 0.5 * ((k // per_row) % 2)
    y = (k // per_row) * np.sqrt(3) / 2
    radius = np.full(n, 0.5)
    state = SimpleNamespace(radius=radius, mass=np.ones(n), body=np.zeros(n, np.int8), Lx=float(per_row))
    s = SimpleNamespace(time=0.0, step=0, x=x, y=y, vx=np.zeros(n), vy=np.zeros(n), omega=np.zeros(n))
    for name in PLATE_NAMES:
        setattr(s, name, np.zeros(2))
    w = TrajectoryWriter(path, state, {}, fields=("velocities", "plates"), format=fmt)
    w.append(s)
    w.close()
    return path, y


def test_cell_is_periodic_in_x_only(tmp_path):
    path, y = _lattice_trajectory(str(tmp_path / "lattice.nc"))
    ds = open_trajectory(path)
    np.testing.assert_array_equal(ds["cell_lengths"].values[0], [10.0, 0.0, 0.0])
    assert ds["layer_extent"].values[0] == pytest.approx(y.max() + 1.0)
    ds.close()


def test_conversion_rewrites_an_old_periodic_looking_cell(tmp_path):
    import netCDF4

    path, y = _lattice_trajectory(str(tmp_path / "old.nc"))
    with netCDF4.Dataset(path, "a") as nc:  # as files written before layer_extent looked
        nc["cell_lengths"][0] = [10.0, y.max() + 1.0, 1.0]
        nc.renameVariable("layer_extent", "old_extent")
    with netCDF4.Dataset(path, "a") as nc:
        nc.delncattr("complete")
        nc.complete = 1
    header_vars = netCDF4.Dataset(path).variables.keys()
    assert "layer_extent" not in header_vars
    dst = convert_trajectory(path, str(tmp_path / "new.nc"), format="amber")
    ds = open_trajectory(dst)
    np.testing.assert_array_equal(ds["cell_lengths"].values[0], [10.0, 0.0, 0.0])
    assert ds["layer_extent"].values[0] == pytest.approx(y.max() + 1.0)
    ds.close()


def test_ovito_reads_x_periodic_and_the_right_coordination(tmp_path):
    """OVITO's AMBER reader: pbc (True, False, False); with a 1.3 cutoff the bottom row of a
    triangular packing has 4 neighbours (6 if y were wrongly periodic), the bulk 6."""
    ovito_io = pytest.importorskip("ovito.io", reason="ovito (pip install ovito) is not installed: "
                                   "the OVITO recipe of docs/visualisation.md is not checked here")
    from ovito.modifiers import CoordinationAnalysisModifier

    path, y = _lattice_trajectory(str(tmp_path / "lattice.nc"))
    from grainflow.io.trajectory import ovito_2d

    pipeline = ovito_io.import_file(path)
    pipeline.modifiers.append(ovito_2d)  # the recipe: the cell is two-dimensional
    pipeline.modifiers.append(CoordinationAnalysisModifier(cutoff=1.3))
    data = pipeline.compute(0)
    assert tuple(bool(p) for p in data.cell.pbc) == (True, False, False)
    coord = np.asarray(data.particles["Coordination"])
    pos = np.asarray(data.particles.positions)
    bottom, bulk = pos[:, 1] < 0.1, (pos[:, 1] > 0.5) & (pos[:, 1] < y.max() - 0.5)
    assert set(coord[bottom]) == {4} and set(coord[bulk]) == {6}


def test_mdanalysis_opens_the_converted_lattice(tmp_path):
    mda = pytest.importorskip("MDAnalysis")
    src, y = _lattice_trajectory(str(tmp_path / "lattice.nc"))
    dst = convert_trajectory(src, str(tmp_path / "amber.nc"), format="amber")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(mda.Universe.empty(60, trajectory=True)._topology, dst, format="NCDF")
    np.testing.assert_allclose(u.trajectory[0].positions[:, 1], y, atol=1e-5)
