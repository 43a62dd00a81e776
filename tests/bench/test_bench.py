"""Tests of the engine benchmark (grainflow.bench.harness, grainflow.bench.lammps, the CLI)."""

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from grainflow.bench import harness as bench
from grainflow.bench import lammps as lmp
from grainflow.bench.lammps_data import read_lammps_data

BENCH_DIR = Path(__file__).resolve().parents[3] / "shared" / "bench"
if not BENCH_DIR.is_dir():
    BENCH_DIR = Path("/work/shared/bench")
BED500 = BENCH_DIR / "bed500_settled.data"

try:
    from grainflow.dem import Simulation  # noqa: F401
    HAVE_ENGINE = True
except ImportError:
    HAVE_ENGINE = False
needs_engine = pytest.mark.skipif(not HAVE_ENGINE, reason="grainflow.dem engine not importable yet")


def pair_gaps(data, Lx):
    """Surface gaps of all pairs closer than 1.2 between centres (minimum image in x)."""
    i, j = np.triu_indices(data.n, 1)
    dx = data.x[i] - data.x[j]
    dx -= Lx * np.round(dx / Lx)
    dy = data.y[i] - data.y[j]
    close = dx * dx + dy * dy < 1.44
    i, j = i[close], j[close]
    gap = np.hypot(dx[close], dy[close]) - (data.diameter[i] + data.diameter[j]) / 2
    return i, j, gap


