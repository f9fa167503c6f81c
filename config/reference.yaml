# The reference campaign: the largest subset of the paper's study that one 2-core machine
# runs in about two hours of both cores (measured: 2.2 h of CPU per core, 16 139 s in all;
# docs/reference/ holds its products and job times). Sized from the cost of one
# job of each kind on the engine at ~1.4e7 particle-steps/s per thread with the observation:
# a b = 0 collision of two N = 10^4 particles lasts to t_max (the bodies stay in contact),
# 1 D/V, 6-20 min at V = 0.032 ... 0.004; the Fig. 1 case, to 150 d/V, 3 min; a shear run of
# 20 particles of N = 500 to strain 10 costs 2 min at 10^-2.5, 10 min at 10^-3.5, 30 min at
# 10^-4 and 100 min at 10^-4.5 on one thread (the critical path). Run it in pieces by
# target, e.g.
#   snakemake --cores 2 --configfile config/reference.yaml fig6
# or all of it (everything but the movies):
#   snakemake --cores 2 --configfile config/reference.yaml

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
  N: 10000          # the paper's size
  phi: 0.80
  u: 5.0e-3
  rest_length: created

samples: 2          # two pairs of N = 10^4 particles (the paper: 10)

criterion_ablation: false

collision:          # b = 0, densely around the paper's V_c ~ 1e-2
  V: [0.004, 0.006, 0.008, 0.010, 0.012, 0.016, 0.024, 0.032]
  b: [0.0]
  dt: 0.04
  t_max_D_over_V: 1.0   # at N = 10^4 the bodies stick; their bonds have stopped breaking
                        # by ~0.6 D/V (99.6 % of the breaks of the Fig. 1 case happen
                        # before 1 D/V), so a run that has not settled by 1 D/V stops there
  sample_dt: 1.0
  quiet_D_over_V: 0.1
  quiet_min: 60.0
  settle_tolerance: 0.02
  gap: 2.0

fig1:               # the paper's Fig. 1 (off the b = 0 grid: a run of its own)
  V: 3.2e-2
  b: 0.6
  sample: 0
  t_snapshot_d_over_V: 150.0

movies:             # not in `all` here: each would repeat an N = 10^4 or a strain-10 run
  in_all: false
  frames: 40
  fps: 8
  dpi: 80

fig2:
  V: [0.004, 0.008, 0.012, 0.024, 0.032]
  b: 0.0

threshold_n:        # the threshold against N on the same speeds (N = 10^4 from the grid)
  N: [500, 2000]
  samples: 3
  b: 0.0

shear:              # Figs. 5 and 6: 20 particles of N = 500 to strain 10, one sample
  N: [500]
  M: 20
  samples: 1
  seed_base: 1000
  pressure: 5.0e-5
  controls: [volume, pressure]
  rates_log10: [-2.5, -3.5, -4.5]
  strain_end: 10.0
  sample_strain: 0.01
  snapshot_strains: [0.0, 1.0, 10.0]
  dt: 0.04
  compress_speed: 1.0e-3
  barostat_time: 50.0
  barostat_modulus: 1.0e-2
  settle_window: 100.0
  settle_tolerance: 0.05
  rest_kinetic: 1.0e-3
  settle_max_time: 4.0e4
  checkpoint_minutes: 10.0

fig5:               # the paper's Fig. 5 rate
  N: 500
  rate_log10: -4.0
  sample: 0
  strains: [0.0, 10.0]

fig6:
  N: 500
  rates_log10: [-2.5, -3.5, -4.5]
  smooth_strain: 0.1

convergence:        # the time step: the same 5 samples of N = 500 at three dt
  N: 500
  samples: 5
  b: 0.0
  dt: [0.04, 0.02, 0.01]
  V: [0.004, 0.006, 0.008, 0.010, 0.012, 0.016, 0.024, 0.032]
  t_max_D_over_V: 3.0   # runs that end: e needs them

sensitivity:        # the silent choices at the paper's scale of the threshold (target
  N: 2000           # `sensitivity`, not in `all`): roughly 8 h of one core, most of it the
  samples: 3        # seven shear runs at 10^-4.5 (47 min each), then the 120 collisions
  b: 0.0            # of N = 2000
  V: [0.004, 0.006, 0.008, 0.010, 0.012, 0.016, 0.024, 0.032]
  shear_N: 200
  shear_samples: 1
  rates_log10: [-2.5, -3.5, -4.5]
  strain_end: 3.0
