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


def _figure_table():
    """FIGURE_TABLE of common.smk: name -> (category, {option: inputs expression})."""
    common = (RULES / "common.smk").read_text()
    block = re.search(r"^FIGURE_TABLE = \{\n(.*?)^\}", common, flags=re.S | re.M).group(1)
    rows = re.findall(r'^    "(\w+)": \("([^"]+)", \{(.*)\}\),$', block, flags=re.M)
    return {name: (category, re.findall(r'"(\w+)":', inputs)) for name, category, inputs in rows}


def test_one_plot_rule_per_figure_from_one_table():
    table = _figure_table()
    assert list(table) == list(FIGURES)
    for name, (category, options) in table.items():
        assert (ROOT / "workflow" / "report" / f"{name}.rst").is_file()
        assert options and set(options) <= {"reduced", "fits", "continuum", "trajectories"}, name
        assert category in ("Geometry", "Thin layer", "Deep layer", "Continuum")
    rules = (RULES / "figures.smk").read_text()
    assert "for _name, (_category, _inputs) in FIGURE_TABLE.items():" in rules
    for habit in ('f"plot_{_name}"', 'caption=f"../report/{_name}.rst"', 'pdf=f"{RES}/figures/{_name}.pdf"',
                  'f"{RES}/logs/figures/{_name}.log"', '"Plotting {params.name}"',
                  '"grainflow plot {params.name} {params.files} ', "name=_name", "figure_options(tuple(_inputs))",
                  "--out {output.png} 2> {log}", "threads: 1", "resources:", "conda:", 'code=code_of("plot")'):
        assert habit in rules, habit
    assert set(PAPER_FINDINGS) == set(FIGURES)


def test_workflow_figure_list_matches_the_package():
    common = (RULES / "common.smk").read_text()
    assert "FIGURES = list(FIGURE_TABLE)" in common
    assert list(_figure_table()) == list(FIGURES)


def test_report_rule():
    rules = _rules((RULES / "report.smk").read_text())
    assert set(rules) == {"render_report", "reference"}
    for body in rules.values():
        for habit in ("log:", "threads: 1", "conda:", "message:", 'code=code_of("report")', "2> {log}"):
            assert habit in body
    for path in ("report.rst", "claims.rst"):
        assert (ROOT / "workflow" / "report" / path).is_file()


def test_stage_files_define_no_functions():
    for name in ("figures.smk", "report.smk"):
        text = (RULES / name).read_text()
        assert not re.search(r"^\s*def |lambda", text, flags=re.M), name