def test_deposit_bed_is_dense_without_overlaps():
    data = bench.deposit_bed(600, Lx=50.0, seed=4)
    assert data.n == 600
    m = int(50.0 // bench.ROW_SPACING)  # grains per row
    assert (data.type == 2).sum() == m and (data.type == 3).sum() == 2 * m
    assert data.diameter.min() >= 0.9 and data.diameter.max() <= 1.1
    np.testing.assert_allclose(data.y[data.type == 2], data.diameter[data.type == 2] / 2)
    i, j, gap = pair_gaps(data, 50.0)
    assert gap.min() > -1e-12  # no overlap anywhere, not even within the frozen row or the plate
    # every grain above the bottom row rests on (touches) a grain below it
    touching = gap < 1e-6
    resting = np.zeros(data.n, dtype=bool)
    lower = np.where(data.y[i] > data.y[j], i, j)
    resting[lower[touching]] = True
    assert resting[data.type != 2].all()
    # the plate is the top of the bed
    assert data.y[data.type == 3].min() > np.percentile(data.y[data.type == 1], 90)
    assert np.all((data.x >= 0) & (data.x < 50))


def test_deposit_bed_rejects_too_small():
    with pytest.raises(ValueError, match=r"n = 100: allowed >= 124 \(bottom row 41 \+ plate 82 \+ 1\)"):
        bench.deposit_bed(100)
    with pytest.raises(ValueError, match="Lx = 1.0"):
        bench.deposit_bed(100, Lx=1.0)


def test_protocol_defaults_and_overrides():
    assert bench.protocol(500) == (10000, 100000)
    assert bench.protocol(5000) == (10000, 2000)
    assert bench.protocol(20000) == (2500, 1000)
    assert bench.protocol(5000, steps=7, warmup=0) == (0, 7)
    with pytest.raises(ValueError, match="steps = 0"):
        bench.protocol(500, steps=0)
    with pytest.raises(ValueError, match="warmup = -1"):
        bench.protocol(500, warmup=-1)


def test_array_bytes_counts_each_buffer_once():
    class Holder:
        pass

    a = np.zeros(100)            # 800 B
    b = np.zeros(10, np.int32)   # 40 B
    h = Holder()
    h.a, h.view, h.items = a, a[::2], [b, {"again": a}, "text", 3]
    inner = Holder()
    inner.c = np.ones((5, 4))    # 160 B
    h.inner = inner
    assert bench.array_bytes(h) == 800 + 40 + 160


def test_summarize_medians_ratio_and_spread():
    rows = []
    for eng, vals in (("grainflow", [3e7, 2e7, 2.5e7]), ("lammps", [1e7, 1e7, 1.2e7])):
        for v in vals:
            rows.append({"engine": eng, "n": 5000, "threads": 1, "particle_steps_per_s": v,
                         "peak_rss_bytes": 10, "bytes_per_grain": 200.0})
    (s,) = bench.summarize(rows)
    assert s["grainflow"] == 2.5e7 and s["lammps"] == 1e7
    assert s["ratio"] == pytest.approx(2.5)
    assert s["grainflow_spread"] == pytest.approx(0.4) and s["lammps_spread"] == pytest.approx(0.2)
    assert s["grainflow_best"] == 3e7 and s["lammps_best"] == 1.2e7 and s["ratio_best"] == pytest.approx(2.5)
    table = bench.format_table([s], note="LAMMPS 20250722")
    assert "2.50" in table and "5000" in table and "LAMMPS 20250722" in table
    assert s["load"] is None and "machine load" not in table


def test_summarize_records_the_load_around_the_runs():
    rows = [{"engine": eng, "n": 500, "threads": 1, "particle_steps_per_s": 1e7, "peak_rss_bytes": 1,
             "bytes_per_grain": 1.0, "load_before": lo, "load_after": hi}
            for eng, lo, hi in (("grainflow", 0.4, 0.9), ("lammps", 0.9, 1.3))]
    (s,) = bench.summarize(rows)
    assert s["load"] == (0.4, 1.3)
    assert "machine load (1-minute average, around each run, the runs included): 0.40-1.30" in (
        bench.format_table([s]))


def test_the_table_says_when_the_force_kernel_ran_pair_by_pair():
    run = {"n": 500, "threads": 1, "particle_steps_per_s": 1e7, "peak_rss_bytes": 1, "bytes_per_grain": 1.0}
    rows = [{**run, "engine": "grainflow", "vector_passes": False}, {**run, "engine": "lammps"}]
    (s,) = bench.summarize(rows)
    assert s["vector_passes"] is False
    assert "pair by pair" in bench.format_table([s])
    rows[0]["vector_passes"] = True
    assert "pair by pair" not in bench.format_table(bench.summarize(rows))


def test_pair_coeffs_follow_the_bench_readme():
    args = lmp.pair_coeffs(bench.SCENE["material"]).split()
    expected = [2.0e5, 66666.6667, 33.4, 0.0, 0.3, 0]
    np.testing.assert_allclose([float(a) for a in args], expected, rtol=1e-9)


@pytest.mark.parametrize("omp", [False, True])
def test_lammps_input_uses_disc_integrator(omp):
    lines = lmp.lammps_commands("bed.data", bench.SCENE, omp=omp)
    assert "dimension 2" in lines and "atom_style sphere" in lines
    assert "set type * density/disc 1.2732395447" in lines
    assert "fix integ mobile nve/sphere disc" in lines
    assert not any("nve/sphere/omp" in line for line in lines)
    k = lines.index("fix integ mobile nve/sphere disc")
    # under -sf omp, the integrator is defined with the suffix off (nve/sphere/omp ignores disc)
    assert (lines[k - 1] == "suffix off") == omp
    assert any(line.startswith("fix body plate rigid single force * off on off torque * off off off")
               for line in lines)
    assert "neigh_modify delay 0 every 1 check yes exclude type 2 2 exclude type 3 3" in lines
    assert "fix grav mobile gravity 1 vector 0 -1 0" in lines  # plates feel no gravity
    # the frozen row damps as an infinite mass, like grainflow's fixed plate
    assert "fix hold frozen freeze" in lines


def test_lammps_env_makes_mpi_shim(tmp_path, monkeypatch):
    monkeypatch.setenv("GRAINFLOW_CACHE", str(tmp_path))
    if lmp._find_library_file(lmp.MPICH_SONAME) is None:
        pytest.skip("Debian libmpich12 not installed")
    env = lmp.lammps_env({"LD_LIBRARY_PATH": "/some/where"})
    if lmp._find_library_file(lmp.MPI_SONAME) is not None:
        assert env["LD_LIBRARY_PATH"] == "/some/where"  # nothing to do
        return
    shim = tmp_path / "mpi-shim"
    assert env["LD_LIBRARY_PATH"] == f"{shim}{os.pathsep}/some/where"
    link = shim / lmp.MPI_SONAME
    assert os.path.samefile(link, lmp._find_library_file(lmp.MPICH_SONAME))


def run_cli(argv, capsys):
    """Run a subcommand of grainflow.bench.cli as the ``grainflow`` dispatcher does."""
    import argparse

    from grainflow.bench import cli

    parser = argparse.ArgumentParser(prog="grainflow")
    cli.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    try:
        rc = args.func(args)
    except (ValueError, FileNotFoundError) as err:
        print(f"grainflow {args.command}: error: {err}", file=sys.stderr)
        rc = 1
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cli_bench_rejects_bad_arguments(capsys):
    rc, _, err = run_cli(["bench", "--n", "0", "--no-lammps"], capsys)
    assert rc == 1 and "--n 0: allowed >= 1" in err
    rc, _, err = run_cli(["bench", "--init", "/nonexistent/bed.data", "--no-lammps"], capsys)
    assert rc == 1 and "/nonexistent/bed.data" in err
    rc, _, err = run_cli(["bench", "--n", "500", "--paired", "-1", "--no-lammps"], capsys)
    assert rc == 1 and "--paired -1: allowed >= 0" in err


@needs_engine
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_time_paired_rounds_and_ratios():
    """Each case runs once a round; the ratios are those of the same round's rates."""
    r = bench.time_paired(BED500, warmup=5, steps=20, threads=(1, 2), rounds=3, lammps=False,
                          ideal=False)
    assert r["engine"] == "paired" and r["n"] == 500 and r["rounds"] == 3
    assert set(r["rates"]) == {"grainflow_1", "grainflow_2"} and r["ideal_work"] == 0
    assert all(len(v) == 3 and min(v) > 0 for v in r["rates"].values())
    assert set(r["ratios"]) == {"threads_2"}
    want = np.array(r["rates"]["grainflow_2"]) / np.array(r["rates"]["grainflow_1"])
    assert np.allclose(r["ratios"]["threads_2"], want)
    (row,) = bench.summarize_paired(r)
    assert row["ratio"] == "threads_2" and row["rounds"] == 3
    assert row["q25"] <= row["median"] <= row["q75"]
    assert row["median"] == pytest.approx(np.median(want))
    assert "grainflow 2 threads / grainflow 1 thread" in bench.format_paired([row])
    with pytest.raises(ValueError, match="rounds = 0: allowed >= 1"):
        bench.time_paired(BED500, rounds=0, lammps=False)
    # LAMMPS runs on one rank only, against grainflow on one thread: not without it
    r = bench.time_paired(BED500, warmup=5, steps=10, threads=(2,), rounds=1, lammps=True)
    assert set(r["rates"]) == {"grainflow_2"} and r["ratios"] == {}


@needs_engine
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="times compiled threads")
def test_time_paired_sets_the_engine_against_the_ideal_split_round_by_round():
    """The ideal split runs in the same rounds; the engine's speed-up over the ideal's
    is taken within each round."""
    r = bench.time_paired(BED500, warmup=5, steps=20, threads=(1, 2), rounds=3, lammps=False)
    assert set(r["rates"]) == {"grainflow_1", "grainflow_2", "ideal_1", "ideal_2"}
    assert all(len(v) == 3 and min(v) > 0 for v in r["rates"].values())
    assert r["ideal_work"] >= 1
    assert set(r["ratios"]) == {"threads_2", "ideal_2", "threads_2_of_ideal"}
    ideal = np.array(r["rates"]["ideal_2"]) / np.array(r["rates"]["ideal_1"])
    assert np.allclose(r["ratios"]["ideal_2"], ideal)
    assert np.allclose(r["ratios"]["threads_2_of_ideal"], np.array(r["ratios"]["threads_2"]) / ideal)
    text = bench.format_paired(bench.summarize_paired(r))
    assert "ideal split 2 threads / 1 thread (arithmetic in L1)" in text
    assert "grainflow 2 threads / 1 thread over the ideal split's" in text


