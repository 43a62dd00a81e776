# quick: the default. Every figure and claim, the paper's thin-layer size and
# the deep runs at full size, with shorter ramps and averages than the paper.
name: quick
description: paper sizes where affordable, short averages; every figure and claim
engine: {integrator: verlet, dt: 1.0e-4, skin: 0.3, max_overlap: 0.3}
threads: 1
thin:
  geometry: {n_grains: 500, Lx: 50, Ly: 10}
  prep: {time: 20.0}
  ramp: {delta_start: 0.1, delta_max: 0.5, delta_step: 0.025, delta_min: 0.1,
         settle_time: 3.0, sample_time: 6.0, sample_interval: 0.1, checkpoint_interval: 50.0}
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
