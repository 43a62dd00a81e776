"""Tests of the in-process A/B of two engine source trees (grainflow.bench.ab, ``bench-ab``)."""

from pathlib import Path

import numpy as np
import pytest

import grainflow
from grainflow.bench import ab
from grainflow.cli import main

BENCH_DIR = Path(__file__).resolve().parents[3] / "shared" / "bench"
if not BENCH_DIR.is_dir():
    BENCH_DIR = Path("/work/shared/bench")
BED500 = BENCH_DIR / "bed500_settled.data"
#: the tree this grainflow was imported from
SRC = Path(grainflow.__file__).resolve().parents[1]


def test_check_source_names_the_argument_and_what_is_allowed(tmp_path):
    with pytest.raises(ValueError, match=r"src_b = .*: not a source tree; allowed: a folder "
                                         r"holding grainflow/__init__.py"):
        ab.check_source(tmp_path, "src_b")
    assert ab.check_source(SRC, "src_a") == str(SRC)


def test_run_ab_rejects_bad_parameters(tmp_path):
    with pytest.raises(ValueError, match="rounds = 0: allowed >= 1"):
        ab.run_ab(SRC, SRC, BED500, rounds=0)
    with pytest.raises(ValueError, match="warmup = -1: allowed >= 0"):
        ab.run_ab(SRC, SRC, BED500, warmup=-1)
    with pytest.raises(ValueError, match="data_file = .*: no such file"):
        ab.run_ab(SRC, SRC, tmp_path / "none.data")


@pytest.mark.skipif(not BED500.is_file(), reason="shared/bench beds not present")
def test_a_tree_against_itself_alternates_rounds_and_reports_their_ratios():
    r = ab.run_ab(SRC, SRC, BED500, warmup=5, steps=20, rounds=3)
    assert len(r["rates"]["a"]) == len(r["rates"]["b"]) == 3
    want = np.array(r["rates"]["b"]) / np.array(r["rates"]["a"])
    assert np.allclose(r["ratios"], want)
    assert r["q25"] <= r["median"] <= r["q75"]
    assert r["median"] == pytest.approx(np.median(want))
    assert ab.format_ab(r).startswith(f"B/A {r['median']:.3f}")


def test_cli_bench_ab_rejects_a_folder_without_the_package(tmp_path, capsys):
    rc = main(["bench-ab", str(tmp_path), str(SRC), "--init", str(BED500)])
    assert rc == 1 and "src_a = " in capsys.readouterr().err
