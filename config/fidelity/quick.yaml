# quick: the default. Every figure and claim, the paper's thin-layer size and
# the deep beds at full depth in half the paper's width, with shorter ramps and
# averages than the paper.
name: quick
description: paper sizes where affordable, short averages; every figure and claim
engine: {integrator: verlet, dt: 1.9876e-4, skin: 0.5, max_overlap: 0.3}
threads: 1
# Where each setting comes from (shown beside the study's live recommendation in the
# report's study section; recommendation.json is rebuilt with every run of the study).
basis:
  deep.sensitivity: >-
    the two readings of the paper that move the interface width most (the heavy plate, gamma_n =
    16.7; config/deep_variants.tsv): each is a full-size deep run of about 4 core-minutes, and with
    the quick run of 2026-12-16 (four variants, 28 minutes wall) over its 15-minute budget the
    second seed and the other reading of the force column moved to the paper preset, which runs
    them at its length (reference/paper/).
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
    them different realisations); CPU per particle-step at this dt 2.1-2.5e-8 s for every skin,
    the differences within the machine's noise: the cheapest was 0.5, 0.3 and 0.1 in three runs
    of 2026-12-13. 0.5 is kept.
  thin.ramp.settle_time: >-
    study window knob, results/quick/study/ (run of 2026-12-13 22:43 UTC, its ramp at the
    preset's delta_step 0.025): every (settle, window) from 0 + 1.5 to 3 + 12 per ramp step
    keeps sigma_1, sigma_2, mu_f and q within the quick budget of the longest (10 % thresholds,
    20 % mu_f and q), so the study recommends 0 + 1.5. The preset keeps 3 + 6 for the precision
    of the fitted constants, which the knob does not measure: full quick runs at 3 + 6 and at 3
    + 12 gave the same standard errors (q exponent 0.27 and 0.29, mu_f 1.3-2.0 and 1.6, rho_*
    0.03 and 0.04), and nothing shorter was run through the fits. (An earlier run of the knob at
    delta_step 0.05, where one ramp step is 18 % of sigma_2, coarser than the budget, had
    recommended 3 + 6 once and 3 + 12 once: chance decided; that scale is replaced.)
  thin.ramp.sample_time: >-
    6, see thin.ramp.settle_time.
  thin.seeds: >-
    3 ramps per pressure, as paper: the order-parameter constants' errors are the spread of the
    ramps fitted alone, and quick's three ramps of 2026-12-22 (A 31.1, 19.5, 29.3) left 2 se = 16
    against A's tolerance of 5. A quick ramp costs about 0.6 core-minutes.
  thin.geometry.Lx: >-
    the paper's L_x = 50 (its Fig. 3: 500 particles, 10 x 50), larger than the study needs: the
    size knob (one seed per size, delta_step 0.025, run of 2026-12-13 23:05) gave sigma_1 =
    17.5, 15.5, 12.5 and sigma_2 = 12.5, 11.5, 10.5 at L_x = 24, 50, 100, but the protocol
    knob's four seeds at L_x = 50 alone spread sigma_1 over 12.5-16.5 (sd 1.7), so these shifts
    are within the realisation noise and L_x = 24 is supported. Kept at 50: the claims compare
    with the paper's own system.
  deep.width_scale: >-
    0.5: the deep beds keep their depth (100 d, 2400 grains) in L_x = 24 instead of 50, half the
    cost of every deep preparation and run. At full width the preset took 18 min 49 s on 2 cores
    (2026-12-22 02:12-02:31 UTC, reference/quick of 9a1d4ae), over its 15-minute budget, with the
    deep jobs 57 % of its 0.62 core-hours. What the width moves is in docs/deep-layer.md (this
    preset at both widths) and in the report's cost-to-conclusive table (the paper preset runs the
    full width).
  deep.run.window: >-
    40 units of averaging: the Table 1 stresses then have 2 se of 0.14-0.56 against
    tolerances of 0.75-3.75 (reference/quick, 2026-12-16), and the study's deep_length knob
    finds the profiles' bias below 4 % after 5 (P10V5 at a quarter of its grains); the D fits
    are limited by their objectives' spread, not by the window.
  deep.run.steady_window: >-
    40, the window's own length, so that the transient's halves test has the power of the
    window's: with 30, P10V5 passed its transient test after 38 units of driving and then
    failed the window's (the mean bed velocity fell 0.14 -> 0.10 over the 40 units; quick
    run of 2026-12-21, 16:43-17:05 UTC).
  deep.run.max_time: >-
    250: a cap, not a length (the transient ends when its test holds). P50V50's bed takes up
    momentum long after its profile looks settled: its uptake fell 8.8 -> 2.8 stress units over
    the first 120 units of driving and reached force balance within the test's error after about
    140 (experiment of 2026-12-22, docs/deep-layer.md), at the old cap of 150.
thin:
  geometry: {n_grains: 500, Lx: 50, Ly: 10}
  seeds: 3
  prep: {time: 20.0}
  ramp: {delta_start: 0.1, delta_max: 0.5, delta_step: 0.025, delta_min: 0.1,
         settle_time: 3.0, sample_time: 6.0, sample_interval: 0.1, checkpoint_interval: 50.0}
  relax: {sigma_target: 12.0, approach_steps: 10, approach_time: 3.0, kick_fraction: 0.3,
          kick_amplitudes: [10.0, 20.0], record_time: 15.0, sample_interval: 0.05, checkpoint_interval: 50.0}
deep:
  runs: [P10V5, P10V50, P50V5, P50V50, P20F10]
  # variants (config/deep_variants.tsv) beside their bases: what the interface width depends on
  sensitivity: [P10V5_heavy, P10V5_gamma]
  size_scale: 1.0
  width_scale: 0.5
  prep: {time: 40.0, settle_fraction: 0.4}
  run: {block_time: 5.0, max_time: 250.0, window: 40.0, sample_interval: 0.25,
        steady_window: 40.0, steady_tolerance: 2.5, max_plate_speed: 100.0,
        checkpoint_interval: 20.0}
reduce: {bin_height: 1.0, bulk_margin: 1.5, min_blocks: 8, chunk_frames: 64}
continuum: {modes: 64, dt: 0.5, tol: 1.0e-8, max_time: 5000.0}
runtime: {prep: 30, thin_ramp: 60, relax: 30, deep: 120, reduce: 20, fit: 10, plot: 10}
