# paper: the paper's sizes and protocols (all eight Table 1 runs, fine ramps,
# averages long enough for the claims). Sized for at most 4 core-hours (2 hours on
# 2 cores); a cluster runs it faster (workflow/profiles/slurm).
name: paper
description: the paper's sizes, all Table 1 runs, fine ramps, long averages
engine: {integrator: verlet, dt: 1.9876e-4, skin: 0.5, max_overlap: 0.3}
threads: 1
# Where each setting comes from (shown beside the study's live recommendation in the
# report's study section; recommendation.json is rebuilt with every run of the study).
basis:
  engine.integrator: >-
    verlet, the cheaper integrator per simulated time at equal accuracy (study timestep knob,
    results/quick/study/).
  engine.dt: >-
    t_c/25 = 1.9876e-4 of the mean pair, as quick: at t_c/50 the eight Table 1 runs alone would
    take about 3.5 core-hours, the whole 4-core-hour budget. The collision-level errors at t_c/25
    (e 5.0e-4, t_c 2.3e-3, drift < 1e-4, study timestep knob) do not decide it, so this preset
    tests the choice on the claims' own observables in the same run: the P10V5_dt50 deep variant
    (t_c/50; Table 1 stress, rho and u profiles, interface width beside P10V5 in the report's
    sensitivity table) and the protocol knob's dt variant (the P = 40 ramp of two seeds again at
    t_c/50 from the same preparations: thresholds, paired by seed). An independent LAMMPS run of
    P10V5 found the same interface width and stress at dt = 2e-4 and 1e-4 (docs/deep-layer.md).
  engine.skin: >-
    study skin knob, results/quick/study/: trajectories identical for skins 0.1-0.8 over 20000
    steps; CPU per particle-step the same within the machine's noise; 0.5 is kept.
  thin.ramp.delta_step: >-
    the paper's step, 0.01 (Sec. V).
  thin.ramp.settle_time: >-
    5 + 10 per step (settle, sample), the protocol of the independent LAMMPS ramp that our
    engine matched within the seed spread (sigma_1 14.7 +- 0.8 against 14.5 +- 0.9 at P = 40),
    instead of the paper's 20 + 50: at 20 + 50 one ramp costs 19 core-minutes and the thresholds'
    seeds (the protocol knob's twelve seeds of this same ramp, whose mean the threshold claims
    are: one ramp's sigma_1 scatters by 1.3 over seeds, above its tolerance of 1) could not be
    afforded; the protocol knob's settle variant (10 + 10) measures what a longer settle moves.
  thin.ramp.sample_time: >-
    10, see thin.ramp.settle_time.
  thin.seeds: >-
    3 ramps per pressure, each its own preparation and seed: the errors of rho_*, A and delta_*
    and of the thin q exponents are the spread of the ramps fitted alone (fit.driver), and with
    one ramp per pressure the paper run of 2026-12-22 had three, whose A (85, 70, 53) left
    2 se = 40 against the tolerance of 5. The six more ramps cost about 0.24 core-hours
    (2.4 core-minutes each).
  thin.prep.time: >-
    a cap: the preparation stops when settled (kinetic energy, plate speed, packing fraction);
    the thin layers settle in 7-8 time units.
  deep.sensitivity: >-
    the four variants quick runs (heavy plate, gamma_n = 16.7, a second seed, the other reading of
    the force column) and P10V5_dt50, the time-step test of the deep claims (see engine.dt).
  deep.run.window: >-
    100 after a steady state: the quick run's time-averaged plate stress of P10V5 has a standard
    error of about 0.07 over 40 units of window, so 100 units bring every Table 1 stress to 2 se
    far below its 15 % tolerance; the profiles of the D fit and the dense-bin viscosity gain the
    most from the longer window.
  deep.run.steady_window: >-
    100, the window's own length, so that the transient's test has the power of the window's: the
    force balance (the bed's momentum uptake, which must vanish) has an error of about 0.4 stress
    units over 100 units of P50V50, and a transient judged on 60 would end where the window then
    finds the uptake (1.0-1.4 in the third paper run) significant.
  deep.run.max_time: >-
    300: a cap, not a length (the transient ends when its test holds). P50V50's bed takes up
    momentum for long after its profile looks settled: at quick size its uptake fell 8.8 -> 2.8
    stress units over the first 120 units of driving (a time constant of about 90 units) and
    reached force balance within quick's error after about 140 (experiment of 2026-12-22,
    docs/deep-layer.md); with the paper's error it needs about 190. A run that never settles
    (P20F10_ratio's plate keeps slowing) costs its cap: 300 units of 5000 grains is about
    7 core-minutes.
  deep.run.max_plate_speed: >-
    100, twice Table 1's fastest velocity-driven plate (V = 50): a force-driven plate faster than
    that has left every regime the paper reports; quick's P20F10 reached 116-177 and kept
    accelerating. The run stops there (runaway = 1) instead of paying for its cap.
  deep.prep.time: >-
    a cap: the preparation stops when settled (kinetic energy, plate speed and packing
    fraction at rest); the grains settle under gravity for the first 40 % of the time and the
    plate is put on them after (settle_fraction 0.4): loaded from the start, the plate rang on
    the bed at t = 40 (docs/deep-layer.md).
thin:
  geometry: {n_grains: 500, Lx: 50, Ly: 10}
  seeds: 3
  prep: {time: 40.0}
  ramp: {delta_start: 0.1, delta_max: 0.5, delta_step: 0.01, delta_min: 0.1,
         settle_time: 5.0, sample_time: 10.0, sample_interval: 0.1, checkpoint_interval: 100.0}
  relax: {sigma_target: 12.0, approach_steps: 40, approach_time: 10.0, kick_fraction: 0.3,
          kick_amplitudes: [10.0, 20.0], record_time: 100.0, sample_interval: 0.05, checkpoint_interval: 100.0}
deep:
  runs: [P10V5, P10V50, P50V5, P50V50, P50V5L, P50V50L, P20F10, P20F20XL]
  sensitivity: [P10V5_heavy, P10V5_gamma, P10V5_s2, P20F10_ratio, P10V5_dt50]
  size_scale: 1.0
  prep: {time: 40.0, settle_fraction: 0.4}
  run: {block_time: 10.0, max_time: 300.0, window: 100.0, sample_interval: 0.5,
        steady_window: 100.0, steady_tolerance: 2.5, max_plate_speed: 100.0, checkpoint_interval: 50.0}
reduce: {bin_height: 1.0, bulk_margin: 1.5, min_blocks: 16, chunk_frames: 64}
continuum: {modes: 128, dt: 0.5, tol: 1.0e-10, max_time: 20000.0}
runtime: {prep: 120, thin_ramp: 240, relax: 120, deep: 600, reduce: 60, fit: 30, plot: 15}
