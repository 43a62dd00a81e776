$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  config/config.yaml, the study's own settings: their shape and types. The values that
  go into a scene (pressures, materials, ramp overrides) are range-checked once, by the
  scene gate (grainflow.scenes.config); presets are validated by fidelity.schema.yaml
type: object
additionalProperties: false
properties:
  fidelity:
    type: string
    enum: [smoke, quick, paper]
    description: preset name, one of config/fidelity/*.yaml
  seed:
    type: integer
    minimum: 0
  thin:
    type: object
    additionalProperties: false
    properties:
      pressures:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number}
      relax_pressure: {type: number}
      ramp_overrides:
        type: object
        additionalProperties: false
        patternProperties:
          "^P[0-9]+(\\.[0-9]+)?$":
            $ref: "#/definitions/ramp_partial"
    required: [pressures, relax_pressure, ramp_overrides]
  deep:
    type: object
    additionalProperties: false
    properties:
      table: {type: string}
      runs:
        type: [array, "null"]
        items: {type: string, pattern: "^[A-Za-z0-9]+(_[A-Za-z0-9]+)*$"}
      variants: {type: [string, "null"], description: "the deep variants table (run, base, overrides, what)"}
      sensitivity:
        type: [array, "null"]
        uniqueItems: true
        items: {type: string, pattern: "^[A-Za-z0-9]+(_[A-Za-z0-9]+)*$"}
    required: [table, runs]
  material:
    type: object
    additionalProperties: false
    properties:
      thin: {$ref: "#/definitions/material"}
      deep: {$ref: "#/definitions/material"}
    required: [thin, deep]
  theory:
    type: object
    additionalProperties: false
    properties:
      rho_star: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      A: {type: number, exclusiveMinimum: 0}
      delta_star: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 2}
      q_exponent: {type: number, exclusiveMinimum: 0}
      mu_f: {type: number, exclusiveMinimum: 0}
required: [fidelity, seed, thin, deep, material, theory]
definitions:
  material:
    type: object
    additionalProperties: false
    properties:
      mu: {type: number}
      e: {type: number}
      gamma_n: {type: number}
      k_n: {type: number}
      kt_over_kn: {type: number}
      clamp_fn: {type: boolean}
      polydispersity: {type: number}
    required: [mu, k_n, kt_over_kn, clamp_fn, polydispersity]
  ramp_partial:
    type: object
    additionalProperties: false
    properties:
      delta_start: {type: number}
      delta_max: {type: number}
      delta_step: {type: number}
      delta_min: {type: number}
      settle_time: {type: number}
      sample_time: {type: number}
      sample_interval: {type: number}
      checkpoint_interval: {type: number}
