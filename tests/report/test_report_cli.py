"""``grainflow report`` through the dispatcher."""

import csv

from grainflow.cli import main


def test_report_command(tree, tmp_path, capsys, verdict_rows):
    html, claims = tmp_path / "out" / "report.html", tmp_path / "out" / "claims.csv"
    rc = main(["report", "--figures", *map(str, tree["figures"]), "--fits", *map(str, tree["fits"]),
               "--continuum", *map(str, tree["continuum"]), "--reduced", *map(str, tree["thin"] + tree["deep"]),
               "--preset", '{"name": "synthetic"}', "--code", "h2", "--out", str(html), "--claims", str(claims)])
    assert rc == 0
    assert html.exists()
    with open(claims, newline="") as fh:
        statuses = {r["status"] for r in csv.DictReader(fh)}
    assert statuses <= {"pass", "fail", "not-run"} and "pass" in statuses
    assert "claims" in capsys.readouterr().err
