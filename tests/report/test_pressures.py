"""The claims and the figures follow thin.pressures: [20, 25, 40] instead of the paper's 20, 30, 40.

(The dry-run and the reductions' file names of the same case are tested with the scene gate.)
"""

import csv
import json

import pytest

from grainflow.cli import main
from grainflow.plots import render, synthetic

PRESSURES = ["20", "25", "40"]


@pytest.fixture(scope="module")
def tree25(tmp_path_factory):
    root = tmp_path_factory.mktemp("tree25")
    return root, synthetic.write_all(root, pressures=(20, 25, 40), runs=("P10V5",))


def _labels(result):
    return {t.get_text() for ax in result.fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()}


@pytest.mark.parametrize("name", ["rho_vs_delta", "viscosity_thin"])
def test_figures_draw_the_configured_pressures(tree25, name):
    root, paths = tree25
    kw = dict(reduced=paths["thin"], fits=paths["fits"], expected={"pressures": PRESSURES, "runs": ["P10V5"]})
    res = render(name, root / f"{name}.png", **kw)
    assert not any("not available" in n for n in res.notes), res.notes
    assert any("P = 25" in label for label in _labels(res)), _labels(res)
    # asked for the paper's pressures, the figure names the one that is missing
    res = render(name, root / f"{name}_paper.png", **{**kw, "expected": {"pressures": ["20", "30", "40"]}})
    assert any("P = 30" in n for n in res.notes)


def test_claims_follow_the_configured_pressures(tree25, tmp_path):
    root, paths = tree25
    params = {"pressures": PRESSURES, "relax_pressure": "40", "runs": ["P10V5"]}
    claims = tmp_path / "claims.csv"
    rc = main(["report", "--fits", *map(str, paths["fits"]), "--reduced", *map(str, paths["thin"]),
               "--params", json.dumps(params), "--out", str(tmp_path / "report.html"), "--claims", str(claims)])
    assert rc == 0
    with open(claims, newline="") as fh:
        rows = {r["id"]: r for r in csv.DictReader(fh)}
    assert [i for i in rows if i.startswith("thin.mu_f_P")] == ["thin.mu_f_P20", "thin.mu_f_P25", "thin.mu_f_P40"]
    assert rows["thin.mu_f_P25"]["reproduced"] != "" and rows["thin.mu_f_P25"]["verdict"] != "not-run"
    assert "P = 40" in rows["thin.sigma_1_P40"]["quantity"]
