"""The deep sensitivity set in the report: the interface width, the table, the D claims' why."""

import csv
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from grainflow.fit.continuum import interface_width, md_interface_width
from grainflow.plots import synthetic
from grainflow.report import build_report
from grainflow.report.sensitivity import claim_notes, load_lammps_reference, sensitivity_rows

ROOT = Path(__file__).resolve().parents[2]
VARIANTS = [{"run": "P10V5_heavy", "base": "P10V5", "overrides": {"geometry": {"top_plate_mass": 500}},
             "what": "heavy plate"},
            {"run": "P10V5_s2", "base": "P10V5", "overrides": {}, "what": "another seed"}]


def _ramp(y, top=30.0, bottom=10.0):
    """rho falling linearly from 1 at ``bottom`` to 0 at ``top``."""
    return np.clip((top - y) / (top - bottom), 0.0, 1.0)


def test_interface_width_is_the_rise_from_a_quarter_to_three_quarters():
    y = np.arange(0.5, 40.0, 1.0)
    width, se = interface_width(y, _ramp(y), np.full(y.size, 0.01))
    assert width == pytest.approx(10.0)  # 0.75 at y = 15, 0.25 at y = 25
    assert se == pytest.approx(np.hypot(0.01 / 0.05, 0.01 / 0.05))  # rho_se over the slope 1/20
    assert np.isnan(interface_width(y, _ramp(y))[1])
    assert interface_width(y[::-1], _ramp(y)[::-1])[0] == pytest.approx(10.0)  # order does not matter
    assert interface_width(y, 0.5 * _ramp(y)) is None  # never solid
    assert interface_width(y, np.maximum(_ramp(y), 0.4)) is None  # never fluid above the solid


def test_md_width_is_that_of_rho_over_its_plateau():
    y = np.arange(0.5, 40.0, 1.0)
    ds = xr.Dataset({"rho": ("y", 0.9 * _ramp(y)), "nu": ("y", np.full(y.size, 0.8))}, coords={"y": y})
    width, _, rho_inf = md_interface_width(ds)
    assert rho_inf == pytest.approx(0.9) and width == pytest.approx(10.0)


def _write(path, ds):
    path.parent.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(path)
    return str(path)


def _files(tmp_path):
    """Reduced and continuum files of P10V5 and two variants, the heavy one with a wider interface."""
    reduced, continuum = [], []
    for run, stretch, D_status in (("P10V5", 1.0, "determined"), ("P10V5_heavy", 1.5, "at cliff"),
                                   ("P10V5_s2", 1.1, "determined")):
        ds = synthetic.deep_profile("P10V5")
        y = ds["y"].values
        ds["rho"] = ("y", 0.97 - 0.92 / (1 + np.exp(-(y - 90) / (3.0 * stretch))))
        ds.attrs.update(run=run, sigma_yx_best=-5.1 * stretch, sigma_yx_best_se=0.1, sigma_yx_best_source="bed",
                        steady=int(run != "P10V5_s2"))
        reduced.append(_write(tmp_path / f"reduced/deep/{run}.nc", ds))
        c = synthetic.continuum("P10V5")
        c.attrs.update(run=run, D_fit=2.0 * stretch if D_status == "determined" else float("nan"),
                       D_fit_se=0.1, D_fit_sys=0.3, D_fit_status=D_status, D_cliff=30.0, D_shown=25.0)
        continuum.append(_write(tmp_path / f"continuum/{run}.nc", c))
    return reduced, continuum


def test_sensitivity_rows_and_the_claim_notes_come_from_the_files(tmp_path):
    from grainflow.plots.data import load_inputs

    reduced, continuum = _files(tmp_path)
    files = load_inputs(reduced, (), continuum)
    lammps = load_lammps_reference(ROOT / "docs" / "lammps_reference.yaml")
    rows = sensitivity_rows(VARIANTS, files.deep, files.continuum, lammps)
    assert [r["run"] for r in rows] == ["P10V5", "P10V5_heavy", "P10V5_s2"]
    by = {r["run"]: r for r in rows}
    assert by["P10V5_heavy"]["width"] == pytest.approx(1.5 * by["P10V5"]["width"], rel=0.05)
    assert by["P10V5"]["sigma_yx"] == pytest.approx(5.1) and by["P10V5_s2"]["steady"] is False
    assert by["P10V5_heavy"]["D_status"] == "at cliff" and by["P10V5_heavy"]["D_fit"] is None
    assert [x["label"] for x in by["P10V5_heavy"]["lammps"]] == ["LAMMPS P10V5, heavy plate (m = 500, its "
                                                                 "weight the load)"]
    note = claim_notes(rows)["deep.D_P10V5"]
    w = sorted(r["width"] for r in rows)
    assert note.startswith(f"interface width {by['P10V5']['width']:.3g} d (P10V5), {w[0]:.3g}-{w[-1]:.3g} d over "
                           "the sensitivity set (3 of 3 runs)")
    assert "D_fit 2-2.2 where determined (2 of 3)" in note and "LAMMPS 10.2-10.7 d" in note


def test_the_report_renders_the_table_and_the_D_claim_names_the_spread(tmp_path):
    reduced, continuum = _files(tmp_path)
    html_path, csv_path = tmp_path / "report.html", tmp_path / "claims.csv"
    build_report(html_path, csv_path, continuum=[continuum[0]], reduced=[reduced[0]],
                 sensitivity={"variants": VARIANTS, "reduced": reduced, "continuum": continuum,
                              "lammps": ROOT / "docs" / "lammps_reference.yaml"})
    text = html_path.read_text()
    assert "<h2 id='sensitivity'>Deep layer: what the interface width and D depend on</h2>" in text
    assert "<td>P10V5_heavy</td><td>heavy plate</td>" in text and "undetermined (at cliff; cliff at D = 30)" in text
    assert "<b>not steady</b>" in text and "LAMMPS P10V5, light plate" in text and "10.7 &plusmn; 0.2" in text
    with open(csv_path) as fh:
        why = {r["id"]: r["why"] for r in csv.DictReader(fh)}
    assert "over the sensitivity set" in why["deep.D_P10V5"] and "sensitivity" not in why["deep.D_P50V5"]
    plain = tmp_path / "plain.html"
    build_report(plain, tmp_path / "plain.csv", continuum=[continuum[0]], reduced=[reduced[0]])
    assert "id='sensitivity'" not in plain.read_text()


def test_a_bad_lammps_reference_is_refused_in_one_line(tmp_path):
    path = tmp_path / "ref.yaml"
    path.write_text("source: a run\nruns:\n  - {label: x, compares_with: P10V5, width: 3}\n")
    with pytest.raises(ValueError, match=r"ref.yaml runs.0: unknown key width: allowed label, compares_with"):
        load_lammps_reference(path)
    path.write_text("source: a run\nruns:\n  - {label: x, compares_with: P10V5, interface_width: [1, 2, 3]}\n")
    with pytest.raises(ValueError, match=r"runs.0.interface_width = \[1, 2, 3\]: allowed a number or"):
        load_lammps_reference(path)
