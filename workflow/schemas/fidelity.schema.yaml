$schema: "https://json-schema.org/draft/2020-12/schema"
description: a fidelity preset, config/fidelity/NAME.yaml
type: object
additionalProperties: false
properties:
  name: {type: string}
  description: {type: string}
  basis:
    description: >-
      setting label (e.g. engine.dt, thin.ramp.sample_time) -> the measurement it
      comes from (study knob, preset, date, commit, the numbers); shown beside the
      study's recommendation in the report
    type: object
    additionalProperties: {type: string}
  engine:
    type: object
    additionalProperties: false
    properties:
      integrator: {type: string, enum: [verlet, gear]}
      dt: {type: number, exclusiveMinimum: 0, maximum: 0.01}
      skin: {type: number, exclusiveMinimum: 0, maximum: 2}
      max_overlap: {type: number, exclusiveMinimum: 0, maximum: 0.5}
    required: [integrator, dt, skin, max_overlap]
  threads: {type: integer, minimum: 1, maximum: 256}
  thin:
    type: object
    additionalProperties: false
    properties:
      geometry:
        type: object
        additionalProperties: false
        properties:
          n_grains: {type: integer, minimum: 2}
          Lx: {type: number, minimum: 4}
          Ly: {type: number, exclusiveMinimum: 0}
        required: [n_grains, Lx, Ly]
      prep: {$ref: "#/definitions/prep"}
      ramp:
        type: object
        additionalProperties: false
        properties:
          delta_start: {type: number, exclusiveMinimum: 0}
          delta_max: {type: number, exclusiveMinimum: 0}
          delta_step: {type: number, exclusiveMinimum: 0}
          delta_min: {type: number, exclusiveMinimum: 0}
          settle_time: {type: number, minimum: 0}
          sample_time: {type: number, exclusiveMinimum: 0}
          sample_interval: {type: number, exclusiveMinimum: 0}
          checkpoint_interval: {type: number, exclusiveMinimum: 0}
        required: [delta_start, delta_max, delta_step, delta_min, settle_time, sample_time, sample_interval, checkpoint_interval]
      relax:
        type: object
        additionalProperties: false
        properties:
          sigma_target: {type: number, exclusiveMinimum: 0}
          approach_steps: {type: integer, minimum: 1}
          approach_time: {type: number, exclusiveMinimum: 0}
          kick_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
          kick_amplitudes:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0}
          record_time: {type: number, exclusiveMinimum: 0}
          sample_interval: {type: number, exclusiveMinimum: 0}
          checkpoint_interval: {type: number, exclusiveMinimum: 0}
        required: [sigma_target, approach_steps, approach_time, kick_fraction, kick_amplitudes, record_time, sample_interval, checkpoint_interval]
    required: [geometry, prep, ramp, relax]
  deep:
    type: object
    additionalProperties: false
    properties:
      runs:
        type: array
        minItems: 1
        items: {type: string, pattern: "^[A-Za-z0-9]+$"}
      size_scale: {type: number, exclusiveMinimum: 0, maximum: 1}
      prep: {$ref: "#/definitions/prep"}
      run:
        type: object
        additionalProperties: false
        properties:
          block_time: {type: number, exclusiveMinimum: 0}
          max_time: {type: number, exclusiveMinimum: 0}
          window: {type: number, exclusiveMinimum: 0}
          sample_interval: {type: number, exclusiveMinimum: 0}
          steady_tolerance: {type: number, exclusiveMinimum: 0}
          checkpoint_interval: {type: number, exclusiveMinimum: 0}
        required: [block_time, max_time, window, sample_interval, steady_tolerance, checkpoint_interval]
    required: [runs, size_scale, prep, run]
  reduce:
    type: object
    additionalProperties: false
    properties:
      bin_height: {type: number, exclusiveMinimum: 0}
      bulk_margin: {type: number, minimum: 0}
      min_blocks: {type: integer, minimum: 2}
      chunk_frames: {type: integer, minimum: 1}
    required: [bin_height, bulk_margin, min_blocks, chunk_frames]
  continuum:
    type: object
    additionalProperties: false
    properties:
      modes: {type: integer, minimum: 8, maximum: 4096}
      dt: {type: number, exclusiveMinimum: 0}
      tol: {type: number, exclusiveMinimum: 0}
      max_time: {type: number, exclusiveMinimum: 0}
    required: [modes, dt, tol, max_time]
  runtime:
    type: object
    description: minutes per job of each kind, for cluster schedulers
    additionalProperties: false
    properties:
      prep: {type: integer, minimum: 1}
      thin_ramp: {type: integer, minimum: 1}
      relax: {type: integer, minimum: 1}
      deep: {type: integer, minimum: 1}
      reduce: {type: integer, minimum: 1}
      fit: {type: integer, minimum: 1}
      plot: {type: integer, minimum: 1}
    required: [prep, thin_ramp, relax, deep, reduce, fit, plot]
required: [name, engine, threads, thin, deep, reduce, continuum, runtime]
definitions:
  prep:
    type: object
    additionalProperties: false
    properties:
      time: {type: number, exclusiveMinimum: 0}
    required: [time]
