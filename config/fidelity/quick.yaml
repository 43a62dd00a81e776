# quick: the default. Every figure and claim, the paper's thin-layer size and
# the deep runs at full size, with shorter ramps and averages than the paper.
name: quick
description: paper sizes where affordable, short averages; every figure and claim
engine: {integrator: verlet, dt: 1.9876e-4, skin: 0.5, max_overlap: 0.3}
threads: 1
# Where each setting comes from (shown beside the study's live recommendation in the
# report's study section; recommendation.json is rebuilt with every run of the study).
basis:
  engine.integrator: >-
    study timestep knob, results/quick/study/ (quick study run of 2026-12-13, 21:55-22:01 UTC,
    after commit a3abe98): the largest dt meeting the quick budget that the engine accepts
    without a warning on the polydisperse layer is t_c/25 of the mean pair (t_c = 4.969e-3),
    with verlet cheaper per simulated time than gear at the same dt. At t_c/25 verlet: collision
    e error 5.0e-4, t_c error 2.3e-3, energy drift of the elastic gas < 1e-4; t_c/20 (e 6.6e-4,
    t_c 3.1e-3) is t_c/18 of the lightest pair, where the engine warns; t_c/10 is refused. The
    thin-layer probe (250 grains, delta = 0.5) did not resolve a dt bias at any dt (its block
    errors are 30-300 %).
  engine.dt: >-
    t_c/25 = 1.9876e-4, see engine.integrator.
  engine.skin: >-
    study skin knob, results/quick/study/: trajectories identical for skins 0.1-0.8 over 20000
    steps (largest position difference 0; over a long run round-off in the summation order makes
    them different realisations); CPU per particle-step at this dt: 2.20e-8 s with 0.5 against
    2.38e-8 with 0.3 in the first run, 2.21e-8 against 2.16e-8 in the second: within the
    machine's noise, so either is the cheapest.
  thin.ramp.settle_time: >-
    study window knob, results/quick/study/ (two quick study runs of 2026-12-13): in the first
    (21:55, skin 0.3) settle 3 + average 6 per ramp step was the shortest (settle, window) whose
    sigma_1, sigma_2, mu_f and q biases against the longest (3 + 12) were within the quick
    budget (10 % thresholds, 20 % mu_f and q); in the second (22:05, skin 0.5, a different
    realisation through round-off) sigma_2 of every shorter pair was one ramp step (11 -> 9)
    off, so only 3 + 12 is supported. One ramp step of the knob's layer (delta_step 0.05 at P =
    40, 18 % of sigma_2) is coarser than the budget, so chance decides between the two; the
    preset takes the longer. Precision (se/value 0.4-0.9 at 250 grains, L_x = 24) is worse than
    the budget either way.
  thin.ramp.sample_time: >-
    12, see thin.ramp.settle_time.
  thin.geometry.Lx: >-
    the paper's L_x = 50, larger than the study needs for the thresholds (size knob: L_x = 24,
    50, 100 agree within the ramp resolution): kept, because the claims compare with the paper's
    system, not only its thresholds.
  deep.run.window: >-
    15, three times the 5 the study's deep_length knob supports at the quick budget (P10V5 at a
    quarter of its grains: profiles of u and rho within 4 % of the 80-unit window after 5):
    kept, because that criterion measures the profiles' bias, not the precision that the D fits
    and the Table 1 stress claims need (their standard errors at 15 units are already at the
    tolerances).
thin:
  geometry: {n_grains: 500, Lx: 50, Ly: 10}
  prep: {time: 20.0}
  ramp: {delta_start: 0.1, delta_max: 0.5, delta_step: 0.025, delta_min: 0.1,
         settle_time: 3.0, sample_time: 12.0, sample_interval: 0.1, checkpoint_interval: 50.0}
  relax: {sigma_target: 12.0, approach_steps: 10, approach_time: 3.0, kick_fraction: 0.3,
          kick_amplitudes: [10.0, 20.0], record_time: 15.0, sample_interval: 0.05, checkpoint_interval: 50.0}
deep:
  runs: [P10V5, P10V50, P50V5, P50V50, P20F10]
  size_scale: 1.0
  prep: {time: 20.0}
  run: {block_time: 5.0, max_time: 60.0, window: 15.0, sample_interval: 0.25,
        steady_tolerance: 2.0, checkpoint_interval: 20.0}
reduce: {bin_height: 1.0, bulk_margin: 1.5, min_blocks: 8, chunk_frames: 64}
continuum: {modes: 64, dt: 0.5, tol: 1.0e-8, max_time: 5000.0}
runtime: {prep: 30, thin_ramp: 60, relax: 30, deep: 120, reduce: 20, fit: 10, plot: 10}
