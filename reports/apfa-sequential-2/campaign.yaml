name: apfa-sequential-2
description: APFA* gains found by sequential RSM (screen, steepest descent, factorial,
  CCD)
target: planner.adapter:evaluate
fixed:
  workshop: workshop.yaml
  method: apfa
  timing_repeats: 7
factors:
- name: k_att
  symbol: A
  low: 18.6
  high: 58.6
  min: 1
- name: k_rep
  symbol: B
  low: 36.0
  high: 52.0
  min: 0
- name: step
  symbol: C
  low: 1.122
  high: 1.822
  units: m
  min: 0.1
  max: 3
- name: rho0
  symbol: D
  low: 3.148
  high: 4.648
  units: m
  min: 0.5
  max: 8
design:
  type: factorial
  center: 4
  randomize: true
  seed: 1
  augment:
    to: ccd
    alpha: face
    center: 2
scenarios:
- name: paper
  start:
  - 1
  - 2
  - 2
  goal:
  - 19
  - 28
  - 9
responses:
- name: path_length
  symbol: L
  units: m
  goal: minimize
  lower: 35.5
- name: runtime
  symbol: T
  units: s
  goal: minimize
  transform: log
  lower: 0.0003
- name: min_clearance_m
  symbol: S
  units: m
  goal: in_range
  lower: 0.5
  upper: 5.0
analysis:
  model: linear
optimize:
  starts: 40
  seed: 1
confirm:
  runs: 5
validation:
  scenarios:
    random:
      count: 50
      seed: 23
  baselines:
    centre:
      k_att: 30
      k_rep: 18
      step: 0.7
      rho0: 3
    A*:
      method: astar
executor:
  kind: serial
output: ../reports/apfa-sequential-2
provenance:
  from: ../reports/apfa-sequential
  at: best-path
  point:
    k_att: 38.5648
    k_rep: 44.0
    step: 1.47206
    rho0: 3.89826
  shrink: 0.5
