name: rrtstar-ccd
description: OMPL's RRT* tuned by response surface methodology on the paper's flight
target: planner.adapter:evaluate
fixed:
  workshop: workshop.yaml
  method: rrtstar
  max_iterations: 250
  failure: record
factors:
- name: range
  symbol: A
  low: 1.0
  high: 7.0
  units: m
  min: 0.1
- name: goal_bias
  symbol: B
  low: 0.02
  high: 0.2
  min: 0.0
  max: 1.0
- name: rewire_factor
  symbol: C
  low: 1.0
  high: 2.0
  min: 0.1
design:
  type: ccd
  alpha: face
  center: 4
  randomize: true
  seed: 5
replicates: 3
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
- name: runtime
  symbol: T
  units: s
  goal: minimize
  transform: log
- name: success
  symbol: P
  goal: maximize
  lower: 0.5
  upper: 1.0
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
validation:
  scenarios:
    random:
      count: 50
      seed: 23
  baselines:
    RRTConnect:
      method: rrtconnect
executor:
  kind: serial
output: ../reports/rrtstar-ccd