def test_summarize_leaves_paired_results_to_their_own_summary():
    gf = {"engine": "grainflow", "n": 500, "threads": 1, "particle_steps_per_s": 2.0,
          "peak_rss_bytes": 1, "bytes_per_grain": 1.0}
    paired = {"engine": "paired", "n": 500, "threads": [1, 2], "ratios": {"threads_2": [1.5]}}
    (row,) = bench.summarize([gf, paired])
    assert row["threads"] == 1 and row["grainflow"] == 2.0


@needs_engine
def test_cli_bench_json_lines(tmp_path, monkeypatch, capsys):
    """The engine-built default bed (cached in a fresh cache dir), 200 timed steps."""
    monkeypatch.setenv("GRAINFLOW_CACHE", str(tmp_path))
    rc, out, _ = run_cli(["bench", "--n", "500", "--steps", "200", "--warmup", "50",
                          "--threads", "1", "--json", "--no-lammps"], capsys)
    assert rc == 0
    rows = [json.loads(line) for line in out.splitlines()]
    assert len(rows) == 1
    (r,) = rows
    for key in ("engine", "n", "threads", "particle_steps_per_s", "seconds", "steps"):
        assert key in r
    assert r["engine"] == "grainflow" and r["n"] == 500 and r["threads"] == 1 and r["steps"] == 200
    assert r["particle_steps_per_s"] == pytest.approx(500 * 200 / r["seconds"])
    assert r["plate_vx"] == pytest.approx(5.0)
    assert r["peak_rss_bytes"] > r["array_bytes"] > 500 * 8 * 8
    assert 0 <= r["load_before"] and 0 <= r["load_after"]
    bed = read_lammps_data(r["bed"])
    assert bed.n == 500 and set(np.unique(bed.type)) == {1, 2, 3}
    free = bed.type == 1
    assert np.sqrt(np.mean(bed.vx[free] ** 2 + bed.vy[free] ** 2)) < 0.02  # settled
    i, j, gap = pair_gaps(bed, 50.0)
    interacting = (bed.type[i] != bed.type[j]) | (bed.type[i] == 1)
    assert -0.01 < gap[interacting].min() < 0  # in contact, elastic overlaps only
    assert bed.y[bed.type == 3].min() > bed.y[free].max() - 1.5  # plate still on top
    assert Path(r["bed"]).parent == tmp_path / "bench"


