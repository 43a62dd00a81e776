"""Claims as data, the four verdicts, and not-run for every claim without a judged number."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from grainflow import paper
from grainflow.plots import FIGURES
from grainflow.report.claims import (COLUMNS, KINDS, STATUS_OF, VERDICTS, Claim, build_claims, evaluate, judge,
                                     threshold_context, verdict, write_claims_csv)
from grainflow.report.derived import Metric

TABLE1 = paper.table1_sigma_yx(Path(__file__).resolve().parents[2] / "config" / "table1.tsv")


def test_claim_ids_are_unique_and_well_formed():
    claims = build_claims()
    ids = [c.id for c in claims]
    assert len(ids) == len(set(ids))
    for c in claims:
        assert c.section in ("thin", "deep") and c.id.startswith(c.section + ".")
        assert c.kind in KINDS
        assert c.figure in FIGURES
        assert (c.paper is None) == (c.kind == "qualitative") == (c.source is None)
    assert {f"deep.sigma_yx_{r}" for r in TABLE1} <= set(ids)


def test_paper_numbers_come_from_the_paper_module_and_table1():
    claims = {c.id: c for c in build_claims(table1={"P10V5": 7.5})}
    assert claims["thin.sigma_1_P40"].paper == paper.SIGMA_1
    assert claims["thin.A"].paper == paper.A
    assert claims["deep.D_P50V50"].paper == paper.D_FIT["P50V50"]
    # Table 1 values are the table's, whatever it holds
    assert claims["deep.sigma_yx_P10V5"].paper == 7.5 and "deep.sigma_yx_P10V50" not in claims
    assert {f"deep.sigma_yx_{r}": v for r, v in TABLE1.items()} == {
        c.id: c.paper for c in build_claims() if c.id.startswith("deep.sigma_yx_")}


def test_pressure_claims_follow_the_configured_pressures():
    ids = [c.id for c in build_claims(pressures=[20, 25, 40], relax_pressure=25)]
    assert [i for i in ids if i.startswith("thin.mu_f_P")] == ["thin.mu_f_P20", "thin.mu_f_P25", "thin.mu_f_P40"]
    relax = next(c for c in build_claims(pressures=[20, 25, 40], relax_pressure=25)
                 if c.id == "thin.relaxation_ratio")
    assert "P = 25" in relax.quantity
    fits = {"viscosity": {"constants": {"mu_f_P25": {"value": 11.5, "stderr": 0.2}}}}
    rows = {r["id"]: r for r in evaluate(fits, {}, {}, claims=build_claims([20, 25, 40]))}
    assert rows["thin.mu_f_P25"]["verdict"] == "agree" and rows["thin.mu_f_P20"]["verdict"] == "not-run"
    # the thresholds are stated at P = 40 only: without that pressure they say why they are not run
    rows = {r["id"]: r for r in evaluate({}, {}, {}, claims=build_claims([20, 30]))}
    assert "not in thin.pressures = 20, 30" in rows["thin.sigma_1_P40"]["why"]
    assert [c.id for c in build_claims([22.5]) if c.id.startswith("thin.mu_f")] == ["thin.mu_f_P22.5"]


@pytest.mark.parametrize("kind, ours, unc, ref, tol, expect, why", [
    ("equal", 12.0, 0.1, 12.6, 1.0, "agree", "<= tol 1 + 2 se 0.2"),
    ("equal", 11.0, 0.1, 12.6, 1.0, "disagree", "> tol 1 + 2 se 0.2"),    # 1.6 > 1.0 + 0.2
    ("equal", 11.0, 0.35, 12.6, 1.0, "agree", ""),                       # 1.6 <= 1.0 + 0.7
    ("equal", 12.0, 0.6, 12.6, 1.0, "inconclusive", "2 se = 1.2 > tol 1: needs ~2x the averaging"),
    ("equal", 12.0, 1.55, 12.6, 1.0, "inconclusive", "2 se = 3.1 > tol 1: needs ~10x the averaging"),
    ("equal", 5.0, 1.55, 12.6, 1.0, "disagree", ""),                     # too far even with 2 se > tol
    ("equal", 11.0, None, 12.6, 1.0, "disagree", "no uncertainty estimate"),  # no se counts as 0
    ("equal", 12.6, float("inf"), 12.6, 1.0, "inconclusive", "undetermined"),  # a fit at its bound
    ("equal", float("nan"), 0.1, 12.6, 1.0, "not-run", "no value"),
    ("equal", None, None, 12.6, 1.0, "not-run", "no value"),
    ("at_least", 1.5, None, 1.0, 0.0, "agree", ">= 1 by 0.5"),
    ("at_least", 1.3, 0.1, 1.0, 0.0, "agree", ""),
    ("at_least", 0.5, 0.1, 1.0, 0.0, "disagree", "misses >= 1 by 0.5"),
    ("at_least", 1.1, 0.1, 1.0, 0.0, "inconclusive", "needs ~4x the averaging"),  # above, not by 2 se
    ("at_least", 0.9, 0.1, 1.0, 0.0, "inconclusive", "within 2 se 0.2"),          # below, not by 2 se
    ("at_least", 1.0, 0.1, 1.0, 0.0, "inconclusive", "sits on the bound"),
    ("at_most", 0.5, None, 1.0, 0.0, "agree", "<= 1"),
    ("at_most", 1.5, 0.1, 1.0, 0.0, "disagree", "misses <= 1"),
    ("at_most", 0.95, 0.1, 1.0, 0.0, "inconclusive", ""),
    ("qualitative", 1.0, 0.0, None, 0.0, "not-run", "qualitative"),
])
def test_verdict_rule(kind, ours, unc, ref, tol, expect, why):
    got, text = judge(kind, ours, unc, ref, tol)
    assert (got, verdict(kind, ours, unc, ref, tol)) == (expect, expect)
    assert why in text and text


def test_bad_kinds_and_tolerances_are_errors():
    with pytest.raises(ValueError, match="kind"):
        verdict("roughly", 1.0, 0.0, 1.0, 0.1)
    with pytest.raises(ValueError, match="kind = 'roughly'"):
        Claim("x.y", "thin", "q", 1.0, 0.1, ("derived", "m"), kind="roughly")
    with pytest.raises(ValueError, match="tolerance = 0"):
        Claim("x.y", "thin", "q", 1.0, 0.0, ("derived", "m"))
    with pytest.raises(ValueError, match="only a qualitative claim"):
        Claim("x.y", "thin", "q", None, 0.1, ("derived", "m"))


def test_no_data_means_not_run_never_agree():
    rows = evaluate({}, {}, {})
    assert len(rows) == len(build_claims())
    assert {r["verdict"] for r in rows} == {"not-run"} and {r["status"] for r in rows} == {"not-run"}
    assert all(r["reproduced"] == "" and r["why"] for r in rows)


def test_runs_outside_the_preset_say_so():
    rows = {r["id"]: r for r in evaluate({}, {}, {}, claims=build_claims(runs=["P10V5", "P50V5"]))}
    assert rows["deep.sigma_yx_P20F10"]["why"] == "run P20F10 is not in this preset's deep runs"
    assert rows["deep.D_P50V50"]["verdict"] == "not-run" and "P50V50" in rows["deep.D_P50V50"]["why"]
    assert rows["deep.sigma_yx_P10V5"]["why"] == "no value in this preset's files"


def test_not_steady_inputs_are_never_judged(tree):
    import xarray as xr

    fits = {"deep_stress": {"constants": {"sigma_yx_P10V5": {"value": 5.0, "stderr": 0.1, "steady": False}}},
            "viscosity": {"steady": False, "constants": {"mu_f_deep": {"value": 12.0, "stderr": 0.1}}},
            "gnu": {"constants": {"rms_log_luding_deep": {"value": 0.01, "stderr": 0.01, "steady": True}}}}
    with xr.open_dataset(tree["continuum"][0]) as ds:
        cont = ds.load()
    cont.attrs["steady"] = 0  # netCDF has no booleans
    derived = {"deep_nu_bulk": Metric(0.81, 0.01, "", "reduced run(s) P10V5")}
    rows = {r["id"]: r for r in evaluate(fits, {cont.attrs["run"]: cont}, derived)}
    for cid in ("deep.sigma_yx_P10V5", "deep.mu_f", f"deep.D_{cont.attrs['run']}", "deep.nu_bulk"):
        assert rows[cid]["verdict"] == "not-run" and rows[cid]["why"].startswith("not steady:"), cid
        assert rows[cid]["reproduced"] != ""  # the number is shown, with its reason, never silently judged
    assert "P10V5" in rows["deep.nu_bulk"]["why"]
    assert rows["deep.gnu_luding"]["verdict"] == "agree"
    fits["deep_stress"]["constants"]["sigma_yx_P20F10"] = {"value": 7.4, "stderr": 0.1, "steady": False,
                                                           "note": "it ran away"}
    rows = {r["id"]: r for r in evaluate(fits, {}, {})}
    assert rows["deep.sigma_yx_P20F10"]["verdict"] == "not-run" and "(it ran away)" in rows["deep.sigma_yx_P20F10"]["why"]


def test_pooled_deep_fits_name_the_runs_they_left_out():
    fits = {"gnu": {"deep_not_steady": ["P10V5", "P20F10"],
                    "constants": {"rms_log_luding_deep": {"value": 0.2, "stderr": 0.01},
                                  "rms_log_cs_thin": {"value": 0.05, "stderr": 0.01}}},
            "viscosity": {"deep_not_steady": ["P10V5"], "constants": {}}}
    rows = {r["id"]: r for r in evaluate(fits, {}, {})}
    luding = rows["deep.gnu_luding"]
    assert luding["verdict"] == "agree" and luding["why"].endswith(
        "over the steady runs only (P10V5, P20F10 left out: not steady)")
    assert "steady runs" not in rows["thin.gnu_cs"]["why"]  # a thin claim of the same fit
    assert rows["deep.full_viscosity_diverges"]["verdict"] == "not-run"
    assert "no steady run gives it (P10V5 not steady)" in rows["deep.full_viscosity_diverges"]["why"]


def test_a_replica_error_is_named_in_the_why():
    fits = {"order_parameter": {"constants": {"rho_star": {
        "value": 0.62, "stderr": 0.2, "bootstrap_stderr": 0.004, "replica_stderr": 0.01, "replicas": 3,
        "replica_values": [0.6, 0.62, 0.64]}}}}
    row = {r["id"]: r for r in evaluate(fits, {}, {})}["thin.rho_star"]
    assert row["uncertainty"] == pytest.approx(0.01) and row["verdict"] == "agree"
    assert "spread over 3 independent ramps fitted alone (0.6, 0.62, 0.64" in row["why"]


def test_values_come_from_fits_continuum_and_derived(tree):
    import xarray as xr

    from grainflow.plots.data import load_fit

    fits = dict(load_fit(p) for p in tree["fits"])
    cont = {}
    for p in tree["continuum"]:
        with xr.open_dataset(p) as ds:
            cont[ds.attrs["run"]] = ds.load()
    rows = {r["id"]: r for r in evaluate(fits, cont, {"relaxation_ratio": (0.5, None)})}
    assert rows["thin.rho_star"]["reproduced"] == pytest.approx(0.61)
    assert rows["thin.rho_star"]["uncertainty"] == pytest.approx(0.022)  # larger of stderr, bootstrap
    assert rows["thin.rho_star"]["verdict"] == "agree" and rows["thin.rho_star"]["status"] == "pass"
    assert rows["deep.D_P50V50"]["reproduced"] == pytest.approx(12.0)
    cont["P10V5"].attrs["D_fit_at_bound"] = 1
    again = {r["id"]: r for r in evaluate(fits, cont, {})}
    assert again["deep.D_P10V5"]["verdict"] == "inconclusive" and "undetermined" in again["deep.D_P10V5"]["why"]
    assert rows["thin.relaxation_ratio"]["verdict"] == "disagree"  # jamming slower than flowing: misses the bound
    assert rows["deep.sigma_yx_P50V5L"]["verdict"] == "not-run"  # run not in the synthetic preset
    assert rows["deep.top_layer_P10V50"]["verdict"] == "not-run"
    assert {r["status"] for r in rows.values()} <= set(STATUS_OF.values())
    assert {r["verdict"] for r in rows.values()} <= set(VERDICTS)


def test_csv_has_the_designed_columns(tmp_path):
    rows = evaluate({}, {}, {"deep_nu_bulk": (0.81, 0.01)})
    path = write_claims_csv(rows, tmp_path / "claims.csv")
    with open(path, newline="") as fh:
        read = list(csv.DictReader(fh))
    assert tuple(read[0]) == COLUMNS
    assert {"verdict", "why", "status"} <= set(COLUMNS)
    nu = next(r for r in read if r["id"] == "deep.nu_bulk")
    assert nu["verdict"] == "agree" and nu["status"] == "pass" and float(nu["reproduced"]) == pytest.approx(0.81)
    assert "<= tol 0.03 + 2 se 0.02" in nu["why"]
    assert not list(tmp_path.glob("*.part"))


def _protocol_files(tmp_path, sigma_1=(13.0, 15.0, 15.0), source="thin_base (the claims' run)"):
    from grainflow.study.common import Table

    base = {"n_grains": 500, "Lx": 50.0, "Ly": 10.0, "P": 40.0, "prep_time": 20.0, "delta_start": 0.1,
            "delta_max": 0.5, "delta_min": 0.1, "delta_step": 0.025, "settle_time": 3.0,
            "sample_time": 6.0, "sample_interval": 0.1}
    t = Table("protocol", {"variant": "", "seed": "", "delta_step": "", "settle_time": "", "preparation": ""})
    for k, v in enumerate(sigma_1):
        t.add(setting=f"s{k}", observable="sigma_1", units="m g / d", value=v, stderr=0.5, reference=14.0,
              variant="base" if k == 0 else "seed", seed=k, delta_step=0.025, settle_time=3.0,
              preparation="compacted")
    # a variant that is not a seed of the base protocol must not enter the spread
    t.add(setting="step", observable="sigma_1", units="m g / d", value=30.0, stderr=0.5, reference=14.0,
          variant="step", seed=0, delta_step=0.05, settle_time=3.0, preparation="compacted")
    t.notes.update(base=base, base_source=source, claims_protocol=source.startswith("thin_base"))
    path = tmp_path / "protocol.csv"
    t.write(str(path), {"preset": "tiny"})
    return path


def test_thresholds_carry_their_protocol_and_seed_spread(tmp_path):
    ctx = threshold_context(_protocol_files(tmp_path))
    c = ctx["thin.sigma_1_P40"]
    assert c["seeds"] == 3 and c["seed_sd"] == pytest.approx(np.std([13, 15, 15], ddof=1))
    assert "steps of 0.025" in c["protocol"] and "L_x = 50" in c["protocol"]
    assert "study's own scale" not in c["protocol"]
    fits = {"thresholds": {"constants": {"sigma_1_P40": {"value": 12.6, "stderr": 0.25}}}}
    plain = {r["id"]: r for r in evaluate(fits, {}, {})}
    with_ctx = {r["id"]: r for r in evaluate(fits, {}, {}, context=ctx)}
    assert plain["thin.sigma_1_P40"]["verdict"] == "agree" and plain["thin.sigma_1_P40"]["protocol"] == ""
    row = with_ctx["thin.sigma_1_P40"]
    # the claim is the mean over the seeds of its own protocol, with sd / sqrt(n)
    assert c["claims_protocol"] and row["reproduced"] == pytest.approx(np.mean([13, 15, 15]))
    assert row["uncertainty"] == pytest.approx(c["seed_sd"] / math.sqrt(3))
    assert row["verdict"] == "inconclusive" and "needs ~2x the averaging" in row["why"]
    assert "over 3 seeds" in row["seed_spread"] and row["protocol"] == c["protocol"]
    # the reason names the ensemble, the figures' own ramp and what the variants gave
    assert "the mean over 3 seeds of the claims' ramp protocol" in row["why"]
    assert "the ramp in the figures gave 12.6 +- 0.25" in row["why"]
    assert c["variants"] == {"step": 30.0} and "step: 30" in row["why"]
    # five seeds agreeing closely settle it: the seed mean is judged like any number
    many = threshold_context(_protocol_files(tmp_path / "many", sigma_1=(12.5, 12.7, 12.6, 12.4, 12.8)))
    settled = {r["id"]: r for r in evaluate(fits, {}, {}, context=many)}["thin.sigma_1_P40"]
    assert settled["verdict"] == "agree" and settled["reproduced"] == pytest.approx(12.6)
    assert threshold_context(tmp_path / "absent.csv") == {}
    other = tmp_path / "other"
    other.mkdir()
    study_scale = threshold_context(_protocol_files(other, source="study scale"))
    assert "study's own scale" in study_scale["thin.sigma_1_P40"]["protocol"]
    # seeds of another protocol are no sample of the claim's: one realisation keeps its
    # value and gets their spread in quadrature
    row = {r["id"]: r for r in evaluate(fits, {}, {}, context=study_scale)}["thin.sigma_1_P40"]
    assert row["reproduced"] == 12.6 and row["uncertainty"] == pytest.approx(math.hypot(0.25, c["seed_sd"]))
    assert row["verdict"] == "inconclusive" and "needs ~6x the averaging" in row["why"]
    assert "mean over 3 seeds 14.33 +- 0.67 is +1.73 from the paper (2.6 se)" in row["why"]
