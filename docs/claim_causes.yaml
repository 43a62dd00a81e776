# The measured cause of each disagreement with the paper (grainflow.report.causes): what
# the study found out about it, one of: finite size, protocol, statistics, reading of
# the paper, real disagreement. The report names it in the claim's `why` whenever this
# run's verdict is `disagree`; the verdict itself always comes from the run's files.
causes: {}
