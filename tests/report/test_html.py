"""The HTML report is one self-contained file with the claims table first."""

import re

from grainflow.report import build_report


def test_report_is_self_contained(tree, tmp_path):
    html_path, csv_path = tmp_path / "report.html", tmp_path / "claims.csv"
    rows = build_report(html_path, csv_path, tree["figures"], tree["fits"], tree["continuum"],
                        tree["thin"] + tree["relax"] + tree["deep"], tree["thin_traj"] + tree["deep_traj"],
                        preset_text='{"preset": {"name": "synthetic"}}')
    text = html_path.read_text()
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


def test_missing_figure_is_named(tree, tmp_path):
    import pytest

    with pytest.raises(FileNotFoundError, match="nowhere.png"):
        build_report(tmp_path / "r.html", tmp_path / "c.csv", [tmp_path / "nowhere.png"])


def test_study_section_is_embedded(tree, tmp_path):
    import json

    rec = tmp_path / "recommendation.json"
    rec.write_text(json.dumps({"per_preset": {"smoke": {"skin": {"recommended": {"skin": 0.3}, "candidates": []}}}}))
    table = tmp_path / "timestep.csv"
    table.write_text("dt,cpu_s,error\n1e-4,2.0,0.01\n")
    html_path = tmp_path / "r.html"
    build_report(html_path, tmp_path / "c.csv", tree["figures"][:1], study=[table, rec, tree["figures"][0]])
    text = html_path.read_text()
    assert "id='study'" in text and "<td>skin = 0.3</td>" in text and "<td>cpu_s</td>" not in text
    assert "<th>cpu_s</th>" in text and text.count("data:image/png;base64,") == 2


def test_study_section_sets_the_preset_beside_the_recommendation(tree, tmp_path):
    import json

    rec = tmp_path / "recommendation.json"
    rec.write_text(json.dumps({"per_preset": {"smoke": {"skin": {"recommended": {"skin": 0.2}}}}}))
    preset = {"name": "smoke", "engine": {"skin": 0.3}, "basis": {"engine.skin": "skin knob, smoke run"}}
    html_path = tmp_path / "r.html"
    build_report(html_path, tmp_path / "c.csv", tree["figures"][:1], study=[rec],
                 preset_text=json.dumps({"preset": preset, "config": {}}))
    text = html_path.read_text()
    assert "Settings of the preset run here (smoke)" in text
    assert "<td>engine.skin</td><td>0.3</td><td>0.2</td><td>cost only</td><td>skin knob, smoke run</td>" in text
