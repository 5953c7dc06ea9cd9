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
  lower: 0.5
  upper: 5.0
analysis:
  model: quadratic
  reduce: backward
  alpha: 0.05
  hierarchy: true
claims:
- response: path_length
  factor: step
  from: 0.2
  to: 1.2
  at:
    k_att: 10
  change_pct: 23
  source: paper 5.3
- response: path_length
  factor: k_att
  from: 10
  to: 50
  at:
    step: 1.2
  change_pct: -15
  source: paper 5.3
- response: path_length
  factor: step
  from: 0.2
  to: 1.2
  at:
    k_rep: 30
  change_pct: 9
  source: paper 5.3
- response: path_length
  factor: k_rep
  from: 6
  to: 30
  at:
    step: 1.2
  change_pct: 8
  source: paper 5.3
- response: runtime
  factor: step
  from: 0.2
  to: 1.2
  at:
    k_att: 50
  change_pct: -84
  source: paper 5.3
- response: runtime
  factor: k_att
  from: 10
  to: 50
  at:
    step: 0.2
  change_pct: 73
  source: paper 5.3
- response: runtime
  factor: rho0
  from: 2
  to: 4
  at:
    k_att: 10
  change_pct: -62
  source: paper 5.3
- response: runtime
  factor: k_att
  from: 10
  to: 50
  at:
    rho0: 4
  change_pct: 180
  source: paper 5.3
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
output: ../reports/apfa-ccd
