# Small default configuration: the whole study (Figs. 1-6, the threshold, the tables) at N = 500
# constituents per crushable particle, 3 samples; `snakemake --cores 2` runs it.
# Every key is described in workflow/schemas/config.schema.yaml (reduced units: d = 1,
# m = 1, k_n = 1). Write floats with a dot (5.0e-3, not 5e-3).

physics:            # contact and bond law: the paper's values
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
  N: 500            # paper: 10^4 (config/paper.yaml)
  phi: 0.80
  u: 5.0e-3
  rest_length: created

samples: 3          # sample s collides the packings of seeds 2s (A) and 2s+1 (B)

criterion_ablation: false   # true: `all` also runs the grid with the other reading of eq. 1

collision:
  V: [0.004, 0.006, 0.008, 0.010, 0.012, 0.015, 0.02, 0.032, 0.05, 0.08]   # brackets V_c ~ 1e-2 and the plateau
  b: [0.0, 0.3, 0.6]
  dt: 0.04
  t_max_D_over_V: 3.0
  sample_dt: 1.0
  quiet_D_over_V: 0.1
  quiet_min: 60.0
  settle_tolerance: 0.02
  gap: 2.0

fig1:               # snapshots of the run (V, b, sample) at t = 0 and t = 150 d/V
  V: 3.2e-2
  b: 0.6
  sample: 0
  t_snapshot_d_over_V: 150.0

movies:             # movie_collision (the Fig. 1 run), movie_shear (the Fig. 5 run)
  frames: 40
  fps: 8
  dpi: 80

fig2:
  V: [0.004, 0.008, 0.012, 0.02, 0.032]
  b: 0.0

shear:              # many-body shear (paper 3.2): M particles of N discs, Lees-Edwards
  N: [200]          # paper: [500, 1000]
  M: 20
  samples: 2        # sample s: particle seeds seed_base + sM ... + M - 1, placement seed s
  seed_base: 1000
  pressure: 5.0e-5   # particles press on each other; no bond breaks in the setup
  controls: [volume, pressure]
  rates_log10: [-2.5, -3.5, -4.5]
  strain_end: 1.0   # paper: 10 (config/paper.yaml)
  sample_strain: 0.005
  snapshot_strains: [0.0, 0.1, 0.25, 0.5, 1.0]  # fig_grain_stress: a grain before and after it fails
  dt: 0.04
  compress_speed: 1.0e-3
  barostat_time: 50.0
  barostat_modulus: 1.0e-2
  settle_window: 100.0
  settle_tolerance: 0.05
  rest_kinetic: 1.0e-3
  settle_max_time: 2.0e4
  checkpoint_minutes: 5.0

regime:             # shear at one normal stress at every rate (target `regime`): the load
  in_all: false     # number P D / F0_n = 0.19 and 0.77 at N = 200, from the shear setups
  grids:
    - {N: 200, P: [5.0e-5, 2.0e-4], rates_log10: [-2.5, -3.5], samples: 1, strain_end: 1.0}

grains:             # inside the grains: breaks.csv, precursors.csv, fig_breaks, fig_precursors,
                    # fig_grain_stress
  burst_window: 1.0   # breaks within this of each other are one burst [sqrt(m/k_n)]
  mass_loss: 0.1      # a grain fails when its largest piece first holds < 90 % of its mass
  window_strain: 0.2  # history followed before failure, shear [strain]
  window_D_over_V: 0.2  # and in collisions [D/V]
  lags: 21

fig5:               # snapshots of the run (N, rate, sample) at the strains
  N: 200
  rate_log10: -4.0
  sample: 0
  strains: [0.0, 1.0]

fig6:
  N: 200
  rates_log10: [-2.5, -3.5, -4.5]
  smooth_strain: 0.025
