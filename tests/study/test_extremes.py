"""The extremes knob: each case either works (its physics checked here) or is refused
with a message naming the field and the allowed range.  One run at the tiny scale
feeds the table tests; the refusals are also checked at their source."""

import json
import math

import pandas as pd
import pytest
from test_knobs import PARAMS

from grainflow.scenes.config import MAX_MEAN_OVERLAP, check_soft_contact_pressure
from grainflow.study import run_knob, scale
from grainflow.scenes.config import max_stable_dt
from grainflow.study.extremes import PARAM_COLUMNS

CASES = [
    "baseline (preset dt and material)", "dt = t_c/10", "dt = 1.2 t_c/10", "e = 1",
    "e = 0.05 (strong damping)", "overdamped gamma_n", "e = 0", "mu = 0", "mu = 100", "P = 1",
    "P = 10", "P = 100", "P = 1000", "P above the soft-contact limit",
    "delta = 3 (far above yield)", "delta = 3, driven on", "delta = 0.05 (far below yield)",
    "continuum rho -> 0", "rho -> 1", "D -> 0", "large D", "D < 0", "q(rho) at rho = 0 and 1",
    "q(rho) outside [0, 1]", "G(nu) at nu -> 0", "G(nu) near nu_c (nu_c - 0.001)",
    "G(nu) near nu_c (nu_c - 1e-06)", "G(nu) at nu_c", "G(nu) beyond nu_c", "G_CS beyond nu = 1",
]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The knob's CSV, its column description and its figure (tiny scale)."""
    root = tmp_path_factory.mktemp("extremes")
    csv = root / "extremes.csv"
    run_knob("extremes", PARAMS, str(csv), str(root / "extremes.png"))
    return csv, root / "extremes.json", root / "extremes.png"


@pytest.fixture(scope="module")
def table(written):
    return pd.read_csv(written[0])


def rows(table, case):
    sub = table[table["case"] == case]
    assert len(sub), case
    return sub


def value(table, case, observable):
    sub = rows(table, case)
    sub = sub[sub["observable"] == observable]
    assert len(sub) == 1, (case, observable)
    return sub.iloc[0]


def outcome(table, case):
    out = set(rows(table, case)["outcome"])
    assert len(out) == 1, (case, out)
    return out.pop()


def test_every_case_is_in_the_table_with_an_outcome(table):
    assert list(dict.fromkeys(table["case"])) == CASES
    assert list(table.columns[:len(PARAM_COLUMNS)]) == list(PARAM_COLUMNS)
    assert (table["setting"] == table["case"]).all()
    assert table["outcome"].str.match(r"^(works$|refused: .+|blow-up: .+)").all()
    assert table["tried"].str.len().gt(10).all()
    # a refused case has no number, a working one has
    works = table["outcome"] == "works"
    assert table.loc[~works, "value"].isna().all()
    assert table.loc[works, "value"].notna().all()


def test_sidecar_and_figure(written):
    _, side, png = written
    meta = json.loads(side.read_text())
    assert meta["knob"] == "extremes" and meta["preset"] == "tiny"
    assert [c["name"] for c in meta["columns"]][:len(PARAM_COLUMNS)] == list(PARAM_COLUMNS)
    assert png.stat().st_size > 10000


def test_time_step_at_the_limit_runs_and_past_it_is_refused(table):
    assert outcome(table, "dt = t_c/10") == "works"
    assert "t_c/20" in rows(table, "dt = t_c/10")["warnings"].iloc[0]  # the engine says so
    assert 0 < value(table, "dt = t_c/10", "nu")["value"] < 0.9
    assert re_match(r"refused: scene engine\.dt = .* too large: the shortest collision time is t_c = .*"
                    r"allowed dt <= t_c/10", outcome(table, "dt = 1.2 t_c/10"))


def test_stability_limit_is_the_engines():
    import warnings

    from grainflow.dem import EngineSettings, Material, Simulation, make_state

    mat = Material()
    dt = max_stable_dt(mat, 0.2)
    two = make_state([4.0, 6.0], [5.0, 5.0], [0.45, 0.45], 20.0)  # the lightest pair of D = 0.2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        Simulation(two, mat, EngineSettings(dt=dt))
    with pytest.raises(ValueError, match=r"dt = .* too large"):
        Simulation(two, mat, EngineSettings(dt=1.01 * dt))


