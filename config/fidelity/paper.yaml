# paper: the paper's sizes and protocols (all eight Table 1 runs, fine ramps,
# long averages). Hours on 2 cores; meant for a cluster (workflow/profiles/slurm).
name: paper
description: the paper's sizes, all Table 1 runs, long averages
engine: {integrator: gear, dt: 1.0e-4, skin: 0.3, max_overlap: 0.3}
threads: 1
thin:
  geometry: {n_grains: 500, Lx: 50, Ly: 10}
  prep: {time: 100.0}
  ramp: {delta_start: 0.1, delta_max: 0.5, delta_step: 0.01, delta_min: 0.1,
         settle_time: 20.0, sample_time: 50.0, sample_interval: 0.1, checkpoint_interval: 100.0}
  relax: {sigma_target: 12.0, approach_steps: 40, approach_time: 20.0, kick_fraction: 0.3,
          kick_amplitudes: [10.0, 20.0], record_time: 100.0, sample_interval: 0.05, checkpoint_interval: 100.0}
deep:
  runs: [P10V5, P10V50, P50V5, P50V50, P50V5L, P50V50L, P20F10, P20F20XL]
  size_scale: 1.0
  prep: {time: 200.0}
  run: {block_time: 20.0, max_time: 2000.0, window: 300.0, sample_interval: 0.5,
        steady_tolerance: 2.0, checkpoint_interval: 100.0}
reduce: {bin_height: 1.0, bulk_margin: 1.5, min_blocks: 16, chunk_frames: 64}
continuum: {modes: 128, dt: 0.5, tol: 1.0e-10, max_time: 20000.0}
runtime: {prep: 240, thin_ramp: 720, relax: 240, deep: 2880, reduce: 120, fit: 30, plot: 15}
