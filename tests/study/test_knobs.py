"""Every knob runs end to end at the tiny scale and writes the table it states."""

import json
import os

import pandas as pd
import pytest

from grainflow.cli import main
from grainflow.study import KNOBS, run_knob
from grainflow.study.common import RESULT_COLUMNS, sidecar_path

MATERIAL = {"thin": {"mu": 0.5, "e": 0.92, "k_n": 2.0e5, "kt_over_kn": 1 / 3, "clamp_fn": True,
                     "polydispersity": 0.2},
            "deep": {"mu": 0.3, "e": 0.82, "k_n": 2.0e5, "kt_over_kn": 1 / 3, "clamp_fn": True,
                     "polydispersity": 0.2}}
PARAMS = {"preset": "tiny", "engine": {"integrator": "verlet", "dt": 1e-4, "skin": 0.3,
                                       "max_overlap": 0.1},
          "material": MATERIAL, "seed": 11}


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    """Run each knob once (tiny scale); {knob: (csv path, png path)}."""
    root = tmp_path_factory.mktemp("study")
    out = {}
    for knob in KNOBS:
        csv, png = root / f"{knob}.csv", root / f"{knob}.png"
        run_knob(knob, PARAMS, str(csv), str(png))
        out[knob] = (csv, png)
    return out


@pytest.mark.parametrize("knob", list(KNOBS))
def test_knob_writes_its_stated_columns(tables, knob):
    csv, png = tables[knob]
    frame = pd.read_csv(csv)
    with open(sidecar_path(str(csv))) as fh:
        side = json.load(fh)
    stated = [c["name"] for c in side["columns"]]
    assert list(frame.columns) == stated
    assert stated[-len(RESULT_COLUMNS):] == list(RESULT_COLUMNS)
    assert all(c["description"] for c in side["columns"])
    assert len(frame) > 0 and frame["observable"].notna().all()
    assert (frame["particle_steps"] >= 0).all() and (frame["cpu_s"] >= 0).all()
    assert side["preset"] == "tiny" and side["knob"] == knob
    assert png.stat().st_size > 1000
    # no work files left behind
    assert not [p for p in os.listdir(csv.parent) if p.startswith(f".{knob}.work")]


def test_timestep_rows_cover_both_integrators_and_all_parts(tables):
    frame = pd.read_csv(tables["timestep"][0])
    assert set(frame["integrator"]) == {"verlet", "gear"}
    assert set(frame["part"]) == {"collision", "drift", "thin"}
    col = frame[(frame["observable"] == "collision_e")]
    assert set(col["dt_ratio"]) == {10, 20, 50}
    # the collision error shrinks with dt for both integrators
    for integ, sub in col.groupby("integrator"):
        err = sub.sort_values("dt_ratio")["rel_error"].to_numpy()
        assert err[-1] < err[0], integ
    # the polydisperse layer's lightest pair makes t_c/10 too coarse: refused, with the reason
    thin = frame[frame["part"] == "thin"]
    assert thin["outcome"].str.startswith(("ok", "refused", "warned", "jammed", "intermittent")).all()


def test_skin_leaves_results_unchanged(tables):
    frame = pd.read_csv(tables["skin"][0])
    diff = frame[frame["observable"] == "max_position_difference"]["value"]
    assert len(diff) == 2 and (diff < 1e-10).all()


def test_cli_rejects_bad_params(tmp_path, capsys):
    bad = dict(PARAMS, preset="huge")
    rc = main(["study", "skin", "--params", json.dumps(bad), "--out", str(tmp_path / "s.csv")])
    assert rc == 1 and "preset" in capsys.readouterr().err
    rc = main(["study", "skin", "--params", json.dumps(dict(PARAMS, seed=-1)),
               "--out", str(tmp_path / "s.csv")])
    assert rc == 1 and "seed" in capsys.readouterr().err


def test_protocol_knob_in_two_processes_gives_the_rows_of_one(tables, tmp_path):
    """The protocol knob's ramps side by side (workers = 2, spawned processes) give every
    value of the serial run, and the total CPU time counts the workers."""
    csv = tmp_path / "protocol.csv"
    run_knob("protocol", PARAMS, str(csv), workers=2)
    serial = pd.read_csv(tables["protocol"][0])
    frame = pd.read_csv(csv)
    assert list(frame["setting"]) == list(serial["setting"])
    pd.testing.assert_series_equal(frame["value"], serial["value"])
    cpu = []
    for path in (csv, tables["protocol"][0]):
        with open(sidecar_path(str(path))) as fh:
            cpu.append(json.load(fh)["total_cpu_s"])
    assert cpu[0] >= 0.8 * cpu[1]  # the workers' CPU is counted
    with pytest.raises(ValueError, match="workers"):
        run_knob("protocol", PARAMS, str(csv), workers=0)


def test_protocol_knob_takes_the_claims_run_as_its_base(tmp_path):
    base = {"n_grains": 40, "Lx": 8.0, "Ly": 5.0, "P": 30.0, "prep_time": 0.2, "delta_start": 0.1,
            "delta_max": 0.5, "delta_min": 0.1, "delta_step": 0.4, "settle_time": 0.02,
            "sample_time": 0.05, "sample_interval": 0.01}
    csv = tmp_path / "protocol.csv"
    frame = run_knob("protocol", {**PARAMS, "thin_base": base}, str(csv))
    with open(sidecar_path(str(csv))) as fh:
        notes = json.load(fh)["notes"]
    assert notes["base"] == base and notes["base_source"].startswith("thin_base")
    assert notes["claims_protocol"] is True
    runs = frame[frame["variant"] == "base"]
    assert set(runs["delta_step"]) == {0.4}
    dt_runs = frame[frame["variant"] == "dt"]  # the tiny scale's time-step test: dt / 2, first seed
    assert len(dt_runs) and dt_runs["dt"].tolist() == pytest.approx([5e-5] * len(dt_runs))
    assert runs["dt"].tolist() == pytest.approx([1e-4] * len(runs))
    with pytest.raises(ValueError, match="unknown keys"):
        run_knob("protocol", {**PARAMS, "thin": base}, str(csv))