@needs_engine
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_cli_bench_init_two_threads(capsys, tmp_path):
    out_file = tmp_path / "bench.jsonl"
    rc, out, _ = run_cli(["bench", "--init", str(BED500), "--steps", "100", "--warmup", "10",
                          "--threads", "2", "--json", "--no-lammps", "--out", str(out_file)], capsys)
    assert rc == 0
    (r,) = [json.loads(line) for line in out.splitlines()]
    assert r["threads"] == 2 and r["n"] == 500 and r["bed"] == str(BED500)
    assert [json.loads(line) for line in out_file.read_text().splitlines()][0]["seconds"] == r["seconds"]


@pytest.mark.skipif(not lmp.lammps_status()[0], reason="LAMMPS not importable")
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_lammps_run_holds_the_drive():
    r = lmp.run_lammps(BED500, bench.SCENE, warmup=20, steps=100)
    assert r["engine"] == "lammps" and r["n"] == 500 and r["threads"] == 1 and r["steps"] == 100
    assert r["particle_steps_per_s"] == pytest.approx(500 * 100 / r["seconds"])
    assert r["plate_vx"] == pytest.approx(5.0, abs=1e-9)
    assert r["peak_rss_bytes"] > 10 * 2**20


@pytest.mark.skipif(not lmp.lammps_status()[0], reason="LAMMPS not importable")
@pytest.mark.skipif(lmp.mpirun_path() is None, reason="no MPICH mpirun")
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_lammps_two_ranks():
    r = lmp.run_lammps(BED500, bench.SCENE, warmup=0, steps=50, ranks=2)
    assert r["ranks"] == 2 and r["threads"] == 2
    assert r["plate_vx"] == pytest.approx(5.0, abs=1e-9)


