# Small default configuration: the whole study (Figs. 1-4 and the threshold) at N = 500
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

packing:
  N: 500            # paper: 10^4 (config/paper.yaml)
  phi: 0.80
  u: 5.0e-3

samples: 3          # sample s collides the packings of seeds 2s (A) and 2s+1 (B)

collision:
  V: [0.004, 0.006, 0.008, 0.010, 0.012, 0.015, 0.02, 0.032, 0.05, 0.08]   # brackets V_c ~ 1e-2 and the plateau
  b: [0.0, 0.3, 0.6]
  dt: 0.04
  t_max_D_over_V: 3.0
  sample_dt: 1.0
  quiet_D_over_V: 0.1
  quiet_min: 60.0
  gap: 2.0

fig1:               # snapshots of the run (V, b, sample) at t = 0 and t = 150 d/V
  V: 3.2e-2
  b: 0.6
  sample: 0
  t_snapshot_d_over_V: 150.0

fig2:
  V: [0.004, 0.008, 0.012, 0.02, 0.032]
  b: 0.0
