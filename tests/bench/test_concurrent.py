"""Tests of the concurrent-process bench (grainflow.bench.concurrent) and its CLI option."""

import json
from pathlib import Path

import numpy as np
import pytest

from grainflow.bench import concurrent
from grainflow.bench import harness as bench
from grainflow.cli import main

BENCH_DIR = Path(__file__).resolve().parents[3] / "shared" / "bench"
if not BENCH_DIR.is_dir():
    BENCH_DIR = Path("/work/shared/bench")
BED500 = BENCH_DIR / "bed500_settled.data"
needs_bed = pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")


@needs_bed
def test_rounds_time_each_case_and_ratios_are_those_of_the_same_round():
    r = concurrent.run_concurrent(BED500, bench.SCENE, warmup=5, steps=30, rounds=3)
    assert r["engine"] == "concurrent" and r["n"] == 500 and r["rounds"] == 3
    assert set(r["rates"]) == set(concurrent.CASES)
    assert all(len(v) == 3 and min(v) > 0 for v in r["rates"].values())
    for name, (num, den) in concurrent.RATIOS.items():
        want = np.array(r["rates"][num]) / np.array(r["rates"][den])
        assert np.allclose(r["ratios"][name], want)
    assert len(r["spread_together"]) == 3 and min(r["spread_together"]) >= 1.0
    rows = concurrent.summarize_concurrent(r)
    assert [row["ratio"] for row in rows] == list(concurrent.RATIOS)
    assert all(row["q25"] <= row["median"] <= row["q75"] and row["rounds"] == 3 for row in rows)
    text = concurrent.format_concurrent(rows)
    assert "two 1-thread processes at once / one alone (the ceiling)" in text
    assert f"{np.median(r['ratios']['together']):6.2f}" in text
    # 500 grains are too few for two threads (EngineSettings.grains_per_thread): said so
    assert r["threads_used"] == 1 and "grainflow 2 threads (1 used) / 1 thread" in text


@pytest.mark.parametrize("kwargs, message", [
    ({"rounds": 0}, "rounds = 0: allowed >= 1"),
    ({"steps": 0}, "steps = 0: allowed >= 1"),
    ({"warmup": -1}, "warmup = -1: allowed >= 0"),
])
def test_bad_parameters_name_the_field_and_the_range(kwargs, message):
    with pytest.raises(ValueError, match=message):
        concurrent.run_concurrent(BED500, bench.SCENE, **kwargs)


def test_missing_bed_is_named(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        concurrent.run_concurrent(tmp_path / "nope.data", bench.SCENE)


def test_a_worker_that_fails_reports_its_error(tmp_path):
    bad = tmp_path / "bad.data"
    bad.write_text("not a LAMMPS data file\n")
    with pytest.raises(RuntimeError, match="concurrent bench worker failed") as err:
        concurrent.run_concurrent(bad, bench.SCENE, steps=1, rounds=1)
    assert "bad.data:2: header has no 'xlo xhi' line" in str(err.value)


def test_a_worker_that_hangs_is_killed_at_the_timeout():
    import os
    import sys
    import time

    hung = concurrent._Worker([sys.executable, "-c", "import time; time.sleep(60)"], dict(os.environ),
                              timeout=1)
    t0 = time.monotonic()
    with pytest.raises(RuntimeError, match="no answer within timeout = 1 s: killed"):
        hung.answer()
    assert time.monotonic() - t0 < 30 and hung.proc.poll() is not None
    hung.close()


def test_cli_rejects_negative_rounds(capsys):
    rc = main(["bench", "--n", "500", "--concurrent", "-1", "--no-lammps"])
    assert rc == 1 and "--concurrent -1: allowed >= 0" in capsys.readouterr().err


@needs_bed
def test_cli_prints_the_ratios_under_the_table(capsys, tmp_path):
    out_file = tmp_path / "bench.jsonl"
    rc = main(["bench", "--init", str(BED500), "--steps", "30", "--warmup", "5", "--threads", "1",
               "--no-lammps", "--concurrent", "2", "--out", str(out_file)])
    out, err = capsys.readouterr()
    assert rc == 0
    rows = [json.loads(line) for line in out_file.read_text().splitlines()]
    assert [r["engine"] for r in rows] == ["grainflow", "concurrent"]
    assert "bench: concurrent n=500 rounds=2 steps=30" in err
    (line,) = [x for x in out.splitlines() if "grainflow 2 threads (1 used) / 1 thread" in x]
    assert f"{np.median(rows[-1]['ratios']['threads_2']):6.2f}" in line and "2 rounds" in line
