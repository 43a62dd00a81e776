"""``grainflow convert --format amber IN OUT``: a file MDAnalysis opens."""

import warnings

import numpy as np
import pytest

from grainflow.cli import main

from test_trajectory import N, make_sample, write


def test_convert_command_writes_a_file_mdanalysis_opens(tmp_path, capsys):
    mda = pytest.importorskip("MDAnalysis")
    src = write(str(tmp_path / "t.nc"), 4)
    dst = tmp_path / "amber.nc"
    assert main(["convert", "--format", "amber", src, str(dst)]) == 0
    assert "amber" in capsys.readouterr().err
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(mda.Universe.empty(N, trajectory=True)._topology, str(dst), format="NCDF")
    assert u.trajectory.n_frames == 4
    np.testing.assert_allclose(u.trajectory[2].positions[:, 0], make_sample(2).x, rtol=1e-5)


def test_convert_names_a_missing_input(tmp_path, capsys):
    assert main(["convert", "--format", "amber", str(tmp_path / "none.nc"), str(tmp_path / "o.nc")]) == 1
    assert "none.nc" in capsys.readouterr().err
