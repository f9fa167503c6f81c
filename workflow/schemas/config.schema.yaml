$schema: "https://json-schema.org/draft/2020-12/schema"
title: crush workflow configuration
description: >
  The science of a run: physics parameters (shared/MODEL.md, paper values as defaults),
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
  packing:
    description: The crushable-particle factory (place, relax, bond detection).
    type: object
    additionalProperties: false
    default: {}
    properties:
      N:
        type: integer
        minimum: 2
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
        minimum: 0
        default: 5.0e-3
        description: bond factor, bonds join pairs with |r_ij| <= (1 + u) d_ij [1]
  samples:
    type: integer
    minimum: 1
    default: 3
    description: >
      independent samples per (V, b); sample s collides the packings of seeds 2s (body A)
      and 2s + 1 (body B), so 2 * samples packings are made (the paper uses 10)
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
          longest run, in units of D/V (a run ends earlier once the bodies have separated
          and nothing has changed for the quiet time)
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
          a run ends after this long without inter-body contact or bond breakage, after the
          bodies have touched [D/V]
      quiet_min:
        type: number
        minimum: 0
        default: 60.0
        description: >
          the quiet time is at least this long [sqrt(m/k_n)] (about 20 contact durations
          of two small discs)
      gap:
        type: number
        minimum: 0
        default: 2.0
        description: initial gap between the particles' rims along x [d]
  fig1:
    description: >
      Fig. 1, snapshots of one collision run at t = 0 and t = t_snapshot_d_over_V d/V; that
      run (which must be on the collision grid) also records these snapshots, and its t_max
      is extended to cover them.
    type: object
    additionalProperties: false
    default: {}
    properties:
      V:
        type: number
        exclusiveMinimum: 0
        default: 3.2e-2
        description: relative speed V* of the run [d sqrt(k_n/m)], one of collision.V
      b:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.6
        description: impact parameter of the run [D], one of collision.b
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
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.0
        description: impact parameter [D], one of collision.b
