"""The HTML report: one self-contained file, claims first, compact and no wider than the page."""

import json
import re

import pytest

from grainflow.report import build_report
from grainflow.report.html import VERDICTS, claims_table, study_section, write_report_html


def _build(tree, tmp_path, **kw):
    html_path, csv_path = tmp_path / "report.html", tmp_path / "claims.csv"
    rows = build_report(html_path, csv_path, tree["figures"], tree["fits"], tree["continuum"],
                        tree["thin"] + tree["relax"] + tree["deep"], tree["thin_traj"] + tree["deep_traj"],
                        preset_text='{"preset": {"name": "synthetic"}}', **kw)
    return rows, html_path.read_text(), csv_path


def _row(id_, verdict, **kw):
    row = {"id": id_, "section": "thin", "quantity": f"quantity of {id_}", "paper": 12.6,
           "reproduced": 12.345678, "uncertainty": 0.3333333, "tolerance": "1", "status": "pass",
           "protocol": "", "seed_spread": "", "figure": "hysteresis", "verdict": verdict,
           "why": f"because {id_}"}
    row.update(kw)
    return row


def test_report_is_self_contained(tree, tmp_path):
    rows, text, csv_path = _build(tree, tmp_path)
    refs = re.findall(r'(?:src|href)\s*=\s*["\']([^"\']*)', text, flags=re.I)
    assert refs and all(r.startswith("data:") or r.startswith("#") for r in refs), refs
    assert "<link" not in text.lower() and "<script" not in text.lower() and "@import" not in text
    assert text.count("data:image/png;base64,") == len(tree["figures"])
    # claims table before the figures, decisions and provenance after
    order = [text.index(s) for s in ("id='claims'", "id='figures'", "id='decisions'", "id='provenance'")]
    assert order == sorted(order)
    for row in rows:
        assert f'id="claim-{row["id"]}"' in text
    assert "v_t" in text and "gamma_n = 16.7" in text and "F_t = 20 L_x" in text
    assert "configured by e = 0.92" in text  # the synthetic deep trajectories' material attribute
    assert "synthetic" in text  # preset and code hashes in the provenance
    # numbers inserted from the data into the captions: synthetic sigma_1 = 0.315 P, alpha_thin = 2.4
    assert "ours 12.6 ± 0.33" in text and "ours 2.4 ± 0.11" in text
    assert csv_path.exists()


def test_every_link_of_the_contents_has_its_target(tree, tmp_path):
    _, text, _ = _build(tree, tmp_path)
    nav = re.search(r"<nav class='toc'>(.*?)</nav>", text, flags=re.S).group(1)
    targets = re.findall(r'href="#([^"]+)"', nav)
    assert {"claims", "figures", "decisions", "provenance"} <= set(targets)
    assert {f"fig-{p.stem}" for p in tree["figures"]} <= set(targets)
    ids = set(re.findall(r"""id=["']([^"']+)["']""", text))
    assert set(targets) <= ids, set(targets) - ids


def test_every_table_scrolls_inside_the_page(tree, tmp_path):
    rec = tmp_path / "recommendation.json"
    rec.write_text(json.dumps({"per_preset": {"smoke": {"skin": {"recommended": {"skin": 0.3}}}}}))
    _, text, _ = _build(tree, tmp_path, study=[rec])
    assert text.count("<table") == text.count('<div class="tablewrap"><table') + \
        text.count("<div class='tablewrap'><table")
    assert ".tablewrap{max-width:100%;overflow-x:auto" in text and "overflow-wrap" in text
    assert "body{font-family:sans-serif;max-width:" in text


def test_claims_table_is_compact_with_the_why_folded():
    rows = [_row(f"thin.c{k}", v) for k, v in enumerate(VERDICTS)]
    rows[0]["protocol"] = "compacted 20, steps of 0.025"
    text = claims_table(rows, figures=("hysteresis",))
    header = re.findall(r"<th>(.*?)</th>", text)
    assert len(header) == 5 and header[0] == "id" and header[-1] == "verdict"
    for r in rows:
        row = re.search(rf'<tr id="claim-{re.escape(r["id"])}"(.*?)</tr>', text, flags=re.S).group(0)
        assert f">{r['verdict']}</span>" in row  # the badge
        assert re.search(r"<details><summary>quantity of .*?</summary>.*because", row, flags=re.S)
        assert "12.35 ± 0.33" in row  # 4 significant digits, the error to 2
    assert "compacted 20, steps of 0.025" in text and 'href="#fig-hysteresis"' in text
    colours = set(re.findall(r'<tr id="claim-[^"]+" style="background:([^"]+)"', text))
    assert len(colours) == len(VERDICTS)  # one row colour per verdict


