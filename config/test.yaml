# Tiny configuration for the tests (tests/test_workflow.py): every rule runs, in about a
# minute on 2 cores. Not physics: N = 100 discs per particle, 2 samples. (N = 60 does not
# relax at phi = 0.80: the discs jam against the wall, PackingError for every seed.)
#   snakemake --configfile config/test.yaml --cores 2

physics:
  k_n: 1.0
  k_t: 1.0
  eta_n: 1.0
  eta_t: 1.0
  mu: 0.3
  F0_n: 5.0e-3
  F0_t: 5.0e-3
  spring_only: false
  bond_dashpots: true

packing:
  N: 100
  phi: 0.80
  u: 5.0e-3
  rest_length: created

samples: 2

criterion_ablation: true   # the other reading of eq. 1 in `all` too (8 more collisions)

collision:
  V: [0.01, 0.03]
  b: [0.0, 0.6]
  dt: 0.04
  t_max_D_over_V: 3.0
  sample_dt: 1.0
  quiet_D_over_V: 0.1
  quiet_min: 60.0
  settle_tolerance: 0.02
  gap: 2.0

fig1:
  V: 0.03
  b: 0.6
  sample: 0
  t_snapshot_d_over_V: 30.0

movies:
  frames: 4
  fps: 4
  dpi: 40

fig2:
  V: [0.01, 0.03]
  b: 0.0

shear:              # 4 particles of 160 discs (120 jams in the factory for some seeds), two rates, a short strain
  N: [160]
  M: 4
  samples: 1
  seed_base: 1000
  pressure: 5.0e-5
  phi_start: 0.7
  controls: [volume, pressure]
  pressure_target: volume_runs   # the pressure runs hold the volume runs' P_yy
  pressure_window: [0.01, 0.04]
  rates_log10: [-2.0, -2.5]
  strain_end: 0.05
  sample_strain: 0.005
  snapshot_strains: [0.0, 0.05]
  dt: 0.04
  compress_speed: 1.0e-3
  barostat_time: 20.0
  barostat_modulus: 1.0e-2
  settle_window: 20.0
  settle_tolerance: 0.2
  rest_kinetic: 1.0e-2
  settle_max_time: 4.0e3
  checkpoint_minutes: 5.0

fig5:
  N: 160
  rate_log10: -2.0
  sample: 0
  strains: [0.0, 0.05]

fig6:
  N: 160
  rates_log10: [-2.0, -2.5]
  smooth_strain: 0.01

regime:             # the target `regime` at the test's size: two pressures, two rates
  in_all: false
  grids:
    - {N: 160, P: [2.0e-5, 1.0e-4], rates_log10: [-2.0, -2.5], samples: 1, strain_end: 0.2}

sensitivity:        # the target `sensitivity` at the test's size: two variants and the default
  N: 200
  samples: 2
  b: 0.0
  V: [0.01, 0.02, 0.03, 0.05, 0.08]
  shear_N: 160
  shear_samples: 1
  rates_log10: [-2.5, -3.0]
  strain_end: 1.5
  variants:
    default: {}
    bond_springs: {physics: {bond_dashpots: false}}
    pressure: {control: pressure}
