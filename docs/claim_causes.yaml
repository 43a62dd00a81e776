# The measured cause of each disagreement with the paper (grainflow.report.causes): what
# the study found out about it, one of: finite size, protocol, statistics, reading of
# the paper, real disagreement. The report names it in the claim's `why` whenever this
# run's verdict is `disagree`; the verdict itself always comes from the run's files.
# A disagreement without an entry says that its cause is not yet established.
causes:
  thin.sigma_2_P40:
    category: real disagreement
    evidence: >-
      not our engine, protocol or time step: an independent LAMMPS ramp of the same contact
      law (step 0.01, 5 + 10 units per step, 3 seeds at P = 40) gave 11.6 +- 0.2 and our
      engine configured to it 12.0 +- 0.2 (issue 14); the paper preset's protocol knob
      (results/paper/study/protocol.csv) moves it by at most 1 ramp step over a coarser step,
      a longer settle, a presheared start and t_c/50, and its four seeds spread by 0.3.
      The paper's 9.4 is below every realisation and protocol we ran; its ramp rate and
      preparation are not fully stated.
  thin.sigma_1_P40:
    category: real disagreement
    evidence: >-
      the same evidence as sigma_2: LAMMPS with the same contact law gave 14.7 +- 0.8 and our
      engine configured to it 14.5 +- 0.9 (issue 14); the protocol knob's variants stay
      within the seed spread (sd about 1.3 over four seeds).