@pytest.mark.parametrize("drop, match", [("verdict", "no 'verdict' column"), ("why", "no 'why' column")])
def test_claims_without_a_verdict_column_are_refused(drop, match):
    row = _row("thin.x", "agree")
    del row[drop]
    with pytest.raises(ValueError, match=match):
        claims_table([row])


def test_unknown_verdict_is_refused():
    with pytest.raises(ValueError, match=r"verdict = 'pass' is not one of agree"):
        claims_table([_row("thin.x", "pass")])


def test_missing_figure_is_named(tree, tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere.png"):
        build_report(tmp_path / "r.html", tmp_path / "c.csv", [tmp_path / "nowhere.png"])


def test_write_report_html_from_rows(tree, tmp_path):
    out = tmp_path / "r.html"
    write_report_html(out, [_row("thin.sigma_1_P40", "inconclusive")], tree["figures"][:1])
    text = out.read_text()
    assert ">inconclusive</span>" in text and text.count("data:image/png;base64,") == 1


def test_study_section_summarises_and_attaches_the_csv(tree, tmp_path):
    rec = tmp_path / "recommendation.json"
    rec.write_text(json.dumps({"per_preset": {"smoke": {"skin": {"recommended": {"skin": 0.3}, "candidates": []}}}}))
    table = tmp_path / "timestep.csv"
    table.write_text("setting,observable,value,stderr,rel_error,cpu_s,outcome\n"
                     "verlet tc/20,thin_rho,0.0909684494,0.2019692684,0.0932582410,2.000001,ok\n"
                     "verlet tc/20,collision_e,0.9193925685,0.0001997,0.0006602515928,0.003353409,ok\n"
                     "verlet tc/10,thin_rho,,,,0,refused: dt = 0.0004969 too large\n")
    png = tmp_path / "timestep.png"
    png.write_bytes(tree["figures"][0].read_bytes())
    text = study_section([table, rec, png])
    assert "<td>skin = 0.3</td>" in text
    summary, full = text.split("<details><summary>full table")[0], text.split("<details><summary>full table")[1]
    head = re.findall(r"<th>(.*?)</th>", summary.split("<h3 id='study-timestep'>")[1].replace("<wbr>", ""))
    assert head == ["setting", "thin_rho", "collision_e", "CPU s", "outcome"]
    assert ">0.0933<" in summary and ">0.00066<" in summary  # 3 significant digits
    assert ">refused<" in summary and "0.0932582410" not in summary
    assert ">0.09326<" in full  # the folded full table: 4 significant digits
    assert 'download="timestep.csv" href="data:text/csv;base64,' in text
    assert text.count("data:image/png;base64,") == 1
    assert text.index("data:image/png") < text.index("<h3 id='study-timestep'>") or \
        text.index("<h3 id='study-timestep'>") < text.index("data:image/png") < text.index("full table")


def test_extremes_summary_is_one_row_per_case(tmp_path):
    table = tmp_path / "extremes.csv"
    table.write_text("case,tried,outcome,observable,value\n"
                     "dt,t_c/5,works,rho,0.5\ndt,t_c/5,works,nu,0.8\nmu,100,refused: no,rho,\n")
    text = study_section([table])
    summary = text.split("<details>")[0]
    assert summary.count("<tr>") == 3  # header + two cases
    assert "<td>refused: no</td>" in summary


def test_study_section_sets_the_preset_beside_the_recommendation(tree, tmp_path):
    rec = tmp_path / "recommendation.json"
    rec.write_text(json.dumps({"per_preset": {"smoke": {"skin": {"recommended": {"skin": 0.2}}}}}))
    preset = {"name": "smoke", "engine": {"skin": 0.3}, "basis": {"engine.skin": "skin knob, smoke run"}}
    html_path = tmp_path / "r.html"
    build_report(html_path, tmp_path / "c.csv", tree["figures"][:1], study=[rec],
                 preset_text=json.dumps({"preset": preset, "config": {}}))
    text = html_path.read_text()
    assert "Settings of the preset run here (smoke)" in text
    assert "<td>engine.skin</td><td>0.3</td><td>0.2</td><td>cost only</td><td>skin knob, smoke run</td>" in text
    assert 'href="#study-recommendation"' in text
