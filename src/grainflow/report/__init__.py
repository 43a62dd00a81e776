"""grainflow.report: the claims table (paper vs ours) and the self-contained HTML report.

The claim definitions live as data in :mod:`grainflow.report.claims` (:func:`~grainflow.report.claims.build_claims`);
:func:`build_report` evaluates them and writes ``report.html`` and ``claims.csv``.
"""

from grainflow.report.claims import COLUMNS, Claim, build_claims, evaluate, verdict, write_claims_csv
from grainflow.report.html import build_report

__all__ = ["COLUMNS", "Claim", "build_claims", "build_report", "evaluate", "verdict", "write_claims_csv"]
