"""The figure and report rules cover every figure, with captions and the habits of DESIGN.md."""

import re
from pathlib import Path

from grainflow.plots import FIGURES
from grainflow.report.captions import PAPER_FINDINGS

ROOT = Path(__file__).resolve().parents[2]
RULES = ROOT / "workflow" / "rules"


def _rules(text):
    """rule name -> body text."""
    parts = re.split(r"^rule (\w+):\n", text, flags=re.M)
    return dict(zip(parts[1::2], parts[2::2]))


def test_one_plot_rule_per_figure_with_caption():
    rules = _rules((RULES / "figures.smk").read_text())
    assert set(rules) == {f"plot_{name}" for name in FIGURES}
    for name in FIGURES:
        body = rules[f"plot_{name}"]
        assert f'caption="../report/{name}.rst"' in body
        assert (ROOT / "workflow" / "report" / f"{name}.rst").is_file()
        assert f'pdf=f"{{RES}}/figures/{name}.pdf"' in body
        assert f"grainflow plot {name} " in body and "--out {output.png} 2> {log}" in body
        for habit in ("log:", "threads: 1", "resources:", "conda:", "message:", 'code=code_hash("plots")'):
            assert habit in body, (name, habit)
    assert set(PAPER_FINDINGS) == set(FIGURES)


def test_workflow_figure_list_matches_the_package():
    common = (RULES / "common.smk").read_text()
    block = re.search(r"FIGURES = \[(.*?)\]", common, flags=re.S).group(1)
    assert re.findall(r'"(\w+)"', block) == list(FIGURES)


def test_report_rule():
    rules = _rules((RULES / "report.smk").read_text())
    assert set(rules) == {"render_report"}
    body = rules["render_report"]
    for habit in ("log:", "threads: 1", "conda:", "message:", 'code=code_hash("plots", "report")', "2> {log}"):
        assert habit in body
    for path in ("report.rst", "claims.rst"):
        assert (ROOT / "workflow" / "report" / path).is_file()


def test_stage_files_define_no_functions():
    for name in ("figures.smk", "report.smk"):
        text = (RULES / name).read_text()
        assert not re.search(r"^\s*def |lambda", text, flags=re.M), name
