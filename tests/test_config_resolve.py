"""Resolution of the study config into job parameters (grainflow.config)."""

import copy
from pathlib import Path

import pytest
import yaml

from grainflow import config as gc

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def study():
    with open(ROOT / "config" / "config.yaml") as fh:
        config = yaml.safe_load(fh)
    preset = gc.load_preset("quick", root=ROOT)
    table = gc.read_table1(ROOT / "config" / "table1.tsv")
    return config, preset, table


def test_table1_is_the_papers(study):
    _, _, table = study
    rows = {r["run"]: r for r in table}
    assert list(rows) == ["P10V5", "P10V50", "P50V5", "P50V50", "P50V5L", "P50V50L", "P20F10", "P20F20XL"]
    assert [r["minus_sigma_yx"] for r in table] == [5.0, 6.0, 17.0, 25.0, 18.5, 26.5, 20.0, 20.0]
    assert rows["P20F20XL"]["N"] == 19200 and rows["P20F20XL"]["Lx"] == 96
    assert rows["P20F10"]["V"] is None and rows["P20F10"]["F_ratio"] == 10


def test_force_driven_run_uses_table_stress(study):
    config, preset, table = study
    rows = {r["run"]: r for r in table}
    geometry = gc.deep_geometry(config, preset, rows["P20F10"])
    # SPEC.md section 5: F_t = -sigma_yx * L_x, not F_ratio * P_e * L_x
    assert geometry["drive"] == "force" and geometry["F_t"] == pytest.approx(20.0 * geometry["Lx"])
    assert gc.deep_geometry(config, preset, rows["P10V5"])["V"] == 5.0


def test_size_scale_keeps_grain_density(study):
    config, preset, table = study
    preset = copy.deepcopy(preset)
    preset["deep"].update(size_scale=0.04, width_scale=1.0)
    g = gc.deep_geometry(config, preset, table[0])
    assert g["n_grains"] == 200 and g["Lx"] == 10 and g["Lx"] % 2 == 0
    assert g["n_grains"] / (g["Lx"] * g["Ly"]) == pytest.approx(5000 / (50 * 100))


def test_width_scale_narrows_the_box_and_keeps_the_depth(study):
    config, preset, table = study
    preset = copy.deepcopy(preset)
    preset["deep"].update(size_scale=1.0, width_scale=0.5)
    g = gc.deep_geometry(config, preset, table[0])
    assert g["Lx"] == 24 and g["n_grains"] == 2400 and g["Ly"] == table[0]["Ly"]  # 25 rounds to even
    assert g["n_grains"] / g["Lx"] == pytest.approx(5000 / 50)   # grains per unit width: the same depth
    force = next(r for r in table if r.get("V") is None)
    assert gc.deep_geometry(config, preset, force)["F_t"] == pytest.approx(force["minus_sigma_yx"] * 24)
    preset["deep"]["width_scale"] = 0.05
    with pytest.raises(ValueError, match=r"width_scale = 0\.05 make .* L_x = 2: .*raise size_scale or width_scale"):
        gc.deep_geometry(config, preset, table[0])


def test_prep_scene_shared_and_independent_of_drive(study):
    config, preset, table = study
    rows = {r["run"]: r for r in table}
    prep = gc.deep_scene(config, preset, rows["P10V5"], "deep_prep")
    assert "V" not in prep["geometry"] and "drive" not in prep["geometry"]
    thin_prep = gc.thin_scene(config, preset, 40, "thin_prep")
    assert thin_prep["geometry"]["P"] == 40.0 and thin_prep["material"]["mu"] == 0.5
    assert "polydispersity" not in thin_prep["material"]


def test_ramp_override_touches_only_its_pressure(study):
    config, preset, _ = study
    config["thin"]["ramp_overrides"] = {"P40": {"delta_step": 0.01}}
    assert gc.thin_scene(config, preset, 40, "thin_ramp")["protocol"]["delta_step"] == 0.01
    assert gc.thin_scene(config, preset, 30, "thin_ramp") == gc.thin_scene(
        {**config, "thin": {**config["thin"], "ramp_overrides": {}}}, preset, 30, "thin_ramp")


def test_threshold_protocol_is_the_relax_pressure_ramp(study):
    config, preset, _ = study
    config["thin"]["ramp_overrides"] = {"P40": {"delta_step": 0.0125}}
    base = gc.thin_threshold_protocol(config, preset)
    ramp = gc.thin_scene(config, preset, 40, "thin_ramp")["protocol"]
    assert base["P"] == 40.0 and base["delta_step"] == 0.0125
    assert base["n_grains"] == preset["thin"]["geometry"]["n_grains"]
    assert base["prep_time"] == preset["thin"]["prep"]["time"]
    assert {k: base[k] for k in ("settle_time", "sample_time", "delta_max")} == {
        k: ramp[k] for k in ("settle_time", "sample_time", "delta_max")}


