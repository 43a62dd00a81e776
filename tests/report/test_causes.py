"""The measured cause of a disagreement is named in its why; a malformed file is refused."""

import pytest

from grainflow.report.causes import NO_CAUSE, cause_text, load_causes
from grainflow.report.claims import evaluate


def _write(tmp_path, text):
    p = tmp_path / "causes.yaml"
    p.write_text(text)
    return p


def test_a_disagreeing_claim_names_its_cause_and_others_do_not(tmp_path):
    causes = load_causes(_write(tmp_path, "causes:\n  deep.nu_bulk:\n    category: protocol\n"
                                          "    evidence: the  preparation\n      sets it\n"))
    assert causes == {"deep.nu_bulk": {"category": "protocol", "evidence": "the preparation sets it"}}
    assert cause_text("deep.nu_bulk", "disagree", causes) == "cause (protocol): the preparation sets it"
    assert cause_text("deep.nu_bulk", "agree", causes) == ""
    assert cause_text("thin.A", "disagree", causes) == NO_CAUSE
    from grainflow.report.derived import Metric

    low = {"deep_nu_bulk": Metric(0.5, 0.01, "", "")}  # far from nu_c = 0.82: a clear disagreement
    rows = {r["id"]: r for r in evaluate({}, {}, low, causes=causes)}
    assert rows["deep.nu_bulk"]["verdict"] == "disagree"
    assert rows["deep.nu_bulk"]["why"].endswith("cause (protocol): the preparation sets it")
    rows = {r["id"]: r for r in evaluate({}, {}, low)}
    assert rows["deep.nu_bulk"]["why"].endswith(NO_CAUSE)


@pytest.mark.parametrize("text, match", [
    ("causes: [1, 2]\n", "mapping"),
    ("causes:\n  x: {category: luck, evidence: e}\n", "category = 'luck'"),
    ("causes:\n  x: {category: protocol}\n", "exactly the keys"),
    ("causes:\n  x: {category: protocol, evidence: ' '}\n", "evidence"),
    ("causes:\n  x: {category: protocol, evidence: a}\n  x: {category: protocol, evidence: b}\n",
     r"causes\.yaml: key 'x' given twice \(again at line 3\)"),
])
def test_a_malformed_causes_file_is_refused_naming_the_field(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        load_causes(_write(tmp_path, text))
