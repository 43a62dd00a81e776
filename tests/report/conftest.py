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