def test_seeds_differ_between_jobs_and_are_stable():
    assert gc.run_seed(1, "a") == gc.run_seed(1, "a")
    assert gc.run_seed(1, "a") != gc.run_seed(1, "b") != gc.run_seed(2, "b")


@pytest.mark.parametrize("mutate, message", [
    (lambda c, p: c["thin"].update(relax_pressure=35), r"thin\.relax_pressure = 35: must be one of"),
    (lambda c, p: c["thin"].update(ramp_overrides={"P99": {}}), r"thin\.ramp_overrides\.P99"),
    (lambda c, p: c["deep"].update(runs=["P99V1"]), r"deep\.runs"),
    (lambda c, p: p["thin"]["ramp"].update(delta_start=0.9),
     r"^preset quick thin\.ramp\.delta_start \(thin thin_ramp job at P = 20\): scene protocol"
     r"\.delta_start = 0\.9 exceeds delta_max = 0\.5"),
    (lambda c, p: c["thin"]["ramp_overrides"].update(P40={"delta_step": 1.0}),
     r"^config thin\.ramp_overrides\.P40\.delta_step \(thin thin_ramp job at P = 40\): .*"
     r"allowed delta_step <= 0\.4"),
    (lambda c, p: p["thin"]["geometry"].update(Lx=51), r"^preset quick thin\.geometry\.Lx .*multiple of 2"),
    (lambda c, p: p["thin"]["geometry"].update(n_grains=5000), r"^preset quick thin\.geometry .*fill"),
    (lambda c, p: c["thin"].update(pressures=[20, 40, 5000]),
     r"^config thin\.pressures \(thin thin_prep job at P = 5000\): scene geometry\.P = 5000"),
    (lambda c, p: c["thin"].update(pressures=[20, -30]), r"^thin\.pressures\.1: pressure P = -30"),
    (lambda c, p: c["material"]["deep"].update(k_n=2e3),
     r"^config/table1\.tsv run P10V5 P_e \(deep deep_prep job of run P10V5\): .*raise k_n"),
    (lambda c, p: p["engine"].update(skin=3.0), r"^preset quick engine\.skin .*0\.0 < value <= 2\.0"),
    (lambda c, p: p["engine"].update(integrator="leapfrog"), r"^preset quick engine\.integrator"),
    (lambda c, p: c["material"]["thin"].update(kt_over_kn=0),
     r"^config material\.thin\.kt_over_kn .*friction would be off without saying so"),
    (lambda c, p: p["reduce"].update(min_blocks=1), r"^preset quick reduce: min_blocks = 1 out of range"),
])
def test_bad_values_are_refused_in_one_line_naming_their_source(study, mutate, message):
    config, preset, table = study
    config, preset = copy.deepcopy(config), copy.deepcopy(preset)
    mutate(config, preset)
    with pytest.raises(ValueError, match=message) as err:
        gc.validate_study(config, preset, table, root=ROOT)
    assert "\n" not in str(err.value)


def test_frictionless_grains_are_stated_by_mu_zero(study):
    config, preset, table = study
    config = copy.deepcopy(config)
    config["material"]["thin"].update(kt_over_kn=0, mu=0)
    scene = gc.thin_scene(config, preset, 40, "thin_ramp")
    assert scene["material"]["kt_over_kn"] == 0 and scene["material"]["mu"] == 0


def test_odd_table_width_is_refused_not_rounded(study):
    config, preset, table = study
    rows = copy.deepcopy(table)
    rows[0]["Lx"] = 51
    with pytest.raises(ValueError, match=r"^config/table1\.tsv run P10V5: Lx = 51: allowed an even"):
        gc.validate_study(config, preset, rows, root=ROOT)
    with pytest.raises(ValueError, match="run P10V5: Lx = 51"):
        gc.deep_geometry(config, {"deep": {"size_scale": 0.25}}, rows[0])


def test_a_scale_too_small_for_a_bed_is_refused(study):
    config, _, table = study
    with pytest.raises(ValueError, match=r"size_scale = 0\.001, deep.width_scale = 1 make .* run P10V5 5 grains"):
        gc.deep_geometry(config, {"deep": {"size_scale": 0.001}}, table[0])


def test_scenes_come_out_validated_with_overrides(study):
    config, preset, table = study
    base = gc.thin_scene(config, preset, 40, "thin_ramp")
    changed = gc.thin_scene(config, preset, 40, "thin_ramp", {"engine": {"dt": 1e-4}})
    assert base["protocol"]["format"] == "netcdf4"        # the gate's defaults are filled in
    assert {k: v for k, v in changed.items() if v != base[k]} == {
        "engine": {**base["engine"], "dt": 1e-4}}
    deep = gc.deep_scene(config, preset, table[0], "deep", {"protocol": {"steady_window": 20.0}})
    assert deep["protocol"]["steady_window"] == 20.0 and deep["geometry"]["polydispersity"] == 0.2
    with pytest.raises(ValueError, match="unknown section 'colour'"):
        gc.thin_scene(config, preset, 40, "thin_ramp", {"colour": {}})