def test_restitution_extremes(table):
    e1 = value(table, "e = 1", "collision_e")
    assert e1["reference"] == 1.0 and abs(e1["value"] - 1.0) < 5e-3
    t1 = value(table, "e = 1", "collision_t_c")
    assert abs(t1["value"] / t1["reference"] - 1) < 0.01
    weak = value(table, "e = 0.05 (strong damping)", "collision_e")
    # the clamped law of e = 0.05 bounces back at ~0.21; resolved to a few % at t_c/69
    assert 0.15 < weak["reference"] < 0.3 and abs(weak["value"] / weak["reference"] - 1) < 0.05
    assert outcome(table, "e = 1") == outcome(table, "e = 0.05 (strong damping)") == "works"
    assert re_match(r"refused: gamma_n = .* is overdamped .*allowed gamma_n < 632.4",
                    outcome(table, "overdamped gamma_n"))
    assert re_match(r"refused: e = 0.0 out of range: allowed 0 < e <= 1", outcome(table, "e = 0"))


def test_friction_extremes(table):
    ft = value(table, "mu = 0", "max_abs_F_t")
    assert ft["value"] == 0.0 and ft["reference"] == 0.0
    # no contact can stick without friction: the order parameter is 0, all stress fluid
    assert value(table, "mu = 0", "rho")["value"] == 0.0
    assert value(table, "mu = 0", "sliding_fraction")["value"] == 1.0
    assert value(table, "mu = 100", "sliding_fraction")["value"] < 0.05
    assert value(table, "mu = 100", "max_abs_F_t")["value"] > 0
    assert outcome(table, "mu = 100") == "works"


def test_pressures_from_1_to_1000_work_with_overlaps_below_the_limit(table):
    means = []
    for P in (1, 10, 100, 1000):
        case = f"P = {P}"
        assert outcome(table, case) == "works", case
        mean = value(table, case, "mean_overlap")
        assert mean["reference"] == pytest.approx(P / 2e5)
        assert mean["value"] < MAX_MEAN_OVERLAP
        assert value(table, case, "max_overlap")["value"] < PARAMS["engine"]["max_overlap"]
        means.append(mean["value"])
    assert means == sorted(means)
    # at P = 1000 the contacts carry ~P d each: the estimate P/k_n holds to 30 %
    top = value(table, "P = 1000", "mean_overlap")
    assert abs(top["value"] / top["reference"] - 1) < 0.3
    assert re_match(r"refused: scene geometry.P = 8000 with k_n = 200000: the expected mean "
                    r"overlap P/k_n = 0.04 d exceeds .*allowed P <= 4000 .*raise k_n",
                    outcome(table, "P above the soft-contact limit"))


def test_layer_far_above_yield_is_dilute_and_driven_on_stops(table):
    case = "delta = 3 (far above yield)"
    assert outcome(table, case) == "works"
    assert value(table, case, "nu")["value"] < 0.7          # jammed: ~0.81
    assert value(table, case, "rho")["value"] < 0.1
    assert value(table, case, "gamma_dot")["value"] > 2 * value(table, case, "gamma_dot")["reference"]
    # no steady state at delta = 3: the plates speed up until a collision overlaps too much
    assert re_match(r"blow-up: step \d+ .*overlap by more than max_overlap",
                    outcome(table, "delta = 3, driven on"))


def test_layer_far_below_yield_is_jammed(table):
    case = "delta = 0.05 (far below yield)"
    assert outcome(table, case) == "works"
    assert set(rows(table, case)["state"]) == {"jammed"}
    assert abs(value(table, case, "gamma_dot")["value"]) < 0.01
    assert value(table, case, "rho")["value"] > 0.9
    assert value(table, case, "T")["value"] < 0.01 * value(table, case, "T")["reference"]


