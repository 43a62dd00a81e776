# The default study. Change a value here and rerun: only what depends on it reruns.
# Presets (how long, how big, how finely) live in config/fidelity/NAME.yaml;
# pick one with --config fidelity=NAME (smoke, quick, paper).
fidelity: quick

# Base seed; every run derives its own seed from it and its name.
seed: 20030821

thin:
  # Normal pressures P of the thin Couette layer (Sec. V), one ramp job each.
  pressures: [20, 30, 40]
  # Pressure of the relaxation experiment (Sec. V.B); must be one of `pressures`.
  relax_pressure: 40
  # Per-pressure overrides of the preset's ramp, keyed P<pressure>, e.g.
  # ramp_overrides: {P40: {delta_step: 0.01}}
  ramp_overrides: {}

deep:
  # Table 1 of the paper, one row per deep-layer run.
  table: config/table1.tsv
  # Run ids to simulate (Table 1 runs or variants); null takes the preset's list.
  runs: null
  # Variants of Table 1 runs (run, base, overrides, what), for the sensitivity set.
  variants: config/deep_variants.tsv
  # Variant ids of the sensitivity set (compared with their bases in the report's
  # deep section; target `sensitivity`); null takes the preset's list, [] none.
  sensitivity: null

# Materials (docs/physics.md section 3). Give exactly one of e (restitution; gamma_n
# derived for the mean pair m_e = 1/2) or gamma_n (paper's convention).
material:
  thin: {mu: 0.5, e: 0.92, k_n: 2.0e+5, kt_over_kn: 0.3333333333333333, clamp_fn: true, polydispersity: 0.2}
  # The paper prints gamma_n = 16.7 with e = 0.82, which disagree; we follow e
  # (docs/physics.md section 3); set gamma_n: 16.7 instead of e to follow the other reading.
  deep: {mu: 0.3, e: 0.82, k_n: 2.0e+5, kt_over_kn: 0.3333333333333333, clamp_fn: true, polydispersity: 0.2}

# Constants of the continuum solve (rho_star, A, delta_star, q_exponent, mu_f;
# docs/physics.md section 7). Empty: the paper's calibration (grainflow.paper,
# CALIBRATION); a key given here solves with that value instead, e.g.
# theory: {mu_f: 10.0}. The claims always compare with the paper's numbers, and
# the paper's D per deep run (grainflow.paper.D_FIT) is solved beside our fitted D.
theory: {}