def test_unknown_preset_lists_choices():
    with pytest.raises(ValueError, match="allowed: paper, quick, smoke"):
        gc.load_preset("fast", root=ROOT)


def test_pressure_names_are_written_and_read_one_way():
    assert gc.fmt_pressure(40) == "40" and gc.fmt_pressure(40.0) == "40"
    assert gc.fmt_pressure(22.5) == "22.5" and gc.fmt_pressure(1e-5) == "0.00001"
    for P in (20, 22.5, 25, 40, 0.001, 1234567):
        assert gc.parse_pressure(f"results/x/P{gc.fmt_pressure(P)}_ramp.nc") == P
        assert gc.parse_pressure(f"P{gc.fmt_pressure(P)}") == P
    assert isinstance(gc.parse_pressure("P40_ramp.nc"), int)
    for bad in ("P-3_ramp.nc", "ramp.nc", "P1e-05"):
        with pytest.raises(ValueError, match="does not name a pressure"):
            gc.parse_pressure(bad)
    with pytest.raises(ValueError, match="allowed a finite number > 0"):
        gc.fmt_pressure(0)


def test_thin_ramp_ids_name_each_seed_of_each_pressure_one_way(study):
    config, preset, _ = study
    preset = {**preset, "thin": {**preset["thin"], "seeds": 3}}
    assert gc.thin_ramp_ids(config, preset, "first") == ["P20", "P30", "P40"]
    assert gc.thin_ramp_ids(config, preset, "more") == ["P20_seed2", "P30_seed2", "P40_seed2",
                                                        "P20_seed3", "P30_seed3", "P40_seed3"]
    ids = gc.thin_ramp_ids(config, preset)
    assert ids == gc.thin_ramp_ids(config, preset, "first") + gc.thin_ramp_ids(config, preset, "more")
    for ramp in ids:
        P, seed = gc.parse_ramp(ramp)
        assert gc.ramp_id(P, seed) == ramp and gc.parse_pressure(f"{ramp}_ramp.nc") == P
    assert gc.parse_ramp("P22.5_seed12") == (22.5, 12)
    for bad in ("P40_seed1", "P40_seed0", "P40_s2", "40", "P40_seed2_ramp"):
        with pytest.raises(ValueError, match="ramp id"):
            gc.parse_ramp(bad)
    with pytest.raises(ValueError, match=r"thin\.seeds = 0 out of range: allowed an integer >= 1"):
        gc.thin_seeds({"name": "x", "thin": {"seeds": 0}})
    assert gc.thin_seeds({"thin": {}}) == 1


def test_a_further_seed_is_its_own_preparation_and_the_first_is_unchanged(study):
    config, preset, _ = study
    first = gc.thin_scene(config, preset, 40, "thin_ramp")
    # the first ramp keeps the seed it had before seeds were counted (its results stay valid)
    assert first["seed"] == gc.run_seed(config["seed"], "thin/P40/thin_ramp")
    assert gc.thin_scene(config, preset, 40, "thin_ramp", seed=1) == first
    second = gc.thin_scene(config, preset, 40, "thin_ramp", seed=2)
    prep2 = gc.thin_scene(config, preset, 40, "thin_prep", seed=2)
    assert second["seed"] != first["seed"] and prep2["seed"] != gc.thin_scene(config, preset, 40, "thin_prep")["seed"]
    assert {**second, "seed": first["seed"]} == first  # only the seed differs


def test_overdamped_material_refused_at_config_time(study):
    config, preset, table = study
    config = copy.deepcopy(config)
    del config["material"]["deep"]["e"]
    config["material"]["deep"]["gamma_n"] = 700.0   # sqrt(k_n/m_e) ~ 632 for the mean pair
    with pytest.raises(ValueError, match=r"^config material\.deep \(deep deep_prep job of run P10V5\): "
                                         r"scene material: gamma_n = 700.0 is overdamped"):
        gc.validate_study(config, preset, table, root=ROOT)


def test_time_step_beyond_tc_over_10_refused(study):
    config, preset, table = study
    preset = copy.deepcopy(preset)
    preset["engine"]["dt"] = 1e-3      # t_c ~ 4.5e-3 for the smallest pair
    with pytest.raises(ValueError, match=r"^preset quick engine\.dt \(thin thin_prep job at P = 20\): "
                                         r"scene engine\.dt = 0.001 too large.*allowed dt <= t_c/10"):
        gc.validate_study(config, preset, table, root=ROOT)


def test_restitution_of_gamma_n_reading():
    # the paper's printed deep set: gamma_n = 16.7 gives e = 0.92, not 0.82 (SPEC.md section 3)
    mat = {"mu": 0.3, "gamma_n": 16.7, "k_n": 2e5, "kt_over_kn": 1 / 3, "clamp_fn": True,
           "polydispersity": 0.2}
    assert gc.restitution_of(mat) == pytest.approx(0.92, abs=0.005)
    assert gc.restitution_of({**{k: v for k, v in mat.items() if k != "gamma_n"}, "e": 0.82}) == pytest.approx(0.82)
