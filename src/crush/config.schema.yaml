$schema: "https://json-schema.org/draft/2020-12/schema"
title: crush workflow configuration
description: >
  The science of a run: physics parameters (docs/model.md, paper values as defaults),
  the crushable-particle factory, the collision grid and the figure selections. Units are
  the model's reduced units: d = 1, m = 1, k_n = 1 (time sqrt(m/k_n), speed d sqrt(k_n/m),
  force k_n d). Threads, resources and output folders are not configuration: they come
  from the command line or a profile. Numbers in YAML need a dot to be read as floats
  (write 5.0e-3, not 5e-3); the workflow also converts such strings when the schema
  expects a number.
type: object
additionalProperties: false
properties:
  physics:
    description: Contact and bond law (paper section 2; crush.params.ContactLaw).
    type: object
    additionalProperties: false
    default: {}
    properties:
      k_n:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: normal spring constant [k_n] (the unit of stiffness)
      k_t:
        type: number
        minimum: 0
        default: 1.0
        description: tangential spring constant [k_n]
      eta_n:
        type: number
        minimum: 0
        default: 1.0
        description: normal dashpot coefficient [sqrt(m k_n)]
      eta_t:
        type: number
        minimum: 0
        default: 1.0
        description: tangential dashpot coefficient [sqrt(m k_n)]
      mu:
        type: number
        minimum: 0
        default: 0.3
        description: Coulomb friction coefficient of contacts [1]
      F0_n:
        type: number
        exclusiveMinimum: 0
        default: 5.0e-3
        description: bond strength in tension, eq. 1 [k_n d]
      F0_t:
        type: number
        exclusiveMinimum: 0
        default: 5.0e-3
        description: bond strength in shear, eq. 1 [k_n d]
      spring_only:
        type: boolean
        default: false
        description: >
          test eq. 1 on the spring forces alone instead of spring + dashpot (false is
          the paper's reading)
      bond_dashpots:
        type: boolean
        default: true
        description: >
          intact bonds carry the dashpots eta_n, eta_t as contacts do (true: the paper
          gives one set of coefficients) or their springs alone (false; contacts keep
          their dashpots)
  packing:
    description: The crushable-particle factory (place, relax, bond detection).
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        type: integer
        minimum: 100
        multipleOf: 2
        default: 500
        description: >
          constituent discs per crushable particle, even (N/2 of diameter d, N/2 of 1.4 d);
          the paper's collisions use 10^4
      phi:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.9
        default: 0.80
        description: area fraction of the discs in the confining circle of diameter D [1]
      u:
        type: number
        exclusiveMinimum: 0
        default: 5.0e-3
        description: >
          bond factor, bonds join pairs with |r_ij| <= (1 + u) d_ij [1]; > 0, since at u = 0
          only pairs exactly at contact would bond
      rest_length:
        enum: [created, contact]
        default: created
        description: >
          rest length of a new bond: its length at creation (created: a fresh particle is
          force free) or d_ij (contact: a bond with a gap u d_ij starts at tension
          k_n u d_ij, up to F0_n at the defaults)
  samples:
    type: integer
    minimum: 1
    default: 3
    description: >
      independent samples per (V, b); sample s collides the packings of seeds 2s (body A)
      and 2s + 1 (body B), so 2 * samples packings are made (the paper uses 10)
  threshold_n:
    description: >
      The threshold against the particle size: collisions at impact parameter b on the
      collision grid's speeds for each N listed here besides packing.N (whose runs come
      from the grid), each particle made by the factory in one job; table
      results/tables/threshold_n.csv and figure fig_vc_n (in `all` when N is not empty).
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        type: array
        uniqueItems: true
        items:
          type: integer
          minimum: 100
          multipleOf: 2
        default: []
        description: constituent discs per particle besides packing.N (empty for none)
      samples:
        type: integer
        minimum: 1
        default: 3
        description: samples per (N, V); sample s collides the particles of seeds 2s, 2s + 1
      b:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.0
        description: impact parameter [D], one of collision.b
  convergence:
    description: >
      The time-step convergence of the collision results: b collisions of particles of N
      discs at the speeds V for every dt, the same samples (seeds) at each dt; table
      results/tables/convergence.csv (target `convergence`, not in `all`).
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        type: integer
        minimum: 100
        multipleOf: 2
        default: 500
        description: constituent discs per particle
      samples:
        type: integer
        minimum: 2
        default: 5
        description: >
          samples per (dt, V), sample s colliding the particles of seeds 2s, 2s + 1; at
          least two, so that a difference between time steps can be set against the
          spread between samples
      b:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.0
        description: impact parameter [D]
      dt:
        type: array
        minItems: 2
        uniqueItems: true
        items:
          type: number
          exclusiveMinimum: 0
        default: [0.04, 0.02, 0.01]
        description: time steps [sqrt(m/k_n)], compared with the smallest
      V:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          exclusiveMinimum: 0
        default: [0.004, 0.006, 0.008, 0.010, 0.012, 0.016, 0.024, 0.032]
        description: relative speeds [d sqrt(k_n/m)]
      t_max_D_over_V:
        type: number
        exclusiveMinimum: 0
        default: 3.0
        description: >
          longest run [D/V] (the collision section's own may be shorter where large
          particles make long runs dear; the time step's effect on e needs runs that end)
  criterion_ablation:
    type: boolean
    default: false
    description: >
      also run the collision grid with the other reading of eq. 1 (physics.spring_only
      negated; runs under results/ablation/) and put the comparison of the two readings
      (results/tables/criterion.csv, results/figures/fig3_criterion.png) in `all`; the
      target `ablation` makes it either way
  collision:
    description: The two-body collision grid and run control (paper section 3.1).
    type: object
    additionalProperties: false
    default: {}
    properties:
      V:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          exclusiveMinimum: 0
        default: [0.004, 0.006, 0.008, 0.010, 0.012, 0.015, 0.02, 0.032]
        description: relative speeds V* of the centres of mass [d sqrt(k_n/m)]
      b:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          minimum: 0
          exclusiveMaximum: 1
        default: [0.0, 0.3, 0.6]
        description: impact parameters b in units of the particle diameter D [D], in [0, 1)
      dt:
        type: number
        exclusiveMinimum: 0
        default: 0.04
        description: >
          time step [sqrt(m/k_n)]; must lie below the engine's stability limit for the
          physics (crush.params.stable_dt_limit, 0.083 for the paper's law)
      t_max_D_over_V:
        type: number
        exclusiveMinimum: 0
        default: 3.0
        description: >
          longest run, in units of D/V (a run ends earlier once its largest fragments have
          separated or settled over the end window; see quiet_D_over_V)
      sample_dt:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: cadence of the recorded time series [sqrt(m/k_n)]
      quiet_D_over_V:
        type: number
        exclusiveMinimum: 0
        default: 0.1
        description: >
          the end window [D/V]: a run ends once, over this long, no bond has broken and the
          bodies' largest fragments have either not touched and move apart (separated) or
          touch with a steady relative normal velocity (settled)
      quiet_min:
        type: number
        minimum: 0
        default: 60.0
        description: >
          the end window is at least this long [sqrt(m/k_n)] (about 20 contact durations
          of two small discs)
      settle_tolerance:
        type: number
        exclusiveMinimum: 0
        default: 0.02
        description: >
          a contact has settled when the largest fragments' relative normal velocity stays
          within this many V of its mean over the end window [V]
      gap:
        type: number
        minimum: 0
        default: 2.0
        description: initial gap between the particles' rims along x [d]
      checkpoint_minutes:
        type: number
        exclusiveMinimum: 0
        default: 10.0
        description: >
          wall time between checkpoints of a collision run [min] (run control, not a
          param of the runs: changing it reruns nothing); an interrupted run resumes from
          its last checkpoint and ends bitwise as if it had not stopped
  fig1:
    description: >
      Fig. 1, snapshots of one collision run at t = 0 and t = t_snapshot_d_over_V d/V; that
      run records these snapshots, and its t_max is extended to cover them. On the
      collision grid it is the grid's run; off the grid, a run of its own.
    type: object
    additionalProperties: false
    default: {}
    properties:
      V:
        type: number
        exclusiveMinimum: 0
        default: 3.2e-2
        description: relative speed V* of the run [d sqrt(k_n/m)]
      b:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.6
        description: impact parameter of the run [D]
      sample:
        type: integer
        minimum: 0
        default: 0
        description: sample of the run, below samples
      t_snapshot_d_over_V:
        type: number
        exclusiveMinimum: 0
        default: 150.0
        description: time of the second snapshot in units of d/V (the paper's 150 d/V)
  movies:
    description: >
      Animations of the Fig. 1 collision (movie_collision, from t = 0 to the Fig. 1 time)
      and of the Fig. 5 shear run (movie_shear, over the whole run), discs to scale and
      coloured by fragment; each from a run of its own that records the frames.
    type: object
    additionalProperties: false
    default: {}
    properties:
      in_all:
        type: boolean
        default: true
        description: >
          the movies are part of `all` (false for a costly configuration: each movie
          repeats a run of its figure with more snapshots; the targets still make them)
      frames:
        type: integer
        minimum: 2
        maximum: 400
        default: 40
        description: frames of each movie, evenly spaced in time
      fps:
        type: integer
        minimum: 1
        maximum: 60
        default: 8
        description: frames per second of the GIF
      dpi:
        type: integer
        minimum: 30
        maximum: 300
        default: 80
        description: resolution of the frames [dots per inch of a 5.5-inch-wide figure]
  fig2:
    description: Fig. 2, N_bond(t)/N against t* for several V* at one b (mean over samples).
    type: object
    additionalProperties: false
    default: {}
    properties:
      V:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          exclusiveMinimum: 0
        default: [0.004, 0.008, 0.012, 0.02, 0.032]
        description: speeds to plot [d sqrt(k_n/m)], each one of collision.V
      b:
        anyOf:
          - type: number
            minimum: 0
            exclusiveMaximum: 1
          - type: array
            minItems: 1
            uniqueItems: true
            items:
              type: number
              minimum: 0
              exclusiveMaximum: 1
        default: 0.0
        description: impact parameter [D], one of collision.b or a list of them (one panel per b)
  shear:
    description: >
      Many crushable particles under simple shear with Lees-Edwards boundaries (paper
      section 3.2; crush.shear). One setup per (N, sample): M particles from the factory,
      pressed to shear.pressure and settled until at rest; one run per (N, control,
      rate, sample).
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        x-used-by: [grid]
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: integer
          minimum: 100
          multipleOf: 2
        default: [200]
        description: >
          constituent discs per crushable particle (the paper: 500 and 1000); below ~150
          the factory's relaxation at phi = 0.80 jams for some seeds (PackingError)
      M:
        x-used-by: [shear_setup]
        type: integer
        minimum: 2
        default: 20
        description: crushable particles in the box (the paper's 20)
      samples:
        x-used-by: [grid]
        type: integer
        minimum: 1
        default: 2
        description: >
          independent samples per (N, control, rate) unless shear.samples_by says
          otherwise; sample s is built from the particles of seeds seed_base + s M ...
          seed_base + s M + M - 1 and placed with seed s (the volume-controlled and the
          pressure-controlled run of a sample start from the same setup)
      seed_base:
        x-used-by: [grid]
        type: integer
        minimum: 0
        default: 1000
        description: first particle seed of the shear runs (their particles are made apart from the collisions')
      pressure:
        x-used-by: [shear_setup, shear_run]
        type: number
        exclusiveMinimum: 0
        default: 5.0e-5
        description: >
          pressure the setup presses the particles to, and the normal stress P_yy that a
          pressure-controlled run holds [k_n]. The paper gives neither this nor a packing
          fraction. At 5e-5 (M = 20, N = 200) the particles press on each other with
          contact forces well below the bond strength and no bond breaks in the setup
          (docs/model.md, section 7)
      phi_start:
        x-used-by: [shear_setup]
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.8
        description: >
          macroscopic fraction of the random placement that the setup compresses from [1];
          a few particles in a small box may not fit at 0.8 (a SetupError says so)
      controls:
        x-used-by: [grid]
        type: array
        minItems: 1
        uniqueItems: true
        items:
          enum: [volume, pressure]
        default: [volume, pressure]
        description: >
          what a run holds: the box of the setup (volume) or the normal stress P_yy
          (pressure; at shear.pressure or as shear.pressure_target says), the box height
          following it; one run per control
      samples_by:
        x-used-by: [grid]
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [N, control, samples]
          properties:
            N:
              type: integer
            control:
              enum: [volume, pressure]
            samples:
              type: integer
              minimum: 0
        description: >
          samples per rate of one (N, control) where they differ from shear.samples, e.g.
          `[{N: 500, control: volume, samples: 3}, {N: 1000, control: pressure, samples:
          1}]` (0 leaves that N and control out); N one of shear.N, control one of
          shear.controls, each pair at most once. A setup is made for every sample that
          a run of its N uses
      pressure_target:
        x-used-by: [pressure_run]
        enum: [setup, volume_runs]
        default: setup
        description: >
          the normal stress P_yy a pressure-controlled run holds: shear.pressure, the
          setup's (setup), or that of the volume-controlled runs at the same N and rate,
          their mean over the strain window shear.pressure_window (volume_runs: every such
          run, or its head where the window ends before shear.strain_end, is an input of the
          pressure-controlled one, which starts once they have passed the window; the
          two controls then differ in what the box may do, not in how hard the particles
          are pressed; needs volume in shear.controls and shear.strain_end at or past the
          window's end)
      pressure_window:
        x-used-by: [pressure_run]
        type: array
        minItems: 2
        maxItems: 2
        items:
          type: number
          minimum: 0
        default: [0.2, 1.0]
        description: >
          strain window [1] over which pressure_target volume_runs averages the
          volume-controlled runs' P_yy: after the start's transient, before the stress has had
          time to drift (the early window of the sensitivity study's flatness)
      barostat_time:
        x-used-by: [shear_setup, shear_run]
        type: number
        exclusiveMinimum: 0
        default: 50.0
        description: >
          relaxation time tau_p of the pressure control [sqrt(m/k_n)]: longer than a
          collision between two particles (~40), shorter than a unit of strain at the
          fastest rate (316 at 10^-2.5); the box strain rate is (P - P_target) /
          (barostat_modulus tau_p)
      barostat_modulus:
        x-used-by: [shear_setup, shear_run]
        type: number
        exclusiveMinimum: 0
        default: 1.0e-2
        description: >
          stiffness scale K of the pressure control [k_n], of the order of the response of
          these packings to a change of area dP/d(ln A) (docs/model.md, section 7: with
          K = k_n the setup stayed at half its target pressure after 2e4 time units)
      settle_window:
        x-used-by: [shear_setup]
        type: number
        exclusiveMinimum: 0
        default: 100.0
        description: >
          window over which the setup's settling averages the pressure [sqrt(m/k_n)];
          at rest = two windows in a row within settle_tolerance of the pressure and a
          kinetic energy below rest_kinetic P L^2
      settle_tolerance:
        x-used-by: [shear_setup]
        type: number
        exclusiveMinimum: 0
        default: 0.05
        description: relative tolerance of the settled mean pressure [1]
      rest_kinetic:
        x-used-by: [shear_setup]
        type: number
        exclusiveMinimum: 0
        default: 1.0e-3
        description: >
          largest kinetic energy of a setup at rest, as a fraction of P L^2 (the kinetic
          stress against the pressure) [1]
      settle_max_time:
        x-used-by: [shear_setup]
        type: number
        exclusiveMinimum: 0
        default: 20000.0
        description: >
          settling time after which a setup not at rest is an error [sqrt(m/k_n)]
      rates_log10:
        x-used-by: [grid]
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          minimum: -8
          maximum: -1
        default: [-2.5, -3.5, -4.5]
        description: shear rates as log10(gamma_dot*) (the paper's 10^-2.5, 10^-3.5, 10^-4.5)
      strain_end:
        x-used-by: [shear_run]
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: strain gamma_dot t at which a run ends [1] (the paper goes to 10)
      sample_strain:
        x-used-by: [shear_run]
        type: number
        exclusiveMinimum: 0
        default: 0.005
        description: strain between two samples of the time series [1]
      snapshot_strains:
        x-used-by: [shear_run]
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          minimum: 0
        default: [0.0, 1.0]
        description: strains at which every run records positions and fragment labels [1]
      ramp_strain:
        x-used-by: [shear_run]
        type: number
        minimum: 0
        default: 0.0
        description: >
          start of a run [1]: 0, impulsive (the particles start on the profile of the full
          rate); > 0, the rate of the box and of the particles' profile rises together in
          50 equal steps to gamma_dot over the time ramp_strain / gamma_dot (the box has
          then sheared by about ramp_strain / 2)
      dt:
        x-used-by: [shear_setup, shear_run]
        type: number
        exclusiveMinimum: 0
        default: 0.04
        description: time step [sqrt(m/k_n)], below crush.params.stable_dt_limit
      compress_speed:
        x-used-by: [shear_setup]
        type: number
        exclusiveMinimum: 0
        default: 1.0e-3
        description: >
          speed at which neighbouring centres approach in the setup's compression
          [d sqrt(k_n/m)], well below the breakage threshold V_c ~ 1e-2
      checkpoint_minutes:
        x-used-by: [control]
        type: number
        exclusiveMinimum: 0
        default: 5.0
        description: >
          wall time between checkpoints of a shear run [min]; an interrupted run resumes
          from its last checkpoint and ends bitwise as if it had not stopped
  regime:
    description: >
      Shear at a set normal stress (crush.regime; target `regime`, not in `all` unless
      in_all): every run of a grid holds the same P_yy at every rate, so that what the
      rates change is the rate alone, and the grids together map the inertial number
      I = gamma_dot D sqrt(rho/P) against the load number P D / F0_n. A run starts from
      the shear setup of its N and sample (pressed to shear.pressure, the runs of the
      shear section's own), holds P_yy at its grid's pressure under the pressure control of
      the shear section (barostat_time, barostat_modulus) and otherwise runs as the shear
      section says (dt, sample_strain, ramp_strain); table results/tables/regime.csv and
      figures results/figures/fig6_regime.png and regime_map.png.
    type: object
    additionalProperties: false
    default: {}
    properties:
      in_all:
        type: boolean
        default: false
        description: also make the regime study's table and figures in target `all`
      grids:
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [N, P, rates_log10, samples, strain_end]
          properties:
            N:
              type: integer
              minimum: 100
              multipleOf: 2
              description: constituent discs per crushable particle
            P:
              type: array
              minItems: 1
              uniqueItems: true
              items:
                type: number
                exclusiveMinimum: 0
              description: normal stresses P_yy the runs hold [k_n], one run per rate each
            rates_log10:
              type: array
              minItems: 1
              uniqueItems: true
              items:
                type: number
                minimum: -8
                maximum: -1
              description: shear rates as log10(gamma_dot*)
            samples:
              type: integer
              minimum: 1
              description: >
                samples per (P, rate): sample s starts from the shear setup of sample s
                (the particles of seeds shear.seed_base + s M ...)
            strain_end:
              type: number
              exclusiveMinimum: 0
              description: strain gamma_dot t at which a run ends [1]
        description: >
          the runs, a grid each: every P of the grid at every rate of it, its samples, to
          its strain_end, e.g. `[{N: 500, P: [5.5e-4], rates_log10: [-2.5, -3.5, -4.5],
          samples: 3, strain_end: 10.0}]`; a (N, P, rate) in two grids is refused
      flatness_windows:
        type: array
        minItems: 1
        maxItems: 4
        items:
          type: array
          minItems: 2
          maxItems: 2
          items:
            type: array
            minItems: 2
            maxItems: 2
            items:
              type: number
              minimum: 0
              maximum: 1
        default: [[[0.2, 0.4], [0.8, 1.0]], [[0.3, 0.5], [0.6, 1.0]]]
        description: >
          the (early, late) strain windows of the flatness, the late shear stress over the
          early one, as fractions of a run's strain_end (the first pair is the table's
          flatness, the others are shown beside it): both after the start's transient,
          which at a set pressure includes the barostat's move from the setup's pressure
          (for strain 10: 2-4 against 8-10, and 3-5 against 6-10)
  sensitivity:
    description: >
      The sensitivity of the threshold (Fig. 3) and of the shear stress (Fig. 6) to the
      choices the paper leaves open (crush.sensitivity; target `sensitivity`, not in
      `all`): every variant is this configuration with the keys of its entry changed, run
      on the same seeds as the default; table results/tables/sensitivity.csv and figure
      results/figures/sensitivity.png.
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        type: integer
        minimum: 100
        multipleOf: 2
        default: 500
        description: constituents per particle of the collisions (2000 in config/reference.yaml)
      samples:
        type: integer
        minimum: 2
        default: 3
        description: collision samples per speed (sample s collides seeds 2s and 2s + 1)
      b:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.0
        description: impact parameter of the collisions [D]
      V:
        type: array
        minItems: 5
        uniqueItems: true
        items:
          type: number
          exclusiveMinimum: 0
        default: [0.004, 0.006, 0.008, 0.010, 0.012, 0.016, 0.024, 0.032]
        description: collision speeds [d sqrt(k_n/m)], the reference campaign's grid
      shear_N:
        type: integer
        minimum: 100
        multipleOf: 2
        default: 200
        description: constituents per particle of the shear runs
      shear_samples:
        type: integer
        minimum: 1
        default: 1
        description: shear samples per rate (the shear section's seeds)
      rates_log10:
        type: array
        minItems: 2
        uniqueItems: true
        items:
          type: number
          minimum: -8
          maximum: -1
        default: [-2.5, -3.5]
        description: >
          shear rates as log10(gamma_dot*); the first two of the paper's three by default
          (a run at 10^-4.5 to strain 3 takes about 47 min of one core at N = 200)
      strain_end:
        type: number
        minimum: 1.5
        default: 3.0
        description: strain at which the shear runs end [1] (the flatness compares its last third with strain 0.2-1)
      variants:
        type: object
        minProperties: 1
        default:
          default: {}
          spring_only: {physics: {spring_only: true}}
          bond_springs: {physics: {bond_dashpots: false}}
          rest_contact: {packing: {rest_length: contact}}
          dt_0.02: {collision: {dt: 0.02}}
          pressure: {control: pressure}
          pressure_K1e-3: {control: pressure, shear: {barostat_modulus: 1.0e-3}}
          ramped: {shear: {ramp_strain: 0.2}}
        description: >
          name -> changes: keys of the physics, packing, collision and shear sections (as
          in this file) and control (volume or pressure, the shear's; default the first
          of shear.controls). `default` (no change) is the reference of the others. More
          in the same form, e.g. `pressure_2e-5: {control: pressure, shear: {pressure:
          2.0e-5}}` (the target pressure) or `{shear: {dt: 0.02}}` (the shear's step)
        propertyNames:
          pattern: "^[A-Za-z0-9_.+-]+$"
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            physics: {type: object}
            packing: {type: object}
            collision: {type: object}
            shear: {type: object}
            control: {enum: [volume, pressure]}
  fig5:
    description: >
      Fig. 5, snapshots of one shear run coloured by fragment; the rate may lie outside
      shear.rates_log10 (the paper's Fig. 5 is at 1e-4), and the strains must be among
      shear.snapshot_strains.
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        type: integer
        default: 200
        description: constituents per particle of the run, one of shear.N
      rate_log10:
        type: number
        minimum: -8
        maximum: -1
        default: -4.0
        description: log10(gamma_dot*) of the run
      sample:
        type: integer
        minimum: 0
        default: 0
        description: sample of the run, below shear.samples
      control:
        enum: [volume, pressure]
        default: volume
        description: control of the run, one of shear.controls
      strains:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          minimum: 0
        default: [0.0, 1.0]
        description: strains of the panels [1], each one of shear.snapshot_strains
  fig6:
    description: Fig. 6, shear stress against mean fragment size for several rates (mean over samples).
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        anyOf:
          - type: integer
          - type: array
            minItems: 1
            uniqueItems: true
            items:
              type: integer
        default: 200
        description: >
          constituents per particle, one of shear.N or a list of them (one line style
          per N)
      rates_log10:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: number
          minimum: -8
          maximum: -1
        default: [-2.5, -3.5, -4.5]
        description: rates to plot as log10(gamma_dot*), each one of shear.rates_log10
      smooth_strain:
        type: number
        exclusiveMinimum: 0
        default: 0.025
        description: width of the running mean applied to the stress before plotting [1]
  grains:
    description: >
      Inside the grains: the catalogue of breaks (modes, bursts), precursors of a grain's
      failure, and the stress pictures (tables breaks.csv, precursors.csv; figures
      fig_breaks, fig_precursors, fig_grain_stress).
    type: object
    additionalProperties: false
    default: {}
    properties:
      burst_window:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: >
          breaks closer in time than this belong to one burst [sqrt(m/k_n)]: the time
          sound takes to cross one disc (c ~ d sqrt(k_n/m)), so that a crack running
          from bond to bond is one burst and breaks that cannot have caused each other
          are not
      mass_loss:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.1
        description: >
          a grain fails when its largest piece first holds less than 1 - mass_loss of
          its mass [1]
      window_strain:
        type: number
        exclusiveMinimum: 0
        default: 0.2
        description: window of strain before a grain's failure in which its history is followed (shear) [1]
      window_D_over_V:
        type: number
        exclusiveMinimum: 0
        default: 0.2
        description: window before a body's failure in which its history is followed (collisions) [D/V]
      lags:
        type: integer
        minimum: 3
        default: 21
        description: points of the lag grid over each window