@needs_engine
@pytest.mark.skipif(not lmp.lammps_status()[0], reason="LAMMPS not importable")
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_cli_bench_with_lammps_reports_ratio(capsys):
    rc, out, _ = run_cli(["bench", "--init", str(BED500), "--steps", "100", "--warmup", "10",
                          "--threads", "1", "--json"], capsys)
    assert rc == 0
    rows = [json.loads(line) for line in out.splitlines()]
    assert [r["engine"] for r in rows] == ["grainflow", "lammps"]
    gf, lm = rows
    assert lm["ratio"] == pytest.approx(gf["particle_steps_per_s"] / lm["particle_steps_per_s"])


@needs_engine
@pytest.mark.skipif(not lmp.lammps_status()[0], reason="LAMMPS not importable")
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_cli_bench_paired_with_lammps(capsys, tmp_path):
    """The paired run in its own process, LAMMPS beside the engine: one result after the
    separate runs, with per-round ratios against LAMMPS on one rank, and its lines under
    the table."""
    out_file = tmp_path / "bench.jsonl"
    rc, out, err = run_cli(["bench", "--init", str(BED500), "--steps", "50", "--warmup", "10",
                            "--threads", "1", "--paired", "2", "--out", str(out_file)], capsys)
    assert rc == 0
    rows = [json.loads(line) for line in out_file.read_text().splitlines()]
    assert [r["engine"] for r in rows] == ["grainflow", "lammps", "paired"]
    p = rows[-1]
    assert set(p["rates"]) == {"grainflow_1", "lammps_1"} and p["rounds"] == 2
    want = np.array(p["rates"]["grainflow_1"]) / np.array(p["rates"]["lammps_1"])
    assert np.allclose(p["ratios"]["lammps_1"], want)
    assert "bench: paired    n=500 threads=1 and LAMMPS rounds=2 steps=50" in err
    (line,) = [x for x in out.splitlines() if "grainflow 1 thread / LAMMPS 1 rank" in x]
    assert f"{np.median(want):6.2f}" in line and "2 rounds" in line


@pytest.mark.slow
@needs_engine
@pytest.mark.skipif(not lmp.lammps_status()[0], reason="LAMMPS not importable")
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_grainflow_and_lammps_run_the_same_scene():
    """Same bed, same drive: the sheared layer dilates to the same plate height and
    resists with the same mean shear force (within the noise of 200 samples)."""
    warmup, samples, every = 10000, 200, 50
    r = lmp.run_lammps(BED500, bench.SCENE, warmup=warmup, steps=1, trace=(samples, every))
    sim = bench.make_simulation(read_lammps_data(BED500))
    sim.run(warmup + 1)
    y, fx = [], []
    for _ in range(samples):
        sim.run(every)
        s = sim.sample(contacts=False)
        y.append(s.plate_y[1])
        fx.append(s.plate_fx[1])
    load = bench.SCENE["P"] * bench.SCENE["Lx"]
    y_l, fx_l = np.array(r["trace_plate_y"]), np.array(r["trace_plate_fx"])
    assert abs(np.mean(y) - np.mean(y_l)) < 0.05
    # block standard errors (20 blocks) of the friction coefficient -F_x / (P Lx)
    def mean_se(v):
        blocks = np.asarray(v).reshape(20, -1).mean(axis=1) / load
        return blocks.mean(), blocks.std(ddof=1) / np.sqrt(20)
    (m_g, se_g), (m_l, se_l) = mean_se(fx), mean_se(fx_l)
    assert -0.6 < m_g < -0.05 and -0.6 < m_l < -0.05  # the plate is held back by the layer
    assert abs(m_g - m_l) < 4 * np.hypot(se_g, se_l) + 0.02


@needs_engine
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_profile_and_kernel_breakdown():
    r = bench.time_grainflow(BED500, bench.SCENE, warmup=10, steps=50, threads=1, profile=40)
    names = [p["name"] for p in r["profile"]]
    assert any(name.startswith("advance ") for name in names)  # the stepping kernel, by name
    assert 0 < sum(p["share"] for p in r["profile"]) <= 1.0 + 1e-9
    k = r["kernels_us"]
    for key in ("step", "forces", "verlet", "pack", "rebuild"):
        assert k[key] > 0, key
    assert k["pairs_per_grain"] >= k["contacts_per_grain"] >= 0
    assert set(k["force_passes"]) == {"sort", "gather", "law", "scatter", "history"}
    assert all(us >= 0 for us in k["force_passes"].values())
    assert r["cpu_seconds"] > 0 and r["particle_steps_per_cpu_s"] == pytest.approx(500 * 50 / r["cpu_seconds"])


