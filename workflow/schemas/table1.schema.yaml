$schema: "https://json-schema.org/draft/2020-12/schema"
description: one row of config/table1.tsv (Table 1 of the paper, deep-layer runs)
type: object
additionalProperties: false
properties:
  run: {type: string, pattern: "^[A-Za-z0-9]+$", description: run id}
  N: {type: integer, minimum: 10, description: number of grains}
  Lx: {type: number, minimum: 4, description: box width (periodic)}
  Ly: {type: number, exclusiveMinimum: 0, description: initial layer height}
  P_e: {type: number, exclusiveMinimum: 0, description: normal load on the top plate per unit length}
  V: {type: number, exclusiveMinimum: 0, description: top-plate velocity (velocity-driven runs; empty for force-driven)}
  F_ratio: {type: number, exclusiveMinimum: 0, description: "F_t/(P_e L_x) as printed (force-driven runs; empty for velocity-driven)"}
  minus_sigma_yx: {type: number, exclusiveMinimum: 0, description: measured -sigma_yx reported by the paper}
required: [run, N, Lx, Ly, P_e, minus_sigma_yx]
# a run is driven either by a velocity V or by a force (F_ratio), never both
oneOf:
  - required: [V]
  - required: [F_ratio]
