"""Session fixtures: synthetic reduced files on disk (see synthetic.py)."""

import pytest

from .synthetic import make_deep, make_thin


@pytest.fixture(scope="session")
def thin_files(tmp_path_factory):
    """Paths of synthetic thin ramps at P = 20, 30, 40 (named as the workflow names them)."""
    tmp_path = tmp_path_factory.mktemp("thin")
    paths = []
    for k, P in enumerate((20.0, 30.0, 40.0)):
        path = tmp_path / f"P{P:g}_ramp.nc"
        make_thin(P, seed=k).to_netcdf(path)
        paths.append(str(path))
    return paths


@pytest.fixture(scope="session")
def deep_files(tmp_path_factory):
    """Paths of two synthetic deep runs."""
    tmp_path = tmp_path_factory.mktemp("deep")
    paths = []
    for k, (run, s) in enumerate((("P10V5", 5.0), ("P50V5", 17.0))):
        path = tmp_path / f"{run}.nc"
        make_deep(run, seed=10 + k, sigma_yx=s, P_e=10.0 if k == 0 else 50.0).to_netcdf(path)
        paths.append(str(path))
    return paths
