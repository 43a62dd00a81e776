"""Deep shear stress per run vs Table 1 and the Bagnold exponent on synthetic profiles."""

import pytest

from grainflow.fit import deep_stress

from .synthetic import TRUE, make_deep


def test_stress_table_and_bagnold(tmp_path):
    table = tmp_path / "table1.tsv"
    table.write_text("run\tN\tLx\tLy\tP_e\tV\tF_ratio\tminus_sigma_yx\n"
                     "P10V5\t5000\t50\t100\t10\t5\t\t5.0\nP50V5\t5000\t50\t100\t50\t5\t\t17.0\n")
    deep = [make_deep("P10V5", 1, sigma_yx=5.0), make_deep("P50V5", 2, sigma_yx=17.0, P_e=50.0)]
    core = deep_stress.core([], deep, {"table": str(table)})
    v = core.values
    assert v["sigma_yx_P10V5"].value == pytest.approx(5.1) and v["sigma_yx_P10V5"].stderr == 0.05
    assert core.extra["table1"]["P10V5"]["paper"] == 5.0
    assert core.extra["table1"]["P10V5"]["z"] == pytest.approx(2.0)
    assert abs(v["sigma_yx_profile_P50V5"].value - 17.0) < 3 * v["sigma_yx_profile_P50V5"].stderr
    b = v["bagnold_exponent"]
    assert abs(b.value - 2.0) < 3 * b.stderr and b.stderr < 0.05
    assert abs(v["bagnold_prefactor"].value - TRUE["bagnold_c"]) < 3 * v["bagnold_prefactor"].stderr


def test_missing_table_and_no_deep():
    with pytest.raises(FileNotFoundError, match="Table 1"):
        deep_stress.core([], [make_deep()], {"table": "/nonexistent/table1.tsv"})
    with pytest.raises(ValueError, match="--deep"):
        deep_stress.core([], [], {})


def test_table1_entry_carries_both_readings_and_steadiness():
    from grainflow.fit.deep_stress import core

    ds = make_deep("P10V5")
    ds.attrs.update(steady=0, steady_stress=0, unsteady_observables="sigma_yx_plate")
    out = core([], [ds], {"table": None})
    entry = out.extra["table1"]["P10V5"]
    assert entry["source"] == "plate" and entry["steady"] is False and out.extra["steady_runs"] == {"P10V5": False}
    assert out.values["sigma_yx_P10V5"].steady is False
    assert entry["plate"] == pytest.approx(5.1) and entry["bed"] == pytest.approx(5.0)
    assert out.values["sigma_yx_P10V5"].value == pytest.approx(5.1)


def test_a_runaway_run_says_so_in_its_value():
    from grainflow.fit.deep_stress import RUNAWAY_NOTE, core

    ds = make_deep("P20F10")
    ds.attrs.update(steady=0, runaway=1, steady_stress=0)
    out = core([], [ds], {"table": None})
    value = out.values["sigma_yx_P20F10"]
    assert value.steady is False and value.note == RUNAWAY_NOTE
    assert out.extra["table1"]["P20F10"]["runaway"] is True
    calm = core([], [make_deep("P10V5")], {"table": None}).values["sigma_yx_P10V5"]
    assert calm.note == ""


def test_a_stress_is_judged_on_its_own_steadiness_when_only_the_bed_creeps():
    from grainflow.fit.deep_stress import core

    ds = make_deep("P50V5")
    ds.attrs.update(steady=0, steady_stress=1, unsteady_observables="bed_velocity")
    value = core([], [ds], {"table": None}).values["sigma_yx_P50V5"]
    assert value.steady is True and "not steady in bed_velocity" in value.note
    ds.attrs.update(steady_stress=0)
    assert core([], [ds], {"table": None}).values["sigma_yx_P50V5"].steady is False
