name: warehouse-dynamic
description: receding-horizon APFA* tuned by RSM among two forklifts and a person
  in the AWS small warehouse
target: planner.adapter:evaluate
fixed:
  workshop: warehouse_traffic.yaml
  method: apfa
  timing_repeats: 1
  horizon_s: 5.0
  near_miss_m: 0.5
  failure: record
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
- name: speed_mps
  symbol: E
  low: 0.5
  high: 1.5
  units: m/s
- name: replan_every_s
  symbol: F
  low: 0.5
  high: 2.0
  units: s
design:
  type: ccd
  alpha: face
  center: 6
  randomize: true
  seed: 1
replicates: 1
responses:
- name: arrival_s
  symbol: T
  units: s
  goal: minimize
- name: collisions
  symbol: K
  goal: minimize
  lower: 0
  upper: 1
- name: min_dynamic_clearance_m
  symbol: S
  units: m
  goal: maximize
  lower: 0.3
  upper: 2.0
- name: success
  symbol: P
  goal: maximize
  lower: 0.5
  upper: 1.0
- name: arrival_s_sd
  symbol: V
  units: s
  spread_of: arrival_s
  transform: log
analysis:
  model: quadratic
  reduce: backward
  alpha: 0.05
  hierarchy: true
optimize:
  starts: 40
  seed: 1
confirm:
  runs: 3
validation:
  scenarios:
  - name: heldout-west-slow
    start:
    - -2.6
    - -9.5
    - 2.0
    goal:
    - -2.8
    - 7.0
    - 1.2
    moving_speed: 0.8
  - name: heldout-west-fast
    start:
    - -2.6
    - -9.5
    - 2.0
    goal:
    - -2.8
    - 7.0
    - 1.2
    moving_speed: 1.2
  - name: heldout-bay-slow
    start:
    - 1.5
    - -6.0
    - 1.0
    goal:
    - -4.0
    - 0.5
    - 1.2
    moving_speed: 0.8
  - name: heldout-bay-fast
    start:
    - 1.5
    - -6.0
    - 1.0
    goal:
    - -4.0
    - 0.5
    - 1.2
    moving_speed: 1.2
  baselines:
    centre:
      k_att: 30
      k_rep: 18
      step: 0.7
      rho0: 3
      speed_mps: 1.0
      replan_every_s: 1.25
    defaults receding:
      speed_mps: 1.0
      replan_every_s: 1.0
    A* receding:
      method: astar
      speed_mps: 1.0
      replan_every_s: 1.0
executor:
  kind: serial
output: ../reports/warehouse-dynamic
scenarios:
- name: west-aisle-slow
  start:
  - -3.7
  - -9.0
  - 1.2
  goal:
  - -3.7
  - 8.0
  - 1.5
  moving_speed: 0.6
- name: west-aisle
  start:
  - -3.7
  - -9.0
  - 1.2
  goal:
  - -3.7
  - 8.0
  - 1.5
  moving_speed: 1.0
- name: west-aisle-fast
  start:
  - -3.7
  - -9.0
  - 1.2
  goal:
  - -3.7
  - 8.0
  - 1.5
  moving_speed: 1.4
- name: bay-slow
  start:
  - -2.0
  - -5.0
  - 1.0
  goal:
  - 2.0
  - -1.0
  - 1.0
  moving_speed: 0.6
- name: bay
  start:
  - -2.0
  - -5.0
  - 1.0
  goal:
  - 2.0
  - -1.0
  - 1.0
  moving_speed: 1.0
- name: bay-fast
  start:
  - -2.0
  - -5.0
  - 1.0
  goal:
  - 2.0
  - -1.0
  - 1.0
  moving_speed: 1.4
- name: east-lane-slow
  start:
  - 1.5
  - 0.5
  - 1.2
  goal:
  - -0.2
  - 7.5
  - 1.5
  moving_speed: 0.6
- name: east-lane
  start:
  - 1.5
  - 0.5
  - 1.2
  goal:
  - -0.2
  - 7.5
  - 1.5
  moving_speed: 1.0
- name: east-lane-fast
  start:
  - 1.5
  - 0.5
  - 1.2
  goal:
  - -0.2
  - 7.5
  - 1.5
  moving_speed: 1.4
- name: cross-slow
  start:
  - -3.5
  - 0.0
  - 1.5
  goal:
  - 1.5
  - 6.0
  - 1.0
  moving_speed: 0.6
- name: cross
  start:
  - -3.5
  - 0.0
  - 1.5
  goal:
  - 1.5
  - 6.0
  - 1.0
  moving_speed: 1.0
- name: cross-fast
  start:
  - -3.5
  - 0.0
  - 1.5
  goal:
  - 1.5
  - 6.0
  - 1.0
  moving_speed: 1.4
