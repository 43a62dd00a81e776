# LAMMPS reference numbers for the deep layer: an independent code's measurements,
# shown by the report's sensitivity table beside ours. They are not the paper's
# (those live in grainflow.paper and config/table1.tsv). One entry per LAMMPS run:
# compares_with names our run (a Table 1 run or a variant of config/deep_variants.tsv)
# set up the same way; values are [value, standard error] where an error was given.
source: >-
  Issue 13 ("An independent code agrees with our wide interface"): a LAMMPS run of
  P10V5 with the same contact law (e = 0.82, mu = 0.3, 5000 grains deposited under
  gravity, 400 time units at dt = 2e-4 with a check at 1e-4, window 100-400, rho
  sampled with stuck and older than 1.1 t_c, each grain's contacts spread over bins
  by its area fractions) gives -sigma_yx = 5.01 +- 0.03 with the plate's weight as
  the load (m = 500) and 5.06 +- 0.02 with a light plate (m = 100 plus the load as a
  force), against Table 1's 5.0; rho_inf = 0.96; interface width (rho/rho_inf from
  0.25 to 0.75) 10.7 +- 0.2 d and 10.2 +- 0.2 d, the same at both time steps. Its
  velocity profile was still drifting (the plate sank 1 d over 400 units).
runs:
  - label: LAMMPS P10V5, heavy plate (m = 500, its weight the load)
    compares_with: P10V5_heavy
    minus_sigma_yx: [5.01, 0.03]
    interface_width: [10.7, 0.2]
    rho_inf: 0.96
    steady: false
  - label: LAMMPS P10V5, light plate (m = 100, load as a force)
    compares_with: P10V5
    minus_sigma_yx: [5.06, 0.02]
    interface_width: [10.2, 0.2]
    rho_inf: 0.96
    steady: false
