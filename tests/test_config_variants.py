"""The deep variants table (config/deep_variants.tsv) and the sensitivity set (grainflow.config)."""

import copy
from pathlib import Path

import pytest
import yaml

from grainflow import config as gc

ROOT = Path(__file__).resolve().parents[1]
HEADER = "run\tbase\toverrides\twhat\n"


@pytest.fixture
def study():
    with open(ROOT / "config" / "config.yaml") as fh:
        config = yaml.safe_load(fh)
    preset = gc.load_preset("quick", root=ROOT)
    preset["deep"]["width_scale"] = 1.0  # the table's own box (quick narrows it)
    table = gc.read_table1(ROOT / "config" / "table1.tsv")
    return config, preset, table


def _table_file(tmp_path, *lines):
    path = tmp_path / "variants.tsv"
    path.write_text(HEADER + "".join(line + "\n" for line in lines))
    return path


def test_the_shipped_variants_resolve_with_their_own_seeds(study):
    config, preset, table = study
    variants = gc.load_variants(config, table, ROOT)
    rows = gc.deep_rows(table, variants)
    assert {"P10V5_heavy", "P10V5_gamma", "P10V5_s2", "P10V5_s3", "P20F10_ratio"} <= set(rows)
    base = gc.deep_scene(config, preset, rows["P10V5"], "deep")
    seeds = {gc.deep_scene(config, preset, rows[run], "deep")["seed"] for run in ("P10V5", "P10V5_s2", "P10V5_s3")}
    assert len(seeds) == 3 and base["seed"] == gc.run_seed(config["seed"], "deep/P10V5/deep")
    s2 = gc.deep_scene(config, preset, rows["P10V5_s2"], "deep")
    assert s2["seed"] == gc.run_seed(config["seed"], "deep/P10V5_s2/deep")
    assert {k: v for k, v in s2["geometry"].items() if k != "run"} == \
        {k: v for k, v in base["geometry"].items() if k != "run"}
    gamma = gc.deep_scene(config, preset, rows["P10V5_gamma"], "deep_prep")
    assert gamma["material"]["gamma_n"] == 16.7 and "e" not in gamma["material"]
    heavy = gc.deep_scene(config, preset, rows["P10V5_heavy"], "deep")
    assert heavy["geometry"]["top_plate_mass"] == 500.0 and base["geometry"]["top_plate_mass"] is None
    # m = P_e L_x / g: the plate's weight is the load, which stays the force P_e L_x
    assert heavy["geometry"]["top_plate_mass"] == heavy["geometry"]["P_e"] * heavy["geometry"]["Lx"]


def test_the_force_reading_row_gives_ten_L_x(study):
    config, preset, table = study
    rows = gc.deep_rows(table, gc.load_variants(config, table, ROOT))
    ratio = gc.deep_scene(config, preset, rows["P20F10_ratio"], "deep")
    g = ratio["geometry"]
    assert g["drive"] == "force" and g["F_t"] == pytest.approx(10 * g["Lx"]) and g["Lx"] == 50
    assert gc.deep_scene(config, preset, rows["P20F10"], "deep")["geometry"]["F_t"] == pytest.approx(20 * 50)
    prep = gc.deep_scene(config, preset, rows["P20F10_ratio"], "deep_prep")
    assert "F_t" not in prep["geometry"]  # the preparation has no drive


def test_per_box_overrides_follow_a_narrowed_box(study):
    config, preset, table = study
    rows = gc.deep_rows(table, gc.load_variants(config, table, ROOT))
    preset["deep"]["width_scale"] = 0.5
    heavy = gc.deep_scene(config, preset, rows["P10V5_heavy"], "deep")
    g = heavy["geometry"]
    assert g["Lx"] == 24 and g["top_plate_mass"] == pytest.approx(500 * 24 / 50)  # still P_e L_x / g
    ratio = gc.deep_scene(config, preset, rows["P20F10_ratio"], "deep")["geometry"]
    assert ratio["F_t"] == pytest.approx(10 * 24)


