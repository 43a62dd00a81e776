"""Reading a snapshot from an AMBER-convention trajectory."""

import numpy as np
import pytest

from grainflow.plots import synthetic
from grainflow.plots.geometry import read_snapshot


def test_snapshot_counts_solid_contacts(tmp_path):
    path = synthetic.trajectory(tmp_path / "t.nc", n_free=30, Lx=10.0, frames=3)
    import netCDF4

    with netCDF4.Dataset(path) as nc:
        s, c = int(nc["contact_start"][2]), int(nc["contact_count"][2])
        i, j = nc["contact_i"][s:s + c], nc["contact_j"][s:s + c]
        solid = nc["contact_solid"][s:s + c].astype(bool)
    snap = read_snapshot(path)  # largest applied_delta: the last frame here
    assert snap["frame"] == 2
    expected = np.zeros(snap["radius"].size, int)
    for a, b in zip(i[solid], j[solid]):
        expected[a] += 1
        expected[b] += 1
    np.testing.assert_array_equal(snap["solid_count"], expected)
    assert snap["solid_count"].sum() == 2 * solid.sum()
    assert read_snapshot(path, frame=-3)["frame"] == 0
    with pytest.raises(ValueError, match="frame 5 out of range"):
        read_snapshot(path, frame=5)
