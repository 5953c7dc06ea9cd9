name: ompl-planner-choice
description: OMPL's planner (RRTConnect, RRT*, BIT*) and its range and goal bias chosen
  by RSM over a suite of flights
target: planner.adapter:evaluate
fixed:
  workshop: workshop.yaml
  max_iterations: 250
  failure: record
factors:
- name: planner
  symbol: C
  levels:
  - rrtconnect
  - rrtstar
  - bitstar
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
design:
  type: optimal
  criterion: I
  model: quadratic
  runs: 27
  replicates_for_lack_of_fit: 5
  constraints:
  - range + 20 * goal_bias <= 9
  seed: 3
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
- name: random-1
  start:
  - 2.625
  - 5.375
  - 10.125
  goal:
  - 2.375
  - 22.875
  - 5.125
- name: random-2
  start:
  - 16.125
  - 8.375
  - 5.625
  goal:
  - 9.875
  - 27.875
  - 6.875
- name: random-3
  start:
  - 14.375
  - 2.625
  - 8.875
  goal:
  - 0.375
  - 28.625
  - 8.375
- name: random-4
  start:
  - 11.125
  - 8.875
  - 6.125
  goal:
  - 1.375
  - 0.375
  - 8.625
- name: random-5
  start:
  - 2.875
  - 6.875
  - 5.875
  goal:
  - 10.125
  - 28.625
  - 3.875
- name: random-6
  start:
  - 19.875
  - 18.625
  - 12.125
  goal:
  - 5.625
  - 7.625
  - 7.375
- name: random-7
  start:
  - 17.375
  - 16.375
  - 8.625
  goal:
  - 2.625
  - 15.875
  - 6.875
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
  starts: 20
  seed: 1
confirm:
  runs: 5
executor:
  kind: serial
output: ../reports/ompl-planner-choice
