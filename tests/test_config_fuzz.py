"""Random bad configs get a clean ValueError naming a field, never a traceback from deep inside."""

import copy
import re
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from grainflow import config as gc

ROOT = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
PRESET = gc.load_preset("quick", root=ROOT)
TABLE = gc.read_table1(ROOT / "config" / "table1.tsv")


def _paths(obj, prefix=()):
    if isinstance(obj, dict):
        for key, value in obj.items():
            yield prefix + (key,)
            yield from _paths(value, prefix + (key,))
    elif isinstance(obj, list):
        for i, value in enumerate(obj):
            yield prefix + (i,)
            yield from _paths(value, prefix + (i,))


BAD_VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                       st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=5),
                       st.lists(st.integers(-5, 5), max_size=3), st.just({}))


def _set(obj, path, value):
    for key in path[:-1]:
        obj = obj[key]
    obj[path[-1]] = value


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(target=st.sampled_from(["config", "preset"]), data=st.data(), value=BAD_VALUES)
def test_random_bad_value_gives_clean_error(target, data, value):
    config, preset = copy.deepcopy(CONFIG), copy.deepcopy(PRESET)
    doc = config if target == "config" else preset
    path = data.draw(st.sampled_from(list(_paths(doc))))
    _set(doc, path, value)
    try:
        gc.validate_study(config, preset, TABLE, root=ROOT)
    except ValueError as err:
        message = str(err)
        assert "\n" not in message
        assert " = " in message or "is missing" in message or "unknown key" in message, message


@settings(max_examples=40, deadline=None)
@given(key=st.text(alphabet="abcdefghij_", min_size=1, max_size=8))
def test_unknown_key_is_refused_and_named(key):
    config = copy.deepcopy(CONFIG)
    config["thin"]["x_" + key] = 1
    with pytest.raises(ValueError, match="x_" + key):
        gc.validate_study(config, PRESET, TABLE, root=ROOT)


def test_defaults_pass():
    for name in gc.preset_names(ROOT):
        gc.validate_study(CONFIG, gc.load_preset(name, root=ROOT), TABLE, root=ROOT)


def test_negative_pressure_named():
    config = copy.deepcopy(CONFIG)
    config["thin"]["pressures"] = [20, -30]
    with pytest.raises(ValueError, match=r"thin\.pressures\.1"):
        gc.validate_study(config, PRESET, TABLE, root=ROOT)


def test_table_row_without_drive_named():
    table = copy.deepcopy(TABLE)
    table[0]["V"] = None
    with pytest.raises(ValueError, match=r"^config/table1\.tsv run P10V5: give exactly one of V, F_ratio \(given: none\)$"):
        gc.validate_study(CONFIG, PRESET, table, root=ROOT)


@pytest.mark.parametrize("target, path, where", [
    ("preset", ("deep", "size_scale"), "preset quick: deep.size_scale = nan"),
    ("preset", ("deep", "run", "steady_tolerance"), "preset quick: deep.run.steady_tolerance = nan"),
    ("config", ("thin", "pressures", 1), "config/config.yaml: thin.pressures.1 = nan"),
])
def test_nan_is_named_where_a_schema_range_would_let_it_through(target, path, where):
    """Every comparison with NaN is false, so a range check alone passes it."""
    config, preset = copy.deepcopy(CONFIG), copy.deepcopy(PRESET)
    _set(config if target == "config" else preset, path, float("nan"))
    with pytest.raises(ValueError, match=rf"^{re.escape(where)}: allowed a number, not NaN$"):
        gc.validate_study(config, preset, TABLE, root=ROOT)


def test_a_preset_run_not_in_the_tables_is_named_with_its_entry():
    preset = copy.deepcopy(PRESET)
    preset["deep"]["runs"][1] = "P99V9"
    config = copy.deepcopy(CONFIG)
    assert not config["deep"]["runs"]  # the preset's runs apply
    with pytest.raises(ValueError, match=r"^preset quick deep\.runs\.1 = 'P99V9': no such run in "
                                         r"config/table1\.tsv or config/deep_variants\.tsv; allowed: P10V5, "):
        gc.validate_study(config, preset, TABLE, root=ROOT)
