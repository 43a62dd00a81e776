$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  a fidelity preset, config/fidelity/NAME.yaml: its shape and types. The values that go
  into a scene (engine, thin, deep.prep, deep.run) are range-checked once, by the scene
  gate (grainflow.scenes.config); reduce by grainflow.reduce.params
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
      integrator: {type: string}
      dt: {type: number}
      skin: {type: number}
      max_overlap: {type: number}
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
          n_grains: {type: integer}
          Lx: {type: number}
          Ly: {type: number}
        required: [n_grains, Lx, Ly]
      seeds:
        description: >-
          independent ramps per pressure (own preparation and seed, default 1): the fits whose
          constants one ramp determines take the spread of all of them as the error
        type: integer
        minimum: 1
        maximum: 20
      prep: {$ref: "#/definitions/prep"}
      ramp:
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
        required: [delta_start, delta_max, delta_step, delta_min, settle_time, sample_time, sample_interval, checkpoint_interval]
      relax:
        type: object
        additionalProperties: false
        properties:
          sigma_target: {type: number}
          approach_steps: {type: integer}
          approach_time: {type: number}
          kick_fraction: {type: number}
          kick_amplitudes:
            type: array
            items: {type: number}
          record_time: {type: number}
          sample_interval: {type: number}
          checkpoint_interval: {type: number}
        required: [sigma_target, approach_steps, approach_time, kick_fraction, kick_amplitudes, record_time, sample_interval, checkpoint_interval]
    required: [geometry, prep, ramp, relax]
  deep:
    type: object
    additionalProperties: false
    properties:
      runs:
        type: array
        minItems: 1
        items: {type: string, pattern: "^[A-Za-z0-9]+(_[A-Za-z0-9]+)*$"}
      sensitivity:
        description: variant ids (config deep.variants) compared with their bases
        type: array
        uniqueItems: true
        items: {type: string, pattern: "^[A-Za-z0-9]+(_[A-Za-z0-9]+)*$"}
      size_scale: {type: number, exclusiveMinimum: 0, maximum: 1}
      width_scale:
        description: fraction of the size-scaled L_x kept, the bed's depth unchanged (default 1)
        type: number
        exclusiveMinimum: 0
        maximum: 1
      prep: {$ref: "#/definitions/prep"}
      run:
        type: object
        additionalProperties: false
        properties:
          block_time: {type: number}
          max_time: {type: number}
          window: {type: number}
          sample_interval: {type: number}
          steady_window: {type: number}
          steady_tolerance: {type: number}
          max_plate_speed: {type: [number, "null"]}
          checkpoint_interval: {type: number}
        required: [block_time, max_time, window, sample_interval, steady_window, steady_tolerance,
                   checkpoint_interval]
    required: [runs, size_scale, prep, run]
  reduce:
    type: object
    additionalProperties: false
    properties:
      bin_height: {type: number}
      bulk_margin: {type: number}
      min_blocks: {type: integer}
      chunk_frames: {type: integer}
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
      time: {type: number}
      settle_fraction: {type: number}
      settle_ke: {type: number}
      settle_plate_speed: {type: number}
      settle_nu_change: {type: number}
      settle_min_time: {type: number}
    required: [time]
