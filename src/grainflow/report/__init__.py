"""grainflow.report: the claims table (paper vs ours) and the self-contained HTML report.

The claim definitions live as data in :mod:`grainflow.report.claims` (``CLAIMS``);
:func:`build_report` evaluates them and writes ``report.html`` and ``claims.csv``.
"""

from grainflow.report.claims import CLAIMS, COLUMNS, Claim, evaluate, verdict, write_claims_csv
from grainflow.report.html import build_report

__all__ = ["CLAIMS", "COLUMNS", "Claim", "build_report", "evaluate", "verdict", "write_claims_csv"]
