# The reference campaign: the paper's study at its own scale on the engine and analysis
# of this code: collisions of two N = 10^4 particles at the three impact parameters of
# Figs. 2-4 on ten speeds (0.002 to 0.032), five pairs of particles, to 3 D/V; the
# threshold against N (500, 2000); the time-step study; shear of 20 particles of N = 500
# (three samples per rate at fixed volume, one at the fixed normal stress the
# volume-controlled runs have over strain 0.2-1) and of N = 1000 (one sample of each
# control) to strain 10 at the paper's three rates, and Fig. 5's run at 10^-4; the regime
# study (shear at one normal stress at every rate, section regime). docs/reference/
# holds its products, the job times and the campaign's state (progress.csv: what is in
# the store, what is left). Every job resumes or restarts by itself; run it in pieces by
# target over several sittings, e.g.
#   snakemake --cores 2 --configfile config/reference.yaml regime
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

samples: 5          # five pairs of N = 10^4 particles (the paper: 10)

criterion_ablation: false

collision:          # densely around the paper's V_c ~ 1e-2, the paper's three b
  V: [0.002, 0.003, 0.004, 0.006, 0.008, 0.010, 0.012, 0.016, 0.024, 0.032]
  b: [0.0, 0.3, 0.6]
  dt: 0.04
  t_max_D_over_V: 3.0   # at N = 10^4 the bodies stick; their bonds have stopped breaking
                        # by ~0.6 D/V (99.6 % of the breaks of the Fig. 1 case happen
                        # before 1 D/V), so a run that has not settled by 1 D/V stops there
  sample_dt: 1.0
  quiet_D_over_V: 0.1
  quiet_min: 60.0
  settle_tolerance: 0.02
  gap: 2.0

fig1:               # the paper's Fig. 1 (sample 0 of the grid's V = 0.032, b = 0.6 run,
                    # which runs on to the snapshot time)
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
  b: [0.0, 0.3, 0.6]

threshold_n:        # the threshold against N on the same speeds (N = 10^4 from the grid)
  N: [500, 2000]
  samples: 3
  b: 0.0

shear:              # Figs. 5 and 6: 20 particles of N = 500 and 1000 to strain 10
  N: [500, 1000]
  M: 20
  samples: 1        # per (N, control, rate), but for N = 500 at fixed volume:
  samples_by: [{N: 500, control: volume, samples: 3}]
  seed_base: 1000
  pressure: 5.0e-5  # of the setups
  controls: [volume, pressure]
  pressure_target: volume_runs   # P_yy of the volume-controlled runs over strain 0.2-1
  pressure_window: [0.2, 1.0]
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

regime:             # shear at one normal stress at every rate, from the shear setups (P 5e-5)
  in_all: true
  grids:
    # Fig. 6 at one pressure: where the fastest rate's matched run stayed dense
    # (P D / F0_n = 3.3), and near the slower rates' matched pressures (0.52)
    - {N: 500, P: [5.5e-4], rates_log10: [-2.5, -3.5, -4.5], samples: 3, strain_end: 10.0}
    - {N: 500, P: [8.5e-5], rates_log10: [-3.5, -4.5], samples: 3, strain_end: 10.0}
    # the map: P D / F0_n = 0.05, 0.19, 0.77, 3.1 at N = 200 (D = 19.2 d) and a slower
    # rate at the highest pressure, where I is smallest
    - {N: 200, P: [1.3e-5, 5.0e-5, 2.0e-4, 8.0e-4], rates_log10: [-2.5, -3.5, -4.5],
       samples: 2, strain_end: 5.0}
    - {N: 200, P: [8.0e-4], rates_log10: [-5.5], samples: 1, strain_end: 5.0}

fig5:               # the paper's Fig. 5 rate
  N: 500
  rate_log10: -4.0
  sample: 0
  strains: [0.0, 10.0]

fig6:
  N: [500, 1000]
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
