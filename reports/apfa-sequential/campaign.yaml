name: apfa-sequential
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
  low: 10
  high: 90
  min: 1
- name: k_rep
  symbol: B
  low: 4
  high: 36
  min: 0
- name: step
  symbol: C
  low: 0.2
  high: 1.6
  units: m
  min: 0.1
  max: 3
- name: rho0
  symbol: D
  low: 1.5
  high: 4.5
  units: m
  min: 0.5
  max: 8
design:
  type: fracfact
  generators: a b c abc
  center: 4
  randomize: true
  seed: 1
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
output: ../reports/apfa-sequential
