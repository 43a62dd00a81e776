# smoke: the whole DAG end to end on tiny systems in a few minutes on 2 cores.
# What CI runs. Numbers from it say nothing about the paper's claims.
name: smoke
description: tiny systems and short times; checks that every step runs
engine: {integrator: verlet, dt: 1.9876e-4, skin: 0.5, max_overlap: 0.3}
threads: 1
# Where each setting comes from (shown beside the study's live recommendation in the
# report's study section; recommendation.json is rebuilt with every run of the study).
basis:
  engine.integrator: >-
    study timestep knob, results/quick/study/ (quick study run of 2026-12-13, 21:55-22:01 UTC,
    after commit a3abe98): the largest dt meeting the smoke budget that the engine accepts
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
    study window knob at the smoke budget, results/quick/study/ (quick study run of 2026-12-13,
    21:55-22:01 UTC, after commit a3abe98): settle 0 + average 1.5 (the shortest measured) meets
    it.
  thin.ramp.sample_time: >-
    1.5, see thin.ramp.settle_time.
  thin.geometry.Lx: >-
    10: smoke only checks that every step runs; CI time, not accuracy.
  thin.seeds: >-
    2, so that CI runs the path of the further seeds (a ramp of 100 grains costs seconds).
  deep.run.window: >-
    1 (the study supports 5 at the smoke budget): smoke only checks that every step runs, and CI
    time bounds it.
thin:
  geometry: {n_grains: 100, Lx: 10, Ly: 10}
  seeds: 2
  prep: {time: 5.0}
  ramp: {delta_start: 0.1, delta_max: 0.5, delta_step: 0.1, delta_min: 0.1,
         settle_time: 0.0, sample_time: 1.5, sample_interval: 0.1, checkpoint_interval: 5.0}
  relax: {sigma_target: 12.0, approach_steps: 3, approach_time: 0.5, kick_fraction: 0.3,
          kick_amplitudes: [10.0, 20.0], record_time: 1.0, sample_interval: 0.05, checkpoint_interval: 5.0}
deep:
  runs: [P10V5, P20F10]
  # one variant, so that CI runs the sensitivity path (its numbers mean nothing here)
  sensitivity: [P10V5_gamma]
  # fraction of Table 1's grain number; L_x and L_y scale with its square root
  size_scale: 0.04
  prep: {time: 6.0}
  run: {block_time: 1.0, max_time: 4.0, window: 1.0, sample_interval: 0.1,
        steady_window: 2.0, steady_tolerance: 2.5, checkpoint_interval: 5.0}
reduce: {bin_height: 1.0, bulk_margin: 1.5, min_blocks: 4, chunk_frames: 64}
continuum: {modes: 32, dt: 0.5, tol: 1.0e-6, max_time: 1000.0}
# minutes per job, for cluster schedulers (measured on 2 cores, with margin)
runtime: {prep: 5, thin_ramp: 5, relax: 5, deep: 5, reduce: 5, fit: 5, plot: 5}
