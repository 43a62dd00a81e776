"""Claims as data, the verdict rule, and not-run for every claim without a number."""

import csv
import math

import numpy as np
import pytest

from grainflow.plots import FIGURES
from grainflow.plots.paper import SIGMA_YX_TABLE1
from grainflow.report.claims import (CLAIMS, COLUMNS, KINDS, evaluate, threshold_context, verdict,
                                     write_claims_csv)


def test_claim_ids_are_unique_and_well_formed():
    ids = [c.id for c in CLAIMS]
    assert len(ids) == len(set(ids))
    for c in CLAIMS:
        assert c.section in ("thin", "deep") and c.id.startswith(c.section + ".")
        assert c.kind in KINDS
        assert c.figure in FIGURES
        assert (c.paper is None) == (c.kind == "qualitative") == (c.source is None)
    assert {f"deep.sigma_yx_{r}" for r in SIGMA_YX_TABLE1} <= set(ids)


@pytest.mark.parametrize("kind, ours, unc, paper, tol, status", [
    ("equal", 12.0, 0.1, 12.6, 1.0, "pass"),
    ("equal", 11.0, 0.1, 12.6, 1.0, "fail"),       # 1.6 > 1.0 + 0.2
    ("equal", 11.0, 0.35, 12.6, 1.0, "pass"),      # 1.6 <= 1.0 + 0.7
    ("equal", 12.0, 0.6, 12.6, 1.0, "fail"),       # close, but 2 se = 1.2 > tolerance: too uncertain
    ("equal", 11.0, None, 12.6, 1.0, "fail"),      # no uncertainty counts as 0
    ("equal", 12.6, float("inf"), 12.6, 1.0, "fail"),  # undetermined (a fit at its bound)
    ("equal", float("nan"), 0.1, 12.6, 1.0, "not-run"),
    ("equal", None, None, 12.6, 1.0, "not-run"),
    ("at_least", 1.5, None, 1.0, 0.0, "pass"),
    ("at_least", 0.5, 0.1, 1.0, 0.0, "fail"),
    ("at_least", 1.1, 0.1, 1.0, 0.0, "fail"),      # above the bound, but not by 2 se
    ("at_least", 1.3, 0.1, 1.0, 0.0, "pass"),
    ("at_most", 0.5, None, 1.0, 0.0, "pass"),
    ("at_most", 1.5, 0.1, 1.0, 0.0, "fail"),
    ("qualitative", 1.0, 0.0, None, 0.0, "not-run"),
])
def test_verdict_rule(kind, ours, unc, paper, tol, status):
    assert verdict(kind, ours, unc, paper, tol) == status


def test_unknown_kind_is_an_error():
    with pytest.raises(ValueError, match="kind"):
        verdict("roughly", 1.0, 0.0, 1.0, 0.1)


def test_no_data_means_not_run_never_pass():
    rows = evaluate({}, {}, {})
    assert len(rows) == len(CLAIMS)
    assert {r["status"] for r in rows} == {"not-run"}
    assert all(r["reproduced"] == "" for r in rows)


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
    assert rows["thin.rho_star"]["status"] == "pass"
    assert rows["deep.D_P50V50"]["reproduced"] == pytest.approx(12.0)
    cont["P10V5"].attrs["D_fit_at_bound"] = 1
    again = {r["id"]: r for r in evaluate(fits, cont, {})}
    assert again["deep.D_P10V5"]["status"] == "fail" and "too uncertain" in again["deep.D_P10V5"]["reason"]
    assert rows["thin.relaxation_ratio"]["status"] == "fail"  # jamming slower than flowing: fails the bound
    assert rows["deep.sigma_yx_P50V5L"]["status"] == "not-run"  # run not in the synthetic preset
    assert rows["deep.top_layer_P10V50"]["status"] == "not-run"  # qualitative


def test_csv_has_the_designed_columns(tmp_path):
    rows = evaluate({}, {}, {"deep_nu_bulk": (0.81, 0.01)})
    path = write_claims_csv(rows, tmp_path / "claims.csv")
    with open(path, newline="") as fh:
        read = list(csv.DictReader(fh))
    assert tuple(read[0]) == COLUMNS
    nu = next(r for r in read if r["id"] == "deep.nu_bulk")
    assert nu["status"] == "pass" and float(nu["reproduced"]) == pytest.approx(0.81)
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
    t.notes.update(base=base, base_source=source)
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
    assert plain["thin.sigma_1_P40"]["status"] == "pass" and plain["thin.sigma_1_P40"]["protocol"] == ""
    row = with_ctx["thin.sigma_1_P40"]
    assert row["uncertainty"] == pytest.approx(math.hypot(0.25, c["seed_sd"]))
    # one realisation scatters by 1.15 over seeds: too uncertain for a tolerance of 1
    assert row["status"] == "fail" and "too uncertain" in row["reason"]
    assert "over 3 seeds" in row["seed_spread"] and row["protocol"] == c["protocol"]
    # the reason sets the seed mean against the paper and names what the variants gave
    assert "mean over 3 seeds 14.33 +- 0.67 is +1.73 from the paper (2.6 se)" in row["reason"]
    assert c["variants"] == {"step": 30.0} and "step: 30" in row["reason"]
    assert threshold_context(tmp_path / "absent.csv") == {}
    other = tmp_path / "other"
    other.mkdir()
    assert "study's own scale" in threshold_context(
        _protocol_files(other, source="study scale"))["thin.sigma_1_P40"]["protocol"]
