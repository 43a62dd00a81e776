"""Why our number differs from the paper's: the measured cause of a disagreement.

``docs/claim_causes.yaml`` records, per claim id, what the study found out about a
disagreement (the investigation behind it: an independent code, protocol variants,
the sensitivity runs), as one of :data:`CATEGORIES` and a sentence of evidence.  The
report appends it to the ``why`` of a claim whose verdict is ``disagree``; a
disagreement with no recorded cause says so.  The file holds findings, not numbers
the claims are judged by: the verdict always comes from this run's files.
"""

import yaml

#: the kinds of cause a disagreement can have
CATEGORIES = ("finite size", "protocol", "statistics", "reading of the paper", "real disagreement")
#: keys of one cause entry
CAUSE_KEYS = ("category", "evidence")
NO_CAUSE = "cause not yet established: no investigation is recorded in docs/claim_causes.yaml"


def load_causes(path):
    """{claim id: {"category", "evidence"}} from ``path``; ValueError (one line, naming the
    file and the field) for a malformed entry."""
    with open(path) as fh:
        data = yaml.safe_load(fh) or {}
    causes = data.get("causes", {}) if isinstance(data, dict) else None
    if not isinstance(causes, dict):
        raise ValueError(f"{path}: 'causes' must be a mapping of claim id -> {{category, evidence}}")
    out = {}
    for cid, entry in causes.items():
        where = f"{path}: causes.{cid}"
        if not isinstance(entry, dict) or set(entry) != set(CAUSE_KEYS):
            raise ValueError(f"{where}: needs exactly the keys {', '.join(CAUSE_KEYS)}")
        if entry["category"] not in CATEGORIES:
            raise ValueError(f"{where}.category = {entry['category']!r}: allowed {', '.join(CATEGORIES)}")
        if not isinstance(entry["evidence"], str) or not entry["evidence"].strip():
            raise ValueError(f"{where}.evidence: a non-empty sentence")
        out[str(cid)] = {"category": entry["category"], "evidence": " ".join(entry["evidence"].split())}
    return out


def cause_text(claim_id, verdict, causes):
    """The sentence appended to a claim's why: its recorded cause when it disagrees
    (or that none is recorded); "" for any other verdict."""
    if verdict != "disagree":
        return ""
    entry = causes.get(claim_id)
    if entry is None:
        return NO_CAUSE
    return f"cause ({entry['category']}): {entry['evidence']}"
