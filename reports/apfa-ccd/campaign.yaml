name: apfa-ccd
description: APFA* gains tuned by response surface methodology (Machines 2025, 13(10),
  967, section 5)
target: planner.adapter:evaluate
fixed:
  workshop: workshop.yaml
  method: apfa
  timing_repeats: 7
factors:
- name: k_att
  symbol: A
  low: 10
  high: 50
- name: k_rep
  symbol: B
  low: 6
  high: 30
- name: step
  symbol: C
  low: 0.2
  high: 1.2
  units: m
- name: rho0
  symbol: D
  low: 2
  high: 4
  units: m
design:
  type: ccd
  alpha: face
  center: 6
  randomize: true
  seed: 1
replicates: 1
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
  lower: 0.85
  upper: 5.0
analysis:
  model: quadratic
  reduce: backward
  alpha: 0.05
  hierarchy: true
optimize:
  starts: 40
  seed: 1
confirm:
  runs: 5
executor:
  kind: serial
output: ../reports/apfa-ccd
