"""``grainflow report`` through the dispatcher."""

import csv
import json

from grainflow.cli import main
from grainflow.report.claims import VERDICTS


def _report(tree, out, params):
    html, claims = out / "report.html", out / "claims.csv"
    rc = main(["report", "--figures", *map(str, tree["figures"]), "--fits", *map(str, tree["fits"]),
               "--continuum", *map(str, tree["continuum"]), "--reduced", *map(str, tree["thin"] + tree["deep"]),
               "--preset", '{"name": "synthetic"}', "--code", "h2", "--params", json.dumps(params),
               "--out", str(html), "--claims", str(claims)])
    assert rc == 0 and html.exists()
    with open(claims, newline="") as fh:
        return {r["id"]: r for r in csv.DictReader(fh)}


def test_report_command(tree, tmp_path, capsys):
    rows = _report(tree, tmp_path / "out", {"pressures": ["20", "30", "40"], "relax_pressure": "40"})
    assert {r["status"] for r in rows.values()} <= {"pass", "fail", "not-run"}
    assert {r["verdict"] for r in rows.values()} <= set(VERDICTS) and "agree" in {r["verdict"] for r in rows.values()}
    assert all(r["why"] for r in rows.values())
    assert "claims" in capsys.readouterr().err


def test_claims_follow_the_pressures_and_table1_of_the_params(tree, tmp_path):
    rows = _report(tree, tmp_path / "out", {"pressures": ["20", "25", "40"], "relax_pressure": "40",
                                            "runs": ["P10V5"], "sigma_yx_table1": {"P10V5": 5.0, "X1": 3.0}})
    assert [i for i in rows if i.startswith("thin.mu_f_P")] == ["thin.mu_f_P20", "thin.mu_f_P25", "thin.mu_f_P40"]
    assert [i for i in rows if i.startswith("deep.sigma_yx_")] == ["deep.sigma_yx_P10V5", "deep.sigma_yx_X1"]
    assert rows["deep.sigma_yx_X1"]["why"] == "run X1 is not in this preset's deep runs"
