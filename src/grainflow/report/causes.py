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


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml's safe loader refusing a key given twice in one mapping (plain YAML keeps the
    last one silently, so a second entry for a claim would hide the first)."""


def _unique_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise ValueError(f"key {key!r} given twice (again at line {key_node.start_mark.line + 1}): "
                             "allowed once per mapping")
        seen.add(key)
    return loader.construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def load_causes(path):
    """{claim id: {"category", "evidence"}} from ``path``; ValueError (one line, naming the
    file and the field) for a malformed entry."""
    with open(path) as fh:
        try:
            data = yaml.load(fh, Loader=_UniqueKeyLoader) or {}
        except ValueError as err:
            raise ValueError(f"{path}: {err}") from None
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
