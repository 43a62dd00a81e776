"""Tests of the LAMMPS ``atom_style sphere`` data-file reader and writer."""

import os
from pathlib import Path

import numpy as np
import pytest

from grainflow.bench.lammps_data import (LammpsData, disc_density_3d, read_lammps_data,
                                       write_lammps_data)

BENCH_DIR = Path(__file__).resolve().parents[3] / "shared" / "bench"
if not BENCH_DIR.is_dir():
    BENCH_DIR = Path("/work/shared/bench")

TINY = """LAMMPS data file via write_data, version 22 Jul 2025, timestep = 0, units = lj

# a comment line in the header
3 atoms
2 atom types   # trailing comment

0 10 xlo xhi
-0.5 5.0 ylo yhi
-0.5 0.5 zlo zhi

Atoms # sphere

3 2 1.1 1.7362 9.5 0.55 0 -1 0 0
1 1 0.9 2.1221 0.5 0.45 0 0 0 0

# comment between atom lines
2 1 1.0 1.9099 1.5 1.5 0 1 0 0

Velocities

2 0.5 -0.25 0 0 0 3.0
1 0 0 0 0 0 0
3 -1.5 2.5 0 0 0 -7.0
"""


def write(tmp_path, text, name="tiny.data"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_tiny_file_sorted_by_id(tmp_path):
    data = read_lammps_data(write(tmp_path, TINY))
    assert data.n == 3 and data.n_types == 2
    np.testing.assert_array_equal(data.ids, [1, 2, 3])
    np.testing.assert_array_equal(data.type, [1, 1, 2])
    np.testing.assert_allclose(data.diameter, [0.9, 1.0, 1.1])
    np.testing.assert_allclose(data.x, [0.5, 1.5, 9.5])
    np.testing.assert_allclose(data.y, [0.45, 1.5, 0.55])
    np.testing.assert_allclose(data.vx, [0.0, 0.5, -1.5])
    np.testing.assert_allclose(data.vy, [0.0, -0.25, 2.5])
    np.testing.assert_allclose(data.omega, [0.0, 3.0, -7.0])
    np.testing.assert_array_equal(data.image[:, 0], [0, 1, -1])
    assert data.box == (0.0, 10.0, -0.5, 5.0, -0.5, 0.5)
    assert data.Lx == 10.0


def test_missing_velocities_means_zero(tmp_path):
    text = TINY.split("Velocities")[0]
    data = read_lammps_data(write(tmp_path, text))
    assert not data.vx.any() and not data.vy.any() and not data.omega.any()


def test_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(3)
    n = 50
    d = rng.uniform(0.9, 1.1, n)
    data = LammpsData(ids=np.arange(1, n + 1), type=rng.integers(1, 4, n).astype(np.int32),
                      diameter=d, density=disc_density_3d(d), x=rng.uniform(0, 50, n),
                      y=rng.uniform(0, 20, n), z=np.zeros(n), vx=rng.normal(size=n),
                      vy=rng.normal(size=n), vz=np.zeros(n), omega=rng.normal(size=n),
                      box=(0.0, 50.0, -0.5, 20.0, -0.5, 0.5), n_types=3, title="round trip")
    path = write_lammps_data(tmp_path / "rt.data", data)
    back = read_lammps_data(path)
    for name in ("ids", "type", "diameter", "density", "x", "y", "vx", "vy", "omega"):
        np.testing.assert_array_equal(getattr(back, name), getattr(data, name), err_msg=name)
    assert back.box == data.box and back.title == "round trip"
    assert [p for p in os.listdir(tmp_path) if p.endswith(".part")] == []


def test_disc_density_gives_mass_d_squared():
    d = np.array([0.9, 1.0, 1.1])
    np.testing.assert_allclose(disc_density_3d(d) * np.pi * d**3 / 6, d**2)


@pytest.mark.parametrize("bad, message", [
    (TINY.replace("Atoms # sphere", "Atoms # atomic"), "style 'atomic'"),
    (TINY.replace("3 2 1.1 1.7362 9.5 0.55 0 -1 0 0", "3 2 1.1 1.7362 9.5"), "tiny.data:13: .*columns"),
    (TINY.replace("1 1 0.9 2.1221", "1 1 0.9 abc"), "tiny.data:14: .*not a number"),
    (TINY.replace("2 1 1.0 1.9099", "1 1 1.0 1.9099"), "duplicate atom id 1"),
    (TINY.replace("3 2 1.1", "3 5 1.1"), "tiny.data:13: atom type 5 out of range: allowed 1..2"),
    (TINY.replace("3 atoms", "4 atoms"), "Atoms section has 3 lines, header declares 4"),
    (TINY.replace("-0.5 5.0 ylo yhi\n", ""), "no 'ylo yhi'"),
    (TINY.replace("2 0.5 -0.25", "7 0.5 -0.25"), "tiny.data:21: Velocities line names atom id 7, not in Atoms"),
    (TINY.replace("0 10 xlo xhi", "10 0 xlo xhi"), "xhi = 0.0 must exceed xlo = 10.0"),
    (TINY.split("Atoms # sphere")[0], "no Atoms section"),
    (TINY[:TINY.index("2 1 1.0 1.9099")], r"Atoms section ends after 2 of 3 lines"),
])
def test_bad_files_name_file_and_problem(tmp_path, bad, message):
    with pytest.raises(ValueError, match=message):
        read_lammps_data(write(tmp_path, bad))


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="no_such.data"):
        read_lammps_data("/nonexistent/no_such.data")


@pytest.mark.skipif(not (BENCH_DIR / "bed500_settled.data").is_file(),
                    reason="shared/bench beds not present")
def test_shared_bed500():
    data = read_lammps_data(BENCH_DIR / "bed500_settled.data")
    assert data.n == 500 and data.n_types == 3
    np.testing.assert_array_equal(data.ids, np.arange(1, 501))
    counts = {t: int((data.type == t).sum()) for t in (1, 2, 3)}
    assert counts[2] == 50 and counts[1] + counts[2] + counts[3] == 500 and counts[3] > 0
    assert data.Lx == 50.0
    assert data.diameter.min() >= 0.9 and data.diameter.max() <= 1.1
    # the density column is LAMMPS's 3D convention for discs of mass d^2
    np.testing.assert_allclose(data.density, disc_density_3d(data.diameter), rtol=1e-9)
    assert np.all((data.x >= 0) & (data.x < 50))
    # frozen bottom row at rest; plate grains move as one body
    frozen, plate = data.type == 2, data.type == 3
    assert not data.vx[frozen].any() and not data.vy[frozen].any()
    assert np.ptp(data.vy[plate]) < 1e-12
    assert data.y[plate].min() > data.y[data.type == 1].mean()