@needs_engine
@pytest.mark.skipif(not (BENCH_DIR / "bed5000_settled.data").is_file(),
                    reason="shared/bench beds not present")
def test_thread_split_adds_each_phases_slowest_share_on_copies():
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS >= 2")
    sim = bench.make_simulation(read_lammps_data(BENCH_DIR / "bed5000_settled.data"), bench.SCENE,
                                threads=2)
    sim.run(5)
    assert sim.threads_used == 2
    before = [a.copy() for a in (sim._pa, sim._cdt, sim._cst)]
    k = bench.thread_split(sim, reps=5)
    assert all(np.array_equal(a, b) for a, b in zip(before, (sim._pa, sim._cdt, sim._cst)))
    assert len(k["slabs"]) == 4 and len(k["moves"]) == 2 and min(k["slabs"] + k["moves"]) > 0
    s, m = k["slabs"], k["moves"]
    assert k["phases"] == [max(s[0], s[2]), max(s[1] + m[0], s[3] + m[1])]
    assert k["step"] == pytest.approx(sum(k["phases"]))
    assert k["serial"] == pytest.approx(sum(s) + sum(m))
    assert k["speedup"] == pytest.approx(k["serial"] / k["step"])
    assert 1.0 <= k["speedup"] <= 2.0  # the slowest share of a phase is at least the mean
    assert 0 < k["call"]["move"] and 0 < k["call"]["slab"] < min(s), "the calls' own cost, taken off"
    with pytest.raises(RuntimeError, match="one thread"):
        bench.thread_split(bench.make_simulation(read_lammps_data(BED500), bench.SCENE), reps=1)


@needs_engine
@pytest.mark.skipif(not (BENCH_DIR / "bed5000_settled.data").is_file(),
                    reason="shared/bench beds not present")
def test_cli_profile_on_two_threads_prints_the_thread_split(capsys):
    rc, out, _ = run_cli(["bench", "--init", str(BENCH_DIR / "bed5000_settled.data"), "--steps",
                          "20", "--warmup", "5", "--threads", "2", "--profile", "10",
                          "--no-lammps"], capsys)
    assert rc == 0
    (line,) = [x for x in out.splitlines() if x.startswith("thread split, n=5000, 2 threads")]
    assert "phases" in line and "on one thread: at most" in line


@needs_engine
@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_scratch_bytes_is_what_the_force_kernel_allocates():
    from grainflow.dem import kernels as K

    sim = bench.make_simulation(read_lammps_data(BED500), bench.SCENE)
    sim.run(2)
    iscr, fscr, packed = K.pair_scratch(sim._start, sim._pa)
    assert sim._start[-1] > 100
    assert bench.scratch_bytes(sim) == iscr.nbytes + fscr.nbytes + packed.nbytes
    # per listed pair: 5 uint32 rows (touching, owner row, the rows of a touching pair,
    # block masks) and 9 float64 rows; per grain: its packed row (8 float64)
    assert bench.scratch_bytes(sim) == sim._start[-1] * (5 * 4 + 9 * 8) + sim._pa.shape[1] * 8 * 8


def test_study_scenes_on_the_bench_geometry():
    from grainflow.dem import Material

    thin, deep = bench.scene_named("thin"), bench.scene_named("deep")
    assert (thin["P"], thin["V"], thin["material"]["mu"]) == (40.0, 1.0, 0.5)
    assert Material(**thin["material"]).restitution() == pytest.approx(0.92, rel=1e-9)
    assert (deep["P"], deep["V"], deep["material"]["mu"]) == (10.0, 5.0, 0.3)
    assert Material(**deep["material"]).restitution() == pytest.approx(0.82, rel=1e-9)
    assert bench.scene_named("bed") == bench.SCENE
    with pytest.raises(ValueError, match="scene = 'wide' not known"):
        bench.scene_named("wide")