def test_continuum_limits_stay_finite_and_bounded(table):
    for case in ("continuum rho -> 0", "rho -> 1", "D -> 0", "large D"):
        assert outcome(table, case) == "works"
        lo, hi = value(table, case, "rho_min")["value"], value(table, case, "rho_max")["value"]
        assert -1e-6 <= lo <= hi <= 1 + 1e-6, case
        assert value(table, case, "residual")["value"] < 1e-8
        assert math.isfinite(value(table, case, "u_top")["value"])
    assert value(table, "continuum rho -> 0", "rho_min")["value"] < 1e-6
    assert value(table, "rho -> 1", "rho_min")["value"] == 1.0
    assert value(table, "rho -> 1", "u_top")["value"] == 0.0
    # D -> 0: the top sits on the local fluid branch, with a front of one cell
    small = value(table, "D -> 0", "rho_min")
    assert small["value"] == pytest.approx(small["reference"], rel=1e-3)
    assert value(table, "D -> 0", "largest_jump")["value"] > 0.3
    assert value(table, "large D", "largest_jump")["value"] < 1e-6
    assert re_match(r"refused: D = -1.0 out of range: the diffusion coefficient must be finite "
                    r"and >= 0", outcome(table, "D < 0"))


def test_constitutive_and_correlation_edges(table):
    q = rows(table, "q(rho) at rho = 0 and 1")
    assert (q["value"] == q["reference"]).all() and len(q) == 6
    assert re_match(r"refused: rho = 1.01 out of range: .*\[0, 1\]", outcome(table, "q(rho) outside [0, 1]"))
    assert value(table, "G(nu) at nu -> 0", "G_L/nu")["value"] == pytest.approx(1.0, abs=1e-6)
    for gap in ("0.001", "1e-06"):
        g = value(table, f"G(nu) near nu_c (nu_c - {gap})", "G_L")
        assert math.isfinite(g["value"]) and g["value"] == pytest.approx(g["reference"], rel=1e-4)
    assert value(table, "G(nu) at nu_c", "G_L")["value"] == math.inf
    assert re_match(r"refused: G_L: 1 value\(s\) of nu beyond nu_c = 0.82", outcome(table, "G(nu) beyond nu_c"))
    assert re_match(r"refused: nu = 1.05 out of range for G_CS: must be <= 1",
                    outcome(table, "G_CS beyond nu = 1"))


@pytest.mark.parametrize("preset", ["tiny", "smoke", "quick", "paper"])
def test_scales_cover_the_asked_pressures(preset):
    sc = scale(preset, "extremes")
    assert {1.0, 10.0, 100.0, 1000.0} <= set(sc["pressures"])
    assert max(sc["pressures"]) <= MAX_MEAN_OVERLAP * 2e5   # every one of them must run
    assert sc["delta_far_above"] >= 3 and sc["delta_far_below"] <= 0.05


def test_soft_contact_pressure_check():
    for P in (1, 10, 100, 1000, 4000):
        check_soft_contact_pressure(P, 2e5, "thin.pressures: P")
    with pytest.raises(ValueError, match=r"thin.pressures: P = 4001 with k_n = 200000: the expected "
                                         r"mean overlap P/k_n = 0.02 d exceeds the soft-contact "
                                         r"limit 0.02 d.*allowed P <= 4000 .*lower P or raise k_n to "
                                         r"at least 200050"):
        check_soft_contact_pressure(4001, 2e5, "thin.pressures: P")
    # a stiffer material takes a higher pressure
    check_soft_contact_pressure(8000, 4e5, "x")


def test_recommendation_reads_and_ignores_the_extremes_table(written, tmp_path):
    from grainflow.study.recommend import recommend_files

    csv = written[0]
    rec = recommend_files([str(csv)], str(tmp_path / "rec.json"), {"preset": "tiny"})
    assert rec["knobs_measured"] == ["extremes"] and "extremes" in rec["not_recommending"]
    for per in rec["per_preset"].values():
        assert "extremes" not in per
        assert all(v["recommended"] is None for v in per.values())


def test_report_shows_the_table_with_its_caption(written, table):
    from grainflow.report.html import study_section

    csv, _, png = written
    html = study_section([str(csv), str(png)])
    assert "What was tried at the extremes and what happened" in html
    assert "<th>tried</th>" in html and "<th>cpu_s</th>" not in html
    # each case's description is printed once per table, on its first row: in the summary
    # and in the folded full table
    assert html.count("blow-up: step") == 2
    assert "<details" in html and html.count("<tr>") >= len(table) + 1
    assert "overlap per diameter against P" in html and "cost against error" not in html


def re_match(pattern, text):
    import re

    assert re.search(pattern, text), f"{pattern!r} not in {text!r}"
    return True