def test_solid_age_variant_sets_the_engine(study):
    config, preset, table = study
    rows = gc.deep_rows(table, gc.load_variants(config, table, ROOT))
    for kind in ("deep_prep", "deep"):
        assert gc.deep_scene(config, preset, rows["P10V5_tstar"], kind)["engine"]["solid_age"] == 2.2
    assert gc.deep_scene(config, preset, rows["P10V5"], "deep")["engine"]["solid_age"] == 1.1


@pytest.mark.parametrize("line, message", [
    ("P10V5_x\tP10V5\t{\"geometry\": {\"top_plate_mass\": 5\tmass",
     "run P10V5_x: overrides = '{\"geometry\": {\"top_plate_mass\": 5': not JSON"),
    ("P10V5_x\tP99V1\t{}\tseed", "run P10V5_x: base = 'P99V1' is not a Table 1 run; allowed: P10V5"),
    ("P10V5_x\tP10V5\t{\"geometry\": {\"colour\": 1}}\tcolour",
     "run P10V5_x: overrides.geometry.colour: unknown key; allowed F_t, Lx"),
    ("P10V5_x\tP10V5\t{\"physics\": {\"g\": 2}}\tgravity",
     "run P10V5_x: overrides.physics: unknown section; allowed geometry, material, engine, protocol"),
    ("P10V5\tP10V5\t{}\tagain", "run P10V5: run = 'P10V5' is already a Table 1 run"),
    ("P10V5-x\tP10V5\t{}\tdash", "run P10V5-x: run = 'P10V5-x': allowed letters and digits"),
    ("P10V5_x\tP10V5\t{}\t", "run P10V5_x: what is empty"),
    ("P10V5_x\tP10V5\t{}", "run P10V5_x: 3 cells: allowed 4"),
])
def test_bad_variant_rows_are_refused_in_one_line(study, tmp_path, line, message):
    config, _, table = study
    path = _table_file(tmp_path, line)
    with pytest.raises(ValueError) as err:
        gc.check_variants(gc.read_variants(path), table, str(path))
    text = str(err.value)
    assert "\n" not in text and text.startswith(str(path)) and message in text, text


def test_a_bad_override_value_names_the_variant(study, tmp_path):
    config, preset, table = study
    path = _table_file(tmp_path, "P10V5_x\tP10V5\t{\"geometry\": {\"top_plate_mass\": -1}}\tnegative mass")
    config = copy.deepcopy(config)
    config["deep"].update(variants=str(path), sensitivity=["P10V5_x"])
    with pytest.raises(ValueError) as err:
        gc.validate_study(config, preset, table, root=ROOT)
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(f"{path} run P10V5_x overrides.geometry.top_plate_mass (deep deep_prep job of run "
                           "P10V5_x): scene geometry.top_plate_mass = -1 out of range"), text


def test_sensitivity_and_runs_may_name_variants_only_known_ones(study):
    config, preset, table = study
    config = copy.deepcopy(config)
    assert gc.sensitivity_runs(config, preset, gc.deep_rows(table, gc.load_variants(config, table, ROOT)))[:2] == \
        ["P10V5", "P10V5_heavy"]
    config["deep"]["runs"] = ["P10V5", "P10V5_heavy"]
    scenes = gc.validate_study(config, preset, table, root=ROOT)
    assert ("deep", "P10V5_heavy") in scenes and ("deep", "P10V5_gamma") in scenes
    config["deep"]["sensitivity"] = ["P10V5_light"]
    with pytest.raises(ValueError, match=r"^deep.sensitivity.0 = 'P10V5_light': "
                                         r"not a variant of deep.variants = 'config/deep_variants.tsv'; "
                                         r"allowed: P10V5_heavy"):
        gc.validate_study(config, preset, table, root=ROOT)
    config["deep"]["sensitivity"] = []
    assert gc.preset_sensitivity(config, preset) == []
    config["deep"]["runs"] = ["P10V5_light"]
    with pytest.raises(ValueError, match="^deep.runs.0 = 'P10V5_light': no such run in config/table1.tsv or "
                                         "config/deep_variants.tsv; allowed: P10V5, "):
        gc.validate_study(config, preset, table, root=ROOT)
