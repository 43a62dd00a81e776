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
      a longer settle, a presheared start and t_c/50, and its twelve seeds spread by 0.24 (sd).
      The paper's 9.4 is below every realisation and protocol we ran; its ramp rate and
      preparation are not fully stated.
  thin.sigma_1_P40:
    category: real disagreement
    evidence: >-
      the same evidence as sigma_2: LAMMPS with the same contact law gave 14.7 +- 0.8 and our
      engine configured to it 14.5 +- 0.9 (issue 14); the protocol knob's variants stay
      within the seed spread (sd 1.7 over the paper preset's twelve seeds, whose mean,
      14.5 +- 0.5, the claim is).
  deep.D_P10V50:
    category: real disagreement
    evidence: >-
      the MD interface is wider than D = 1 makes it, as in P10V5: rho / rho_inf falls from
      0.75 to 0.25 over 9.5 +- 2.7 d in P10V50 (paper reference run of 2026-12-21; P10V5
      9.3 d, its sensitivity set 8.5-10.6 d), where the model with D = 1 gives about 4 d
      (docs/deep-layer.md). An independent LAMMPS run of P10V5 with the same contact law
      gave 10.2-10.7 d at two time steps. In the model D sets the interface's width, not its
      position, so the fitted D (rho objective) is the width the MD has; none of the
      sensitivity set's changes (plate mass, gamma_n, a second seed, t_c/50) narrows it
      toward 4 d.
  thin.full_stress_finite:
    category: real disagreement
    evidence: >-
      it is the flow-stop threshold again: the slowest flowing step sits just above the
      stop, so |sigma_yx|/P there is the stop's stress ratio. The paper's 0.235 is its
      sigma_2/P = 9.4/40; ours (0.32 at the paper scale) is our sigma_2/P, 0.30-0.32 at
      P = 20, 30, 40 (fits/thin_thresholds.json), which the independent LAMMPS ramp
      confirms (11.6 +- 0.2 at P = 40, 0.29; see thin.sigma_2_P40).
  thin.delta_star:
    category: protocol
    evidence: >-
      the ramp mixes two flowing states (docs/investigations/flowing_states.md): loaded
      from rest, the P = 40 layer flows steadily at rho 0.11 (delta 0.42) and 0.22
      (0.39), four seeds; after flowing at delta 0.5 it stays fast and dilute at the same
      delta (rho 0.005-0.02, gamma_dot 3-3.9 and rising). Up steps are the first state,
      down steps the second, so the one fitted branch must fall from rho_* to ~0 within
      0.03 of delta_*, which puts delta_* at 0.35, between our up and down branches,
      instead of the paper's 0.26. The paper's step length and branch are not stated.
  thin.A:
    category: reading of the paper
    evidence: >-
      A is not determined apart from delta_*: near the branch's edge its fall is set by
      A (delta^2 - delta_*^2), and the paper chose delta_* = 0.26 by assumption ("an
      (unobserved) unstable branch which merges with the stable branch at delta ~ 0.26"),
      where our free fit puts it at 0.35 (thin.delta_star: the ramp's two flowing states).
      Holding the paper's delta_* and rho_*, the paper preset's nine ramps give A = 19.1 +-
      1.0 (23.9 with rho_* free, which then runs to its bound 1), near the paper's 25 (run of
      2026-12-22, fitted on results/paper/reduced/thin). Free, A also follows how finely the
      ramp samples that edge: from the same three P = 40 preparations of that run at the same
      timing, a step of 0.025 gives A = 28 +- 7 (ramps 36, 37, 26) where the paper's 0.01
      gives 61 +- 6 (53, 58, 49), and steps of 3 + 6 time units instead of 5 + 10 leave it at
      57 +- 34 (50, 102, 63). So quick (step 0.025) agrees and paper (0.01) does not through
      the sampling of the edge, not through the layer's physics.
  thin.rho_star:
    category: protocol
    evidence: >-
      the same two flowing states as delta_* and A (docs/investigations/flowing_states.md):
      rho_* is the point where the fitted branch turns (the saddle-node at delta_*), and
      our layers visit no state there: just above yield the up steps flow at rho 0.11-0.22
      and the down steps at 0.005-0.02, the jammed steps sit at 0.97-1. The branch fitted
      through both flowing states turns at rho_* = 0.49-0.57 in each ramp alone (the replica
      values in the claim's why) as in all of them pooled, so rho_* is the form of the one
      branch through the ramp's history, not a density the layer flows at. The branch meets
      rho_* at its lowest delta, where the only flowing points are the first up steps after
      the layer fluidises; their rho averages the fluidisation transient, which takes about
      15 time units (rho falling from 0.46-0.59 to its steady 0.1-0.2), longer than a quick
      ramp step (3 + 6 units) and as long as a paper one (5 + 10).
  thin.q_x_alpha:
    category: real disagreement
    evidence: >-
      our q_x is our q_y: the fluid part is the same fraction of sigma_xx as of sigma_yy
      (on the flowing down steps the median of (sigma^f_xx / sigma_xx) / (sigma^f_yy /
      sigma_yy) is 1.000-1.002 at P = 20, 30, 40 in the paper-scale run of 2026-12-22,
      1.00-1.03 at quick), whatever the normal-stress ratio (sigma_xx / sigma_yy
      1.10-1.18 on those steps). Our exponent, 1.51-1.52 in each ramp alone, is the
      paper's own q_y = (1 - rho^1.2)^1.9 written as (1 - rho)^alpha (alpha 1.43, 1.57,
      1.67 at rho = 0.3, 0.5, 0.7). The paper's q_x = (1 - rho)^1.9 is 0.79 of its q_y at
      rho = 0.5: its fluid part would be a smaller fraction of sigma_xx than of sigma_yy,
      which our layers do not show at any pressure or scale.
  thin.rho_jump_P40:
    category: protocol
    evidence: >-
      the first flowing up step averages the fluidisation transient: after a sudden load
      rho falls from 0.46-0.59 (first 5 units) to its steady value within about 15 units,
      the length of a ramp step (5 + 10), hence 0.26-0.63 over the paper preset's seeds
      and protocol variants. The steady flowing rho just above our yield, 0.21-0.22 at
      delta = 0.39 over four seeds (docs/investigations/flowing_states.md), is within
      the tolerance 0.1 of the paper's 0.15.
  deep.gnu_luding:
    category: reading of the paper
    evidence: >-
      the pole of G_L: the paper puts it at nu_c = 0.82, "the random close packing limit",
      but our deep beds (mu = 0.3, polydispersity 0.2) pack beyond it: of the 189 bed bins
      with reliable errors in the paper reference run of 2026-12-22 (08:04), 106 have nu
      0.82-0.85, where G_L has no value, and below it G_L is far above the measured G (median
      ln(G/G_L) -0.49 at nu 0.78-0.80 and -0.69 at 0.80-0.82, near 0 below 0.7). With the
      pole the data give themselves (fits/gnu.json nu_c_fit_deep = 0.847) G_L fits no better
      (rms_log_luding_own_pole_deep = 1.42): the densest bins creep (T small, G up to 4e3),
      and their G rises toward packing far more slowly than G_L's pole. In the run of 05:20,
      before the bins were restricted to reliable errors, 79 bins, none above 0.82, gave rms
      0.54 and 0.14 at their own pole 0.836. The thin layers (mu = 0.5) give their own pole
      at 0.809 (thin rms 0.24 at 0.82, 0.08 at its own pole): the packing limit depends on
      the friction, which the paper's single nu_c does not say.
  thin.kinetic_collapse:
    category: real disagreement
    evidence: >-
      the collapse holds and its slope is set by G: the pressures fall on one line (spread
      over P 5 %, fits/viscosity.json kinetic_collapse_spread) but mu_kin is evaluated with
      G_L, and the layers' own G (their equation of state, fit gnu) is above G_L by a factor
      e^0.13-e^0.47 at nu 0.67-0.80. With mu_kin at the measured G the slope is
      kinetic_collapse_slope_own_g = 1.12 +- 0.03 (paper reference run of 2026-12-21),
      within the tolerance 0.2 of 1; so the 28 % is G_L's error at high density in our
      layers, within the G(nu) claim's own tolerance but amplified by mu_kin ~ nu G there.
  deep.rho_rms_P50V50:
    category: protocol
    evidence: >-
      not the interface width: in the quick run of 2026-12-21 the rms is 0.144 at our D
      (26) and 0.147 at the paper's D (10), and the fit's objective changes by less than
      0.01 over D = 0.01-100 (results/quick/continuum/P50V50.nc, D_scan). The misfit is
      the whole fluid layer of this most fluidised run: the model's rho falls below the
      MD's at every height above the interface (at delta = 0.26-0.35 the model gives
      0.55-0.10, the bed 0.70-0.34, its rho normalised by its plateau 0.927). The model's
      local relation F(rho, delta) = 0 is the one fitted on the thin ramps, whose fluid
      branch runs through the ramps' fast dilute down steps (see thin.A and
      thin.delta_star); the deep bed's fluid layer is in the denser state a layer reaches
      when sheared from rest. The runs with a thin fluid layer (P10V5, P10V50, P50V5)
      fit to rms 0.035-0.040.
