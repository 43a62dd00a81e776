"""Reference results: job costs from Snakemake's records, the folder written whole, read back,
marked stale by hashes, and the cost-to-conclusive view."""

import base64
import json
import math

import pytest

from grainflow.cli import main
from grainflow.report import conclusive, reference
from grainflow.report.claims import COLUMNS, write_claims_csv


def _record(folder, output, rule, start, end, incomplete=False, job=None, shellcmd=None):
    name = base64.b64encode(output.encode()).decode()
    (folder / name).write_text(json.dumps({"rule": rule, "starttime": start, "endtime": end,
                                           "incomplete": incomplete, "job_hash": job or hash(output),
                                           "shellcmd": shellcmd}))


@pytest.fixture
def metadata(tmp_path):
    meta = tmp_path / "metadata"
    meta.mkdir()
    _record(meta, "results/paper/sim/deep/P10V5.nc", "simulate_deep", 1000.0, 4600.0)
    _record(meta, "results/paper/report/report.html", "render_report", 9000.0, 9036.0, job=7)
    _record(meta, "results/paper/report/claims.csv", "render_report", 9000.1, 9030.0, job=7)  # same job
    _record(meta, "results/paper/sim/deep/P50V5.nc", "simulate_deep", 1000.5, 8200.5)
    _record(meta, "results/paper/sim/deep/P50V50.nc", "simulate_deep", 5000.0, 5500.0, incomplete=True)
    _record(meta, "results/quick/sim/deep/P10V5.nc", "simulate_deep", 0.0, 100.0)  # another preset
    # the reference job's own record is the previous reference's, maybe of an earlier run
    _record(meta, "results/paper/report/reference_summary.json", "reference", 10.0, 12.0)
    (meta / "not-base64!").write_text("{}")
    return meta


def test_jobs_and_cost_come_from_snakemakes_records(metadata):
    jobs = reference.snakemake_jobs(metadata, "results/paper")
    assert [j.rule for j in jobs] == ["simulate_deep", "simulate_deep", "render_report"]
    report = [j for j in jobs if j.rule == "render_report"][0]
    assert len(report.outputs) == 2  # two outputs, one job
    cost = reference.cost_summary(jobs)
    assert cost["jobs"] == 3
    assert cost["core_hours"] == pytest.approx((3600 + 7200 + 36) / 3600)
    assert cost["by_rule"]["simulate_deep"] == {"jobs": 2, "core_hours": pytest.approx(3.0)}
    assert cost["span_hours"] == pytest.approx(8036 / 3600)
    assert cost["busy_hours"] == pytest.approx((7200.5 + 36) / 3600)  # 1000-8200.5, then 9000-9036
    assert cost["simulation_span_hours"] == pytest.approx(7200.5 / 3600)
    assert reference.cost_summary(reference.snakemake_jobs(metadata / "absent", "results/paper"))["jobs"] == 0


def test_a_job_counts_the_cores_its_command_gave_it(metadata):
    """A job run with --workers 2 (or --threads 2) holds two cores for its wall time; a job
    whose command names no cores (a fit, a figure, the report: rules of one thread) one."""
    _record(metadata, "results/paper/study/protocol.csv", "study_knob", 9100.0, 10900.0,
            shellcmd="grainflow study protocol --params '{}' --workers 2 --out results/paper/study/protocol.csv")
    _record(metadata, "results/paper/sim/thin/P40_prep.npz", "simulate_thin_prep", 100.0, 460.0,
            shellcmd="grainflow simulate thin-prep --scene '{}' --threads 1 --out results/paper/sim/thin/P40_prep.npz")
    jobs = {j.rule: j for j in reference.snakemake_jobs(metadata, "results/paper")}
    assert (jobs["study_knob"].cores, jobs["simulate_thin_prep"].cores, jobs["render_report"].cores) == (2, 1, 1)
    cost = reference.cost_summary(list(jobs.values()))
    assert cost["by_rule"]["study_knob"]["core_hours"] == pytest.approx(2 * 1800 / 3600)
    assert cost["by_rule"]["simulate_thin_prep"]["core_hours"] == pytest.approx(360 / 3600)
    assert reference.cost_summary([jobs["render_report"]])["core_hours"] == pytest.approx(36 / 3600)


def _rows():
    return [{"id": "thin.sigma_1_P40", "section": "thin", "quantity": "q", "paper": 12.6, "reproduced": 14.0,
             "uncertainty": 0.4, "tolerance": "1", "verdict": "disagree", "why": "far", "status": "fail",
             "protocol": "", "seed_spread": "", "kind": "equal", "figure": "hysteresis"},
            {"id": "deep.nu_bulk", "section": "deep", "quantity": "q", "paper": 0.8, "reproduced": 0.83,
             "uncertainty": 0.01, "tolerance": ">= 0.8", "verdict": "agree", "why": "ok", "status": "pass",
             "protocol": "", "seed_spread": "", "kind": "at_least", "figure": "deep_profiles"}]


