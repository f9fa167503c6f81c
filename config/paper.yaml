# The paper's scale (Ishikawa & Takada, section 3.1): N = 10^4 constituents per crushable
# particle, 10 samples, speeds from well below to well above V_c ~ 1e-2.
#   snakemake --configfile config/paper.yaml -n        # the job count, on a laptop
#   snakemake --workflow-profile profiles/slurm --configfile config/paper.yaml
# Every key is described in workflow/schemas/config.schema.yaml.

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
  N: 10000
  phi: 0.80
  u: 5.0e-3
  rest_length: created

samples: 10

collision:
  V: [0.002, 0.003, 0.004, 0.006, 0.008, 0.010, 0.012, 0.015, 0.02, 0.032, 0.045, 0.06]
  b: [0.0, 0.3, 0.6]
  dt: 0.04
  t_max_D_over_V: 3.0
  sample_dt: 1.0
  quiet_D_over_V: 0.1
  quiet_min: 60.0
  settle_tolerance: 0.02
  gap: 2.0

fig1:               # the paper's Fig. 1: V* = 3.2e-2, b = 0.6 D, t = 0 and 150 d/V
  V: 3.2e-2
  b: 0.6
  sample: 0
  t_snapshot_d_over_V: 150.0

fig2:
  V: [0.002, 0.004, 0.008, 0.012, 0.02, 0.032, 0.06]
  b: 0.0

shear:              # the paper's section 3.2: 20 particles of 500 and 1000 discs, to strain 10
  N: [500, 1000]
  M: 20
  samples: 10
  seed_base: 1000
  pressure: 5.0e-5
  controls: [volume, pressure]
  rates_log10: [-2.5, -3.5, -4.5]
  strain_end: 10.0
  sample_strain: 0.01
  snapshot_strains: [0.0, 1.0, 5.0, 10.0]
  dt: 0.04
  compress_speed: 1.0e-3
  barostat_time: 50.0
  barostat_modulus: 1.0e-2
  settle_window: 100.0
  settle_tolerance: 0.05
  rest_kinetic: 1.0e-3
  settle_max_time: 4.0e4
  checkpoint_minutes: 30.0

fig5:               # the paper's Fig. 5: gamma_dot* = 1e-4, strains 0 and 10
  N: 1000
  rate_log10: -4.0
  sample: 0
  strains: [0.0, 10.0]

fig6:
  N: 1000
  rates_log10: [-2.5, -3.5, -4.5]
  smooth_strain: 0.1
