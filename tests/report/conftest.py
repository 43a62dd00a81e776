"""Synthetic results trees (interfaces.md files) and figures drawn from them, once per session."""

import pytest

from grainflow.plots import render, synthetic

RUNS = ["P10V5", "P10V50", "P50V5", "P50V50", "P20F10"]
REPORT_FIGURES = ("hysteresis", "q_thin", "continuum_profiles")


@pytest.fixture(scope="session")
def tree(tmp_path_factory):
    """Full synthetic tree plus three rendered figures; dict of path lists."""
    root = tmp_path_factory.mktemp("tree")
    paths = synthetic.write_all(root)
    paths["figures"] = []
    for name in REPORT_FIGURES:
        out = root / "figures" / f"{name}.png"
        render(name, out, paths["thin"] + paths["relax"] + paths["deep"], paths["fits"], paths["continuum"],
               expected={"pressures": [20, 30, 40], "runs": RUNS})
        paths["figures"].append(out)
    return paths


#: the claims table's verdict for each old pass/fail status, for rows built here before the
#: claims module writes ``verdict`` and ``why`` itself (a real verdict column is kept)
VERDICT_OF_STATUS = {"pass": "agree", "fail": "disagree", "not-run": "not-run"}


def with_verdict(row):
    """A claims row with the ``verdict`` and ``why`` columns the report reads."""
    out = dict(row)
    out.setdefault("verdict", VERDICT_OF_STATUS[row["status"]])
    out.setdefault("why", row.get("reason", ""))
    return out


@pytest.fixture
def verdict_rows(monkeypatch):
    """build_report on claims rows that carry verdict and why (whatever evaluate returns)."""
    from grainflow.report import html

    plain = html.evaluate
    monkeypatch.setattr(html, "evaluate", lambda *a, **k: [with_verdict(r) for r in plain(*a, **k)])
    return with_verdict