def _make(tmp_path, name="paper", cost_hours=1.5, code=None):
    claims = tmp_path / f"{name}_claims.csv"
    write_claims_csv(_rows(), claims)
    fit = tmp_path / "thin_thresholds.json"
    fit.write_text("{}")
    png = tmp_path / "hysteresis.png"
    png.write_bytes(b"\x89PNG fake")
    rows = reference.read_claims(claims)
    cost = {**reference.cost_summary([]), "core_hours": cost_hours}
    summary = reference.make_summary(name, rows, cost, "abc123", code or {"simulate": "h1", "report": "h2"}, "cfg")
    out = reference.write_reference(tmp_path / "reference" / name, claims, [fit], [png], summary)
    return out, claims, fit, png


def test_reference_folder_is_written_whole_and_read_back(tmp_path):
    out, claims, fit, png = _make(tmp_path)
    assert sorted(p.name for p in out.iterdir()) == ["claims.csv", "figures", "fits", "summary.json", "summary.md"]
    assert (out / "fits" / "thin_thresholds.json").exists() and (out / "figures" / "hysteresis.png").exists()
    ref = reference.load_reference(out)
    assert ref.name == "paper" and set(ref.rows) == {"thin.sigma_1_P40", "deep.nu_bulk"}
    assert ref.summary["counts"] == {"agree": 1, "disagree": 1, "inconclusive": 0, "not-run": 0}
    assert "1 agree, 1 disagree" in (out / "summary.md").read_text()
    assert list(reference.read_claims(out / "claims.csv")[0]) == list(COLUMNS)
    # a failed rewrite (a fit file that is not there) leaves the old folder as it was
    before = (out / "summary.json").read_text()
    with pytest.raises(OSError):
        reference.write_reference(out, claims, [tmp_path / "missing.json"], [png], {"preset": "paper"})
    assert (out / "summary.json").read_text() == before
    assert not out.with_name("paper.tmp").exists()
    assert reference.load_reference(tmp_path / "nothing") is None
    (tmp_path / "half").mkdir()
    (tmp_path / "half" / "claims.csv").write_text("id\n")
    with pytest.raises(ValueError, match="summary.json"):
        reference.load_reference(tmp_path / "half")


def test_a_reference_is_stale_where_code_or_config_changed(tmp_path):
    out, *_ = _make(tmp_path)
    ref = reference.load_reference(out)
    assert ref.stale({"simulate": "h1", "report": "h2"}, "cfg") == []
    assert ref.stale({"simulate": "NEW", "report": "h2"}, "cfg") == ["simulate"]
    assert ref.stale({"simulate": "h1", "report": "h2"}, "other") == ["config"]
    text = conclusive.stale_text(ref, {"simulate": "NEW", "report": "h2"}, {"paper": "cfg"})
    assert text.startswith("stale: simulate changed") and "abc123" in text


def test_settling_ratio_is_two_se_over_what_the_verdict_must_resolve():
    equal, bound = _rows()
    assert reference.settling_ratio(equal) == pytest.approx(0.8)  # 2 x 0.4 / tol 1
    assert reference.settling_ratio(bound) == pytest.approx(0.02 / 0.03)  # 2 x 0.01 / distance to the bound
    assert reference.settling_ratio({**equal, "reproduced": ""}) is None
    assert math.isinf(reference.settling_ratio({**equal, "uncertainty": "inf"}))
    assert reference.family_ratios(_rows()) == {"deep_profiles": pytest.approx(2 / 3), "hysteresis": pytest.approx(0.8)}


def test_cost_to_conclusive_section_sets_every_preset_side_by_side(tmp_path):
    _make(tmp_path, "quick", cost_hours=0.4)
    _make(tmp_path, "paper", cost_hours=3.5)
    refs = reference.load_references(tmp_path / "reference")
    assert list(refs) == ["quick", "paper"]
    html = conclusive.conclusive_section(_rows(), "quick", refs, {"simulate": "h1", "report": "h2"},
                                         {"quick": "cfg", "paper": "cfg"})
    assert "this run (quick)" in html and "0.40 core-h" in html and "3.50 core-h" in html
    assert "data:image/png;base64," in html  # two presets with a cost: the figure is drawn
    assert conclusive.conclusive_section(_rows(), "quick", {}, {}) == ""
    cell = conclusive.reference_cell("thin.sigma_1_P40", refs["paper"], "stale: x")
    assert "disagree" in cell and "(stale)" in cell and "14 ± 0.4" in cell


def test_reference_command_writes_the_folder_and_its_stamp(tmp_path, metadata, capsys):
    claims = tmp_path / "claims.csv"
    write_claims_csv(_rows(), claims)
    stamp = tmp_path / "stamp.json"
    rc = main(["reference", "--preset-name", "paper", "--claims", str(claims), "--metadata", str(metadata),
               "--results", "results/paper", "--config-hash", "cfg", "--out", str(tmp_path / "ref" / "paper"),
               "--stamp", str(stamp)])
    assert rc == 0
    summary = json.loads((tmp_path / "ref" / "paper" / "summary.json").read_text())
    assert summary == json.loads(stamp.read_text())
    assert summary["cost"]["jobs"] == 3 and summary["config_hash"] == "cfg"
    assert {"simulate", "reduce", "fit", "report"} <= set(summary["code"])
    assert "core-hours" in capsys.readouterr().err
