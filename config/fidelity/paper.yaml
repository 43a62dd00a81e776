# paper: the paper's sizes and protocols (all eight Table 1 runs, fine ramps,
# averages long enough for the claims). Sized for at most 4 core-hours (2 hours on
# 2 cores); a cluster runs it faster (workflow/profiles/slurm).
name: paper
description: the paper's sizes, all Table 1 runs, long averages
engine: {integrator: verlet, dt: 9.938e-5, skin: 0.5, max_overlap: 0.3}
threads: 1
# Where each setting comes from (shown beside the study's live recommendation in the
# report's study section; recommendation.json is rebuilt with every run of the study).
basis:
  deep.sensitivity: >-
    the four variants quick runs (heavy plate, gamma_n = 16.7, a second seed, the other reading of the
    force column), now at the paper's length; with all six the preset would exceed 4 core-hours.
  engine.integrator: >-
    study timestep knob, results/quick/study/ (quick study run of 2026-12-13, 21:55-22:01 UTC,
    after commit a3abe98): the largest dt meeting the paper budget that the engine accepts
    without a warning on the polydisperse layer is t_c/50 of the mean pair (t_c = 4.969e-3), for
    both integrators, and verlet is the cheaper per simulated time. At t_c/50 verlet: collision
    e error 2.3e-4, t_c error 1.0e-3 (budget 2e-3), energy drift 1.9e-5 (budget 1e-4); verlet
    t_c/25 fails the t_c budget (2.3e-3), gear t_c/25 the drift budget. The thin-layer probe
    (250 grains, delta = 0.5) did not resolve a dt bias at any dt (its block errors are 30-300
    %).
  engine.dt: >-
    t_c/50 = 9.938e-5, see engine.integrator.
  engine.skin: >-
    study skin knob, results/quick/study/: trajectories identical for skins 0.1-0.8 over 20000
    steps (largest position difference 0; over a long run round-off in the summation order makes
    them different realisations); CPU per particle-step at this dt 2.1-2.5e-8 s for every skin,
    the differences within the machine's noise: the cheapest was 0.5, 0.3 and 0.1 in three runs
    of 2026-12-13. 0.5 is kept.
  thin.ramp.settle_time: >-
    the paper's protocol (Sec. V: 20 + 50 per step), far longer than the quick-scale window knob
    needs for the biases at the paper budget (1 + 3 in the run of 2026-12-13 22:43), whose
    precision that knob could not reach.
  thin.ramp.sample_time: >-
    50, see thin.ramp.settle_time.
  thin.geometry.Lx: >-
    the paper's L_x = 50 (its Fig. 3: 500 particles, 10 x 50); the quick-scale size knob's
    shifts of the thresholds with L_x (one seed per size) are within the seed spread (sd 1.7 for
    sigma_1 at L_x = 50).
  deep.run.window: >-
    150 after a steady state (halves test on the last 100 of the transient, cap 250): the
    quick run's time-averaged plate stress of P10V5 has a standard error of about 0.15 over 40
    units of window (docs/deep-layer.md), so 150 units bring every Table 1 stress to 2 se well
    below its 15 % tolerance; the cap is set by the budget of 4 core-hours for the whole preset
    (about 0.55 core-hours of it for P20F20XL), not by the paper's unstated run lengths.
  deep.prep.time: >-
    a cap: the preparation stops when settled (kinetic energy, plate speed and packing
    fraction at rest). Loaded from the start, the plate bounces on the 100 d bed and still rings
    at t = 40 (P50V50 quick trial: KE 4.7e-2 P_e d^2 per grain, plate at 2.8 d per unit time);
    with the grains settling under gravity for the first 40 % of the time and the plate put on
    them after (settle_fraction 0.4), the same bed is at 2.5e-6 and 0.026 at t = 40
    (docs/deep-layer.md).
thin:
  geometry: {n_grains: 500, Lx: 50, Ly: 10}
  prep: {time: 100.0}
  ramp: {delta_start: 0.1, delta_max: 0.5, delta_step: 0.01, delta_min: 0.1,
         settle_time: 20.0, sample_time: 50.0, sample_interval: 0.1, checkpoint_interval: 100.0}
  relax: {sigma_target: 12.0, approach_steps: 40, approach_time: 20.0, kick_fraction: 0.3,
          kick_amplitudes: [10.0, 20.0], record_time: 100.0, sample_interval: 0.05, checkpoint_interval: 100.0}
deep:
  runs: [P10V5, P10V50, P50V5, P50V50, P50V5L, P50V50L, P20F10, P20F20XL]
  # every variant of config/deep_variants.tsv beside its base
  sensitivity: [P10V5_heavy, P10V5_gamma, P10V5_s2, P20F10_ratio]
  size_scale: 1.0
  prep: {time: 60.0, settle_fraction: 0.4}
  run: {block_time: 10.0, max_time: 250.0, window: 150.0, sample_interval: 0.5,
        steady_window: 100.0, steady_tolerance: 2.5, checkpoint_interval: 50.0}
reduce: {bin_height: 1.0, bulk_margin: 1.5, min_blocks: 16, chunk_frames: 64}
continuum: {modes: 128, dt: 0.5, tol: 1.0e-10, max_time: 20000.0}
runtime: {prep: 240, thin_ramp: 720, relax: 240, deep: 2880, reduce: 120, fit: 30, plot: 15}
