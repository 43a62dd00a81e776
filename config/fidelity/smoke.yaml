# smoke: the whole DAG end to end on tiny systems in a few minutes on 2 cores.
# What CI runs. Numbers from it say nothing about the paper's claims.
name: smoke
description: tiny systems and short times; checks that every step runs
engine: {integrator: verlet, dt: 1.0e-4, skin: 0.3, max_overlap: 0.3}
threads: 1
thin:
  geometry: {n_grains: 100, Lx: 10, Ly: 10}
  prep: {time: 5.0}
  ramp: {delta_start: 0.1, delta_max: 0.5, delta_step: 0.1, delta_min: 0.1,
         settle_time: 0.5, sample_time: 1.0, sample_interval: 0.1, checkpoint_interval: 5.0}
  relax: {sigma_target: 12.0, approach_steps: 3, approach_time: 0.5, kick_fraction: 0.3,
          kick_amplitudes: [10.0, 20.0], record_time: 1.0, sample_interval: 0.05, checkpoint_interval: 5.0}
deep:
  runs: [P10V5, P20F10]
  # fraction of Table 1's grain number; L_x and L_y scale with its square root
  size_scale: 0.04
  prep: {time: 6.0}
  run: {block_time: 1.0, max_time: 4.0, window: 1.0, sample_interval: 0.1,
        steady_tolerance: 2.0, checkpoint_interval: 5.0}
reduce: {bin_height: 1.0, bulk_margin: 1.5, min_blocks: 4, chunk_frames: 64}
continuum: {modes: 32, dt: 0.5, tol: 1.0e-6, max_time: 1000.0}
# minutes per job, for cluster schedulers (measured on 2 cores, with margin)
runtime: {prep: 5, thin_ramp: 5, relax: 5, deep: 5, reduce: 5, fit: 5, plot: 5}
